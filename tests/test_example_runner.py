"""The example runner's guards (tests/example_runner.py): a script that works past its CPU time,
or waits past its wall time, is stopped with its own exit code and a line saying why, and the
runner's caller gets its timers and signal handlers back."""

import signal
import sys
from pathlib import Path

import example_runner


def _run(tmp_path, body, cpu_s=60.0, wall_s=60.0):
    script = tmp_path / "guarded.py"
    script.write_text(body, encoding="utf-8")
    return example_runner.run_scripts([(script, tmp_path, tmp_path)], cpu_s, wall_s)["guarded"]


def test_a_script_that_works_past_its_cpu_time_is_stopped(tmp_path):
    code, _, err = _run(tmp_path, "while True:\n    pass\n", cpu_s=0.2)
    assert code == -9
    assert "ran past 0.2 s of CPU time" in err


def test_a_script_that_hangs_without_working_is_stopped_by_its_wall_time(tmp_path):
    code, _, err = _run(tmp_path, "import time\ntime.sleep(30)\n", wall_s=0.3)
    assert code == -14
    assert "ran past 0.3 s of wall time" in err


def test_a_script_that_ends_keeps_its_output_and_code_and_the_timers_are_cleared(tmp_path):
    before = signal.getsignal(signal.SIGALRM), signal.getsignal(signal.SIGPROF)
    code, out, _ = _run(tmp_path, "print('done')\nraise SystemExit(3)\n")
    assert (code, out) == (3, "done\n")
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    assert signal.getitimer(signal.ITIMER_PROF) == (0.0, 0.0)
    assert (signal.getsignal(signal.SIGALRM), signal.getsignal(signal.SIGPROF)) == before
    assert Path(sys.argv[0]).name != "guarded.py"  # the caller's argv back

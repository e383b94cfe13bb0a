"""Run several docs/examples/ scripts one after the other in one process, each as its own
program would run: :func:`run_scripts` (test_examples.py calls it in its pytest process), or
``python tests/example_runner.py RESULTS.json CPU_S SCRIPT OUT CWD ...``.

One process pays the imports (numpy, scipy, matplotlib, clmfit) and the load of the numba
kernels once instead of once per script. Each script still runs as ``python SCRIPT OUT`` from
CWD would: ``runpy`` in a fresh ``__main__`` namespace, ``sys.argv`` = [SCRIPT, OUT], its own
working folder, its own file descriptors 1 and 2 and ``sys.stdout``/``sys.stderr`` on them
(what it or any process it starts prints is its own), the warnings' filters those of a fresh
interpreter (its "once" registries reset), no figure left open by the script before it, and
its exit code: that of ``SystemExit``, 1 after an exception (whose traceback is its standard
error), -9 when it takes more than CPU_S of CPU time (as the kill of a process that overran;
CPU time, not wall time: a loaded machine slows a script, it does not make it overrun), -14
when it takes more than :data:`WALL_S` of wall time (a guard against a script that hangs
without working, as a timeout's SIGALRM). What the caller had
(argv, folder, streams, filters, rcParams, numpy's error state, the SIGPROF handler) is given
back after each script. RESULTS.json: {script stem: [exit code, standard output, standard
error]}.
"""

from __future__ import annotations

import json
import os
import runpy
import signal
import sys
import tempfile
import traceback
import warnings
from pathlib import Path

#: Wall time a script may take before the runner stops it [s]: a guard against a hang only,
#: far above what the longest example takes on a loaded machine.
WALL_S = 900.0


class _Overran(BaseException):
    """Raised by the CPU-time alarm in a script that runs past its time (not an
    ``Exception``, so that a script's own ``except Exception`` does not swallow it)."""


class _Hung(BaseException):
    """Raised by the wall-time alarm in a script that runs past :data:`WALL_S`."""


def _alarm(signum, frame):
    raise _Overran


def _wall_alarm(signum, frame):
    raise _Hung


def _run_one(script: Path, out: str, cwd: str, cpu_s: float,
             wall_s: float) -> tuple[int, str, str]:
    """(exit code, standard output, standard error) of one script, run in this process."""
    import matplotlib.pyplot as plt
    import numpy as np

    saved_argv, saved_cwd, saved_streams = sys.argv, os.getcwd(), (sys.stdout, sys.stderr)
    saved_fds = [os.dup(1), os.dup(2)]
    with tempfile.TemporaryFile("w+") as fout, tempfile.TemporaryFile("w+") as ferr:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(fout.fileno(), 1)
        os.dup2(ferr.fileno(), 2)
        # a pytest process's sys.stdout is its capture, not fd 1: the script's on its own fds
        streams = [open(fd, "w", encoding="utf-8", closefd=False, buffering=1) for fd in (1, 2)]
        sys.stdout, sys.stderr = streams
        sys.argv = [str(script), out]
        os.chdir(cwd)
        code = 0
        try:
            # entering catch_warnings also clears every "once" registry; it, rc_context and
            # errstate give back what a script changed of the filters, rcParams, numpy's errors
            with warnings.catch_warnings(), plt.rc_context(), np.errstate():
                _fresh_filters()
                signal.setitimer(signal.ITIMER_PROF, cpu_s)  # the process's CPU time
                signal.setitimer(signal.ITIMER_REAL, wall_s)
                try:
                    runpy.run_path(str(script), run_name="__main__")
                finally:
                    signal.setitimer(signal.ITIMER_PROF, 0)
                    signal.setitimer(signal.ITIMER_REAL, 0)
        except SystemExit as exc:
            if isinstance(exc.code, int) or exc.code is None:
                code = exc.code or 0
            else:
                print(exc.code, file=sys.stderr)
                code = 1
        except _Overran:
            print(f"example_runner: {script.name} ran past {cpu_s:g} s of CPU time",
                  file=sys.stderr)
            code = -9
        except _Hung:
            print(f"example_runner: {script.name} ran past {wall_s:g} s of wall time",
                  file=sys.stderr)
            code = -14
        except BaseException:  # as the interpreter would: its traceback, exit code 1
            traceback.print_exc()
            code = 1
        finally:
            for stream in streams:
                stream.close()  # flushed
            sys.stdout, sys.stderr = saved_streams
            os.dup2(saved_fds[0], 1)
            os.dup2(saved_fds[1], 2)
            for fd in saved_fds:
                os.close(fd)
            os.chdir(saved_cwd)
            sys.argv = saved_argv
            plt.close("all")
        fout.seek(0)
        ferr.seek(0)
        return code, fout.read(), ferr.read()


def _fresh_filters() -> None:
    """The warnings' filters of ``python SCRIPT`` without -W options (Python's defaults)."""
    warnings.resetwarnings()
    for category in (ResourceWarning, ImportWarning, PendingDeprecationWarning,
                     DeprecationWarning):
        warnings.simplefilter("ignore", category)
    warnings.filterwarnings("default", category=DeprecationWarning, module="__main__")


def run_scripts(triples, cpu_s: float, wall_s: float = WALL_S) -> dict:
    """{script stem: (exit code, standard output, standard error)} of each (SCRIPT, OUT, CWD)
    of ``triples``, run one after the other in this process (see the module's notes)."""
    previous = signal.signal(signal.SIGPROF, _alarm)
    previous_wall = signal.signal(signal.SIGALRM, _wall_alarm)
    results = {}
    try:
        for script, out, cwd in triples:
            script = Path(script)
            sys.path.insert(0, str(script.parent))  # as ``python SCRIPT`` puts its folder first
            try:
                results[script.stem] = _run_one(script, str(out), str(cwd), cpu_s, wall_s)
            finally:
                sys.path.remove(str(script.parent))
    finally:
        signal.signal(signal.SIGPROF, previous)
        signal.signal(signal.SIGALRM, previous_wall)
    return results


def main(argv: list[str]) -> int:
    """Run the scripts of ``argv`` (RESULTS.json CPU_S then SCRIPT OUT CWD triples)."""
    results_path, cpu_s, rest = Path(argv[0]), float(argv[1]), argv[2:]
    if sys.path and Path(sys.path[0]).resolve() == Path(__file__).resolve().parent:
        del sys.path[0]  # tests/: not on a script's path
    triples = [rest[k:k + 3] for k in range(0, len(rest), 3)]
    results_path.write_text(json.dumps(run_scripts(triples, cpu_s)), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""A signal that reaches the program while a C extension initialises is still reported as the
signal: exit 143 for SIGTERM, 130 for Ctrl-C, one line, no "internal error"."""

import gc
import os
import signal

import pytest

import clmfit.cli.calibrate as calibrate_cli
from clmfit.cli import main


def _signal_turned_into_import_error(sig):
    def run(args):
        try:
            os.kill(os.getpid(), sig)  # the handler raises here ...
        except BaseException:
            # ... and a C extension's module initialisation reports it as its own failure
            raise ImportError("initialization failed") from None
        raise AssertionError("the signal was not delivered")

    return run


@pytest.mark.parametrize(("sig", "code", "word"), [
    (signal.SIGTERM, 143, "terminated"),
    (signal.SIGINT, 130, "interrupted"),
])
def test_signal_during_an_import_is_reported_as_the_signal(monkeypatch, capsys, sig, code, word):
    monkeypatch.setattr(calibrate_cli, "run", _signal_turned_into_import_error(sig))
    assert main(["calibrate", "x.csv"]) == code
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and word in err and "internal error" not in err, err


def test_a_real_bug_is_still_an_internal_error(monkeypatch, capsys):
    def run(args):
        raise ImportError("a missing module")

    monkeypatch.setattr(calibrate_cli, "run", run)
    assert main(["calibrate", "x.csv"]) == 1
    assert "internal error: ImportError: a missing module" in capsys.readouterr().err


# --- the contract every subcommand shares (clmfit/cli/__init__.py, clmfit/files/atomic.py) ------

CHAIN = os.path.join(os.path.dirname(__file__), "..", "datasets", "clm_chain_table1.csv")


def test_every_file_written_is_named_once_and_quiet_names_none(tmp_path, capsys):
    j, png = tmp_path / "c.json", tmp_path / "f.png"
    assert main(["calibrate", CHAIN, "-o", str(j), "--plot", str(png)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert sorted(err) == sorted([f"clmfit calibrate: wrote {j}", f"clmfit calibrate: wrote {png}"])
    assert main(["calibrate", CHAIN, "-o", str(j), "--plot", str(png), "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_a_run_that_fails_after_writing_one_file_leaves_none(tmp_path, monkeypatch, capsys):
    """All or nothing: the JSON is complete before the figure fails, and still not written."""
    import clmfit.report.figures as figures

    def broken(*args, **kwargs):
        raise RuntimeError("drawing failed")

    monkeypatch.setattr(figures, "calibration_figure", broken)
    j, png = tmp_path / "c.json", tmp_path / "f.png"
    assert main(["calibrate", CHAIN, "-o", str(j), "--plot", str(png)]) == 1
    assert "internal error" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # no c.json, no temporary file


def test_a_signal_while_held_leaves_no_signal_blocked(monkeypatch, capsys):
    """SIGTERM while signals are held (a file being created) ends the run with 143 when the
    block ends, and the thread's signal mask is as before: a blocked SIGTERM would be inherited
    by every process started afterwards, which could then not be stopped."""
    from clmfit.files.atomic import signals_held

    def run(args):
        with signals_held():
            os.kill(os.getpid(), signal.SIGTERM)  # pending until the block ends
        raise AssertionError("the held signal was not delivered when the block ended")

    before = signal.pthread_sigmask(signal.SIG_BLOCK, [])
    monkeypatch.setattr(calibrate_cli, "run", run)
    assert main(["calibrate", "x.csv"]) == 143
    gc.collect()  # nothing left suspended may restore a stale mask when it is collected
    assert signal.pthread_sigmask(signal.SIG_BLOCK, []) == before
    assert signal.SIGTERM not in before
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL or callable(
        signal.getsignal(signal.SIGTERM))
    assert "terminated" in capsys.readouterr().err


def test_a_signal_while_a_file_is_written_in_a_held_block_leaves_nothing(tmp_path, monkeypatch,
                                                                         capsys):
    """The report's case: files written inside a held block, SIGTERM meanwhile. Exit 143, no
    file and no temporary file left, and no signal blocked afterwards (also after collection)."""
    from clmfit.files.atomic import atomic_write, signals_held

    def run(args):
        with signals_held():
            for name in ("a.html", "a.pdf"):
                with atomic_write(tmp_path / name) as fh:
                    os.kill(os.getpid(), signal.SIGTERM)
                    fh.write("x")
        raise AssertionError("the held signal was not delivered when the block ended")

    before = signal.pthread_sigmask(signal.SIG_BLOCK, [])
    monkeypatch.setattr(calibrate_cli, "run", run)
    assert main(["calibrate", "x.csv"]) == 143
    gc.collect()
    assert signal.pthread_sigmask(signal.SIG_BLOCK, []) == before
    assert list(tmp_path.iterdir()) == []
    assert "terminated" in capsys.readouterr().err


def test_held_blocks_nest_and_a_deferred_signal_is_raised_once_at_the_outermost_end():
    from clmfit.files.atomic import raise_or_defer, signals_held

    order = []
    with pytest.raises(KeyboardInterrupt):
        with signals_held():
            with signals_held():
                raise_or_defer(KeyboardInterrupt())  # as a handler would
                order.append("inner body ran on")
            order.append("outer body ran on")
    assert order == ["inner body ran on", "outer body ran on"]
    with signals_held():
        pass  # nothing pending any more
    with pytest.raises(KeyboardInterrupt):
        raise_or_defer(KeyboardInterrupt())  # outside a held block: at once


# --- the exit code says whether the outputs were written (issue 24 §5 "Signals") ------------


def test_a_signal_once_the_renames_began_ends_with_every_output_and_exit_0(tmp_path, monkeypatch,
                                                                           capsys):
    """SIGTERM between the renames of the batch: the outputs are final from the first rename
    on, so the run ends as it would have (exit 0, both files) and says so in one line."""
    import clmfit.files.atomic as atomic

    real = os.replace

    def replace_then_signal(src, dst):
        real(src, dst)
        os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(atomic.os, "replace", replace_then_signal)
    j, png = tmp_path / "c.json", tmp_path / "f.png"
    assert main(["calibrate", CHAIN, "-o", str(j), "--plot", str(png), "-q"]) == 0
    monkeypatch.undo()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.json", "f.png"]
    assert capsys.readouterr().err == (
        "clmfit calibrate: terminated after every output was written; they are complete\n")


def test_a_signal_at_the_end_of_the_work_before_the_renames_writes_nothing(tmp_path, monkeypatch,
                                                                          capsys):
    """SIGTERM as the command returns, its files complete but not renamed: exit 143, no
    output, no temporary file."""
    real = calibrate_cli.run

    def run_then_signal(args):
        code = real(args)
        os.kill(os.getpid(), signal.SIGTERM)
        return code

    monkeypatch.setattr(calibrate_cli, "run", run_then_signal)
    j, png = tmp_path / "c.json", tmp_path / "f.png"
    assert main(["calibrate", CHAIN, "-o", str(j), "--plot", str(png)]) == 143
    assert list(tmp_path.iterdir()) == []
    err = capsys.readouterr().err
    assert err == "clmfit calibrate: terminated; nothing half-written was left\n"


def test_ctrl_c_while_the_command_is_imported_is_one_line_and_130(monkeypatch, capsys):
    import importlib

    real = importlib.import_module

    def import_interrupted(name, *args):
        if name.startswith("clmfit.cli."):
            os.kill(os.getpid(), signal.SIGINT)
        return real(name, *args)

    monkeypatch.setattr(importlib, "import_module", import_interrupted)
    assert main(["calibrate", CHAIN]) == 130
    assert capsys.readouterr().err == "clmfit calibrate: interrupted\n"


def test_ctrl_c_before_the_command_line_is_imported_is_one_line_and_130(monkeypatch, capsys):
    """The script's entry point: a KeyboardInterrupt from importing clmfit.cli (before any of
    its handlers exist) is answered as the command line answers it."""
    import clmfit.__main__ as entry
    import clmfit.cli

    def importing(argv=None):
        raise KeyboardInterrupt

    monkeypatch.setattr(clmfit.cli, "main", importing)
    assert entry.run() == 130
    assert capsys.readouterr().err == "clmfit: interrupted\n"


def test_the_program_leaves_final_handlers_a_signal_after_main_changes_nothing(tmp_path,
                                                                               monkeypatch):
    """``main()`` as the program: after it returns, a SIGTERM (the interpreter shutting down)
    neither kills the process with 143 nor raises."""
    before = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGINT)}
    monkeypatch.setattr("sys.argv", ["clmfit", "calibrate", CHAIN, "-o",
                                     str(tmp_path / "c.json"), "-q"])
    try:
        assert main() == 0
        os.kill(os.getpid(), signal.SIGTERM)  # would end this test process if not handled
        os.kill(os.getpid(), signal.SIGINT)
    finally:
        for s, h in before.items():
            signal.signal(s, h)
    assert (tmp_path / "c.json").exists()


def test_a_temporary_file_left_by_a_killed_process_is_removed_by_the_next_write(tmp_path):
    """SIGKILL while a file is written leaves its hidden temporary file; the next write into
    that folder removes it (its process is gone), and leaves the live process's, another
    host's and a file of another naming."""
    import subprocess
    import sys

    from clmfit.files.atomic import HOST_TAG

    killed = subprocess.Popen(
        [sys.executable, "-c", "import os, signal\nfrom clmfit.files.atomic import atomic_write\n"
         f"with atomic_write({str(tmp_path / 'big.csv')!r}) as fh:\n"
         "    fh.write('x' * 1000); fh.flush(); os.kill(os.getpid(), signal.SIGKILL)"])
    assert killed.wait() == -signal.SIGKILL
    (left,) = tmp_path.iterdir()
    assert left.name.startswith(f".big.csv.clmfit-{killed.pid}-{HOST_TAG}.")
    kept = [tmp_path / f".a.csv.clmfit-{os.getpid()}-{HOST_TAG}.abcdefgh.tmp",
            tmp_path / ".a.csv.clmfit-1-00000000.abcdefgh.tmp",
            tmp_path / ".a.csv.abcdefgh.tmp"]
    for p in kept:
        p.write_text("x")
    assert main(["calibrate", CHAIN, "-o", str(tmp_path / "c.json"), "-q"]) == 0
    assert sorted(tmp_path.iterdir()) == sorted([*kept, tmp_path / "c.json"])

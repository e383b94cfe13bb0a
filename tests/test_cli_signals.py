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


# --- the contract every subcommand shares (clmfit/cli/__init__.py, clmfit/io/atomic.py) ------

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
    from clmfit.io.atomic import signals_held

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
    from clmfit.io.atomic import atomic_write, signals_held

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
    from clmfit.io.atomic import raise_or_defer, signals_held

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

"""A signal that reaches the program while a C extension initialises is still reported as the
signal: exit 143 for SIGTERM, 130 for Ctrl-C, one line, no "internal error"."""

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

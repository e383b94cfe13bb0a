"""An output that cannot be written (disk full, quota, no permission to rename) ends a command
with one line, ``clmfit CMD: error: cannot write PATH: REASON``, exit 2, and no temporary file
left: :func:`clmfit.files.atomic.atomic_write` and :func:`clmfit.files.atomic.write_batch`."""

from __future__ import annotations

import errno
import os
import re
import threading
from pathlib import Path

import pytest

import clmfit.files.atomic as atomic
from clmfit.cli import main
from clmfit.errors import InputError

DATA = Path(__file__).resolve().parent.parent / "datasets"
CHAIN = str(DATA / "clm_chain_table1.csv")
SOIL = ["--E", "160e6", "--rho", "1600", "--nu", "0.30", "--beta", "4e-4"]
FULL = os.strerror(errno.ENOSPC)


class _FullDisk:
    """A file object whose data never reaches the disk: ``fail`` raises ENOSPC in it."""

    def __init__(self, fh, fail):
        self._fh, self._fail = fh, fail

    def _full(self):
        raise OSError(errno.ENOSPC, FULL)

    def write(self, data):
        if self._fail == "write":
            self._full()
        return self._fh.write(data)

    def close(self):
        self._fh.close()
        if self._fail == "close":
            self._full()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __getattr__(self, name):
        return getattr(self._fh, name)


def _disk_full_at(monkeypatch, fail):
    if fail == "rename":
        def replace(src, dst):
            raise OSError(errno.EDQUOT, os.strerror(errno.EDQUOT))

        monkeypatch.setattr(atomic.os, "replace", replace)
        return os.strerror(errno.EDQUOT)
    real = os.fdopen
    monkeypatch.setattr(atomic.os, "fdopen", lambda *a, **k: _FullDisk(real(*a, **k), fail))
    return FULL


#: Writing commands, each with its output file name (``{out}`` is put into the arguments).
COMMANDS = {
    "calibrate": ["calibrate", CHAIN, "-o", "{out}"],
    "calibrate-plot": ["calibrate", CHAIN, "--plot", "{out}"],
    "predict": ["predict", *SOIL, "--json", "{out}"],
    "soil": ["soil", *SOIL, "--n", "2", "--fmin", "10", "--fmax", "30", "--df", "10",
             "-o", "{out}"],
}
SUFFIX = {"calibrate-plot": ".png", "soil": ".csv"}


@pytest.mark.parametrize("fail", ["write", "close", "rename"])
@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_full_disk_is_one_line_exit_2_and_leaves_nothing(name, fail, tmp_path, monkeypatch,
                                                              capsys):
    out = tmp_path / f"out{SUFFIX.get(name, '.json')}"
    argv = [a.replace("{out}", str(out)) for a in COMMANDS[name]]
    reason = _disk_full_at(monkeypatch, fail)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    command = argv[0]
    assert err[-1] == f"clmfit {command}: error: cannot write {out}: {reason}", err
    assert not [line for line in err if "Warning" in line or "internal error" in line], err
    assert list(tmp_path.iterdir()) == []  # neither the output nor its temporary file


def test_a_failed_rename_in_a_batch_removes_the_other_temporaries(tmp_path, monkeypatch):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    real = os.replace

    def replace(src, dst):
        if Path(dst) == b:
            raise OSError(errno.EACCES, os.strerror(errno.EACCES))
        real(src, dst)

    monkeypatch.setattr(atomic.os, "replace", replace)
    with pytest.raises(InputError, match=re.escape(f"cannot write {b}: Permission denied")):
        with atomic.write_batch():
            for p in (a, b, tmp_path / "c.txt"):
                with atomic.atomic_write(p) as fh:
                    fh.write("x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]  # renamed before b failed


def test_a_full_standard_output_is_one_line_too(monkeypatch):
    class Full:
        def write(self, data):
            raise OSError(errno.ENOSPC, FULL)

        def flush(self):
            pass

    monkeypatch.setattr(atomic.sys, "stdout", Full())
    with pytest.raises(InputError, match=f"^cannot write standard output: {FULL}$"):
        with atomic.atomic_write(atomic.STDOUT) as fh:
            fh.write("x")


def test_a_pipe_or_device_is_written_into_not_replaced(tmp_path):
    """Renaming a temporary file onto ``/dev/null`` would replace the device by a file (as
    root); a target that exists and is not a regular file is written to directly."""
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()))
    reader.start()
    with atomic.write_batch() as written, atomic.atomic_write(fifo) as fh:
        fh.write("through the pipe")
    reader.join(timeout=10)
    assert got == ["through the pipe"] and written == [str(fifo)]
    assert fifo.is_fifo() and sorted(p.name for p in tmp_path.iterdir()) == ["pipe"]

"""Writing output files: atomic writes, all-or-nothing batches and up-front path checks.

Every file clmfit writes goes through :func:`atomic_write`: a temporary file beside the target,
renamed onto it only when it is complete. Inside :func:`write_batch` the renames wait until the
whole batch has succeeded, so a command that writes several files writes all of them or none.
A temporary file is named ``.NAME.clmfit-PID-HOST.XXXXXXXX.tmp`` (the writing process and a
hash of its host): one a killed process left behind (SIGKILL, a power cut) is removed by
:func:`remove_stale_temporaries` on the next write into its folder, once its process is gone.
:func:`check_output_path` checks a path before any work is done, so a wrong ``-o`` costs nothing.
The name ``-`` means standard output.
"""

from __future__ import annotations

import contextlib
import contextvars
import io
import os
import re
import socket
import sys
import tempfile
import zlib
from pathlib import Path

from clmfit.errors import InputError

#: The name that means "standard output" wherever one file is written.
STDOUT = "-"

#: Suffixes matplotlib writes, for figure outputs.
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")

#: The host's tag in a temporary file's name (a process id means nothing on another host).
HOST_TAG = f"{zlib.crc32(socket.gethostname().encode()):08x}"
#: A temporary file of :func:`atomic_write`: the process id and the host tag.
_TEMPORARY = re.compile(r"^\..+\.clmfit-(\d+)-([0-9a-f]{8})\.[A-Za-z0-9_]+\.tmp$")
_CLEANED: set[str] = set()  # folders whose stale temporaries this process removed

_BATCH: contextvars.ContextVar[_Batch | None] = contextvars.ContextVar("clmfit_batch",
                                                                         default=None)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_HOLD = {"depth": 0, "pending": None}  # held blocks open now; a signal's exception, deferred


class signals_held:
    """Defer SIGINT and SIGTERM until the outermost such block ends.

    A signal that arrives meanwhile is raised when the block ends, so it cannot fall between
    the creation of a temporary file and the code that removes it on failure, nor between the
    renames of a batch. It works with signal handlers that call :func:`raise_or_defer` (the
    command line's do); Python runs every handler in the main thread, whichever thread the
    signal reached, so a counter is enough and no signal mask is touched.
    """

    def __enter__(self):
        _HOLD["depth"] += 1
        return self

    def __exit__(self, exc_type, exc, tb):
        _HOLD["depth"] -= 1
        if _HOLD["depth"] == 0 and _HOLD["pending"] is not None:
            pending, _HOLD["pending"] = _HOLD["pending"], None
            if exc_type is None:
                raise pending
        return False


def raise_or_defer(exc: BaseException) -> None:
    """For a signal handler: raise ``exc`` now, or when the outermost held block ends.

    Parameters
    ----------
    exc : BaseException
        The exception the signal stands for (e.g. KeyboardInterrupt).
    """
    if _HOLD["depth"] > 0:
        if _HOLD["pending"] is None:
            _HOLD["pending"] = exc
        return
    raise exc


class _Batch:
    """Temporary files waiting for their rename, and standard output waiting to be written."""

    def __init__(self):
        self.pending: list[tuple[str, Path]] = []  # (temporary file, target)
        self.stdout: list[str | bytes] = []
        self.written: list[str] = []

    def rename(self) -> None:
        """Rename every temporary file onto its target (signals held meanwhile)."""
        with signals_held():
            while self.pending:
                tmp, path = self.pending[0]
                try:
                    os.replace(tmp, path)
                except OSError as exc:
                    self.discard()
                    raise write_error(path, exc) from None
                self.pending.pop(0)
                self.written.append(str(path))

    def write_stdout(self) -> None:
        with _write_errors("standard output"):
            for chunk in self.stdout:
                _to_stdout(chunk)
            sys.stdout.flush()
        self.stdout.clear()

    def discard(self) -> None:
        with signals_held():
            for tmp, _ in self.pending:
                with contextlib.suppress(OSError):
                    os.unlink(tmp)
            self.pending.clear()
            self.stdout.clear()


@contextlib.contextmanager
def write_batch(on_commit=None):
    """Make every :func:`atomic_write` inside the block all-or-nothing.

    Files are written to temporary files as usual, but renamed onto their targets only when the
    block ends without an exception; on an exception (including Ctrl-C) every temporary file is
    removed and no target is touched.

    Parameters
    ----------
    on_commit : callable, optional
        Called with no argument once the block has succeeded, just before the renames: from
        then on the outputs are final (the command line stops turning signals into exceptions
        there, so that its exit code says whether they were written).

    Yields
    ------
    list of str
        Filled, on success, with the paths written (in the order they were written).
    """
    batch = _Batch()
    token = _BATCH.set(batch)
    try:
        yield batch.written
        if on_commit is not None:
            on_commit()
        batch.rename()
    except BaseException:
        batch.discard()  # what is not renamed yet
        raise
    else:
        batch.write_stdout()
    finally:
        _BATCH.reset(token)


def write_error(path, exc: OSError) -> InputError:
    """The one-line error of an output that could not be written (disk full, no permission).

    Parameters
    ----------
    path : str or os.PathLike
        The output.
    exc : OSError
        The failure.

    Returns
    -------
    InputError
        ``cannot write PATH: REASON``.
    """
    return InputError(f"cannot write {path}: {exc.strerror or type(exc).__name__}")


def _is_special(path: Path) -> bool:
    """True for an existing target that is not a regular file (``/dev/null``, a FIFO)."""
    return path.exists() and not path.is_file()


def remove_stale_temporaries(folder) -> list[str]:
    """Remove the temporary files of :func:`atomic_write` in ``folder`` whose process is gone.

    Only names of this module's pattern, made on this host, whose process id is no longer
    alive are removed; everything else is left (another user's live process included). POSIX
    only: elsewhere nothing is removed.

    Parameters
    ----------
    folder : str or os.PathLike

    Returns
    -------
    list of str
        The files removed.
    """
    removed = []
    if os.name != "posix":
        return removed
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        m = _TEMPORARY.match(entry.name)
        if m is None or m.group(2) != HOST_TAG or _alive(int(m.group(1))):
            continue
        with contextlib.suppress(OSError):
            if entry.is_file(follow_symlinks=False):
                os.unlink(entry.path)
                removed.append(entry.path)
    return removed


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists (one of another user counts: it cannot be signalled)."""
    if pid <= 0:
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True
    return True


def file_key(path) -> str:
    """One name per file, whatever the spelling (links resolved), to tell outputs from inputs.

    Parameters
    ----------
    path : str or os.PathLike
        A file (which need not exist).

    Returns
    -------
    str
        Its real, case-normalised path.
    """
    return os.path.normcase(os.path.realpath(Path(path)))


def check_output_path(path, option: str = "", suffixes=None) -> None:
    """Raise :class:`InputError` now if ``path`` cannot be written as a file.

    Parameters
    ----------
    path : str or os.PathLike
        The output file, or ``-`` for standard output.
    option : str
        The option that named it (``"--json"``), for the message.
    suffixes : sequence of str, optional
        Allowed suffixes (lower case, with the dot), e.g. :data:`FIGURE_SUFFIXES`.
    """
    name = str(path)
    where = f"{option} {name}" if option else name
    if name == STDOUT:
        return
    if not name.strip():
        raise InputError(f"{option or 'output'}: empty file name")
    p = Path(name)
    if p.is_dir():
        raise InputError(f"{where}: is a folder, expected a file name")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        what = "is a file" if folder.exists() else "does not exist"
        raise InputError(f"{where}: folder {folder} {what}")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(f"{where}: folder {folder} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise InputError(f"{where}: file exists and is not writable")
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise InputError(f"{where}: unknown file type {p.suffix or '(none)'!r}, expected one of "
                         f"{', '.join(suffixes)}")


@contextlib.contextmanager
def atomic_write(path, mode: str = "w", encoding: str | None = "utf-8", immediate: bool = False):
    """Open a temporary file beside ``path``; rename it onto ``path`` only on success.

    A target that exists and is not a regular file (``/dev/null``, a FIFO) is written to
    directly: renaming onto it would replace the device or pipe by a file.

    Parameters
    ----------
    path : str or os.PathLike
        Final file name; ``-`` writes to standard output instead.
    mode : str
        ``"w"`` for text, ``"wb"`` for bytes.
    encoding : str or None
        Text encoding (ignored in binary mode).
    immediate : bool
        Rename at once even inside :func:`write_batch` (for checkpoints of long jobs, which
        must survive an interruption).

    Raises
    ------
    InputError
        When the target is a folder, or its folder does not exist or cannot be written, and
        when writing, closing or renaming fails (``cannot write PATH: No space left on
        device``); the temporary file is removed then.
    """
    outer = _BATCH.get()
    batch = None if immediate else outer
    if str(path) == STDOUT:
        buf = io.BytesIO() if "b" in mode else io.StringIO(newline="")
        yield buf
        data = buf.getvalue()
        if batch is not None:
            batch.stdout.append(data)
        else:
            with _write_errors("standard output"):
                _to_stdout(data)
        return
    path = Path(path)
    check_output_path(path)
    if _is_special(path):
        with _write_errors(path), open(path, mode, **_text_kwargs(mode, encoding)) as fh:
            yield fh
        if outer is not None and str(path) not in outer.written:
            outer.written.append(str(path))
        return
    folder = path.parent if str(path.parent) else Path(".")
    key = file_key(folder)
    if key not in _CLEANED:
        _CLEANED.add(key)
        remove_stale_temporaries(folder)
    tmp = None
    try:
        with signals_held():  # the temporary file exists only once tmp names it
            try:
                fd, tmp = tempfile.mkstemp(
                    prefix=f".{path.name}.clmfit-{os.getpid()}-{HOST_TAG}.", suffix=".tmp",
                    dir=folder)
            except OSError as exc:
                raise InputError(f"{path}: cannot write in {folder} ({exc.strerror})") from None
        with _write_errors(path):
            with os.fdopen(fd, mode, **_text_kwargs(mode, encoding)) as fh:
                yield fh
            os.chmod(tmp, 0o666 & ~_umask())  # mkstemp creates 0600; give the usual mode
            if batch is None:
                os.replace(tmp, path)
        if batch is None:
            if outer is not None and str(path) not in outer.written:
                outer.written.append(str(path))
        else:
            batch.pending.append((tmp, path))
    except BaseException:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        raise


def _to_stdout(data: str | bytes) -> None:
    if isinstance(data, bytes):
        sys.stdout.flush()
        sys.stdout.buffer.write(data)
    else:
        sys.stdout.write(data)


def _text_kwargs(mode: str, encoding: str | None) -> dict:
    return {} if "b" in mode else {"encoding": encoding, "newline": ""}


@contextlib.contextmanager
def _write_errors(path):
    """An OSError from writing, closing or renaming ``path`` as :func:`write_error`.

    A broken pipe stays itself: the command line ends quietly when a reader stops reading.
    """
    try:
        yield
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise write_error(path, exc) from None

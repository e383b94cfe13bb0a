"""Reading a text input file, with one clear error for every way it can fail.

Inputs are bounded: a regular file (not a folder, FIFO or device) of at most
:data:`MAX_FILE_BYTES`, UTF-8 text, lines of at most :data:`MAX_LINE_CHARS` characters;
JSON nested at most :data:`MAX_JSON_DEPTH` deep with numbers of at most
:data:`MAX_NUMBER_CHARS` characters. Anything past these is refused with one line, not read.
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

from clmfit.checks import check_path
from clmfit.errors import InputError

#: Largest input file read [bytes] (the shipped 300 Hz spectra are 0.6 MB).
MAX_FILE_BYTES = 512 * 1024 * 1024
#: Longest line of a text input [characters].
MAX_LINE_CHARS = 100_000
#: Deepest nesting of a JSON input.
MAX_JSON_DEPTH = 32
#: Longest number in a JSON input [characters].
MAX_NUMBER_CHARS = 64


def read_text(path, what: str) -> str:
    """The text of a file, with one clear :class:`InputError` for every way reading can fail.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    what : str
        Its content in words, for the messages.

    Returns
    -------
    str
        The text.
    """
    name = str(check_path(path))
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{name}: no such file") from None
    except OSError as exc:
        raise InputError(f"{name}: cannot read ({exc.strerror})") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError(f"{name}: is a folder, expected {what}")
    if not stat.S_ISREG(info.st_mode):
        raise InputError(f"{name}: not a regular file (a device, pipe or socket); expected "
                         f"{what}")
    if info.st_size > MAX_FILE_BYTES:
        raise InputError(f"{name}: {info.st_size / 2**20:.0f} MiB, larger than the "
                         f"{MAX_FILE_BYTES / 2**20:.0f} MiB clmfit reads; expected {what}")
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(f"{name}: not a text file (expected {what})") from None
    except OSError as exc:
        raise InputError(f"{name}: cannot read ({exc.strerror})") from None
    if "\x00" in text:
        raise InputError(f"{name}: not a text file (expected {what})")
    if len(text) > MAX_LINE_CHARS:
        for number, line in enumerate(text.splitlines(), start=1):
            if len(line) > MAX_LINE_CHARS:
                raise InputError(f"{name}: line {number}: {len(line)} characters, more than "
                                 f"the {MAX_LINE_CHARS} clmfit reads on one line; expected "
                                 f"{what}")
    return text


def parse_json(text: str, name: str):
    """Parse JSON text with bounded nesting and number length; :class:`InputError` otherwise.

    Parameters
    ----------
    text : str
        The JSON text.
    name : str
        The file, for the messages.

    Returns
    -------
    object
        The document.
    """

    def bounded_number(kind):
        def parse(s: str):
            if len(s) > MAX_NUMBER_CHARS:
                raise InputError(f"{name}: a number of {len(s)} characters; expected at most "
                                 f"{MAX_NUMBER_CHARS}")
            return kind(s)
        return parse

    depth = 0
    for ch in text:  # cheap scan: brackets inside strings only make the bound stricter
        if ch in "[{":
            depth += 1
            if depth > MAX_JSON_DEPTH:
                raise InputError(f"{name}: JSON nested more than {MAX_JSON_DEPTH} deep; "
                                 "expected a flat file of parameters")
        elif ch in "]}":
            depth -= 1
    try:
        return json.loads(text, parse_int=bounded_number(int),
                          parse_float=bounded_number(float),
                          parse_constant=_refuse_constant(name))
    except json.JSONDecodeError as exc:
        raise InputError(f"{name}: line {exc.lineno}: not valid JSON ({exc.msg})") from None
    except RecursionError:
        raise InputError(f"{name}: JSON nested too deep") from None


def _refuse_constant(name: str):
    def parse(s: str):
        raise InputError(f"{name}: {s} is not a number JSON allows; expected a finite number")
    return parse


def read_json(path, what: str):
    """The parsed JSON document in ``path`` (bounded as :func:`parse_json`).

    Parameters
    ----------
    path : str or os.PathLike
        The JSON file.
    what : str
        Its content in words, for the messages.

    Returns
    -------
    object
        The document.
    """
    return parse_json(read_text(path, what), str(path))


def is_number(text: str) -> bool:
    """Whether ``text`` parses as a float.

    Parameters
    ----------
    text : str
        The text.

    Returns
    -------
    bool
        Whether :func:`float` accepts it.
    """
    try:
        float(text)
    except ValueError:
        return False
    return True

"""The pieces every CSV reader of clmfit shares: numbers, ``# key: value`` headers, data lines.

One parser for each, so that every reader refuses a bad cell with the same words::

    layers.csv: line 3: column E_pa: 'abc' is not a number
"""

from __future__ import annotations

import math

import numpy as np

from clmfit.errors import InputError

#: What starts a comment line in the CSVs clmfit writes and reads.
COMMENT = "#"


def parse_number(text: str, where: str, finite: bool = True) -> float:
    """The float in one cell, or one :class:`InputError` that starts with ``where``.

    Parameters
    ----------
    text : str
        The cell as written.
    where : str
        What the message names first, e.g. ``"file.csv: line 3: column uz_re"``.
    finite : bool
        Refuse NaN and ±inf (when False they are returned, for a caller that checks the
        value's range itself).

    Returns
    -------
    float
    """
    if not text.strip():
        raise InputError(f"{where}: empty cell, expected a number")
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"{where}: {text.strip()!r} is not a number") from None
    if finite and not math.isfinite(v):
        raise InputError(f"{where}: {text.strip()!r}, expected a finite number")
    return v


def metadata_float(metadata: dict, key: str, name: str, default, positive: bool) -> float:
    """The number under header key ``key`` (``default`` when absent), or one InputError.

    Parameters
    ----------
    metadata : dict
        Header key → text, as :func:`read_header` returns it.
    key, name : str
        The key, and the file named first in a message.
    default : float or None
        Returned when the key is absent.
    positive : bool
        Refuse zero and negative values too (NaN and ±inf are always refused).

    Returns
    -------
    float
        The number.
    """
    if key not in metadata:
        return default
    raw = metadata[key]
    try:
        v = float(raw)
    except ValueError:
        raise InputError(f"{name}: header key {key}: {raw!r} is not a number") from None
    if not math.isfinite(v) or (positive and v <= 0):
        raise InputError(f"{name}: header key {key}: {raw!r}, expected a positive number")
    return v


def format_float(v: float) -> str:
    """A float as the CSV writers write header values and coordinates (10 significant digits).

    Parameters
    ----------
    v : float
        The number.

    Returns
    -------
    str
        The text.
    """
    return f"{v:.10g}"


def one_line(v) -> str:
    """``v`` as text on one line, for a ``# key: value`` header line.

    Parameters
    ----------
    v : object
        The value.

    Returns
    -------
    str
        Its text, line ends replaced by spaces.
    """
    return str(v).replace("\n", " ").replace("\r", " ")


def comment_pair(line: str, prefixes: str | tuple = COMMENT) -> tuple[str, str] | None:
    """``(key, value)`` of a comment line ``# key: value``; None for any other line.

    Parameters
    ----------
    line : str
        One line of a file.
    prefixes : str or tuple of str
        The comment characters (default ``#``).

    Returns
    -------
    tuple of str or None
        Key and value, stripped.
    """
    stripped = line.strip()
    if not stripped.startswith(prefixes):
        return None
    key, sep, value = stripped.lstrip("".join(prefixes)).strip().partition(":")
    if not sep or not key.strip():
        return None
    return key.strip(), value.strip()


def read_header(lines) -> dict[str, str]:
    """The ``# key: value`` lines before the first line that is neither blank nor a comment.

    Parameters
    ----------
    lines : iterable of str
        The file's lines.

    Returns
    -------
    dict
        Key → value as written (a key given twice keeps its last value).
    """
    header: dict[str, str] = {}
    for line in lines:
        stripped = line.strip()
        if not stripped:
            continue
        if not stripped.startswith(COMMENT):
            break
        pair = comment_pair(stripped)
        if pair is not None:
            header[pair[0]] = pair[1]
    return header


def data_lines(text: str) -> list[tuple[int, str]]:
    r"""``(line number, line)`` of every line that is neither blank nor a ``#`` comment.

    Lines are split at ``\n`` only (a ``\r`` before it is dropped), so the numbers are those an
    editor shows whatever other control characters a line holds.

    Parameters
    ----------
    text : str
        The whole file.

    Returns
    -------
    list of (int, str)
        The lines, numbered from 1.
    """
    out = []
    for lineno, line in enumerate(text.split("\n"), start=1):
        line = line.removesuffix("\r")
        if line.strip() and not line.lstrip().startswith(COMMENT):
            out.append((lineno, line))
    return out


def header_and_rows(text: str) -> tuple[dict, list | None, int, list]:
    """The parts of a CSV with a ``# key: value`` header: metadata, column header, data rows.

    Parameters
    ----------
    text : str
        The whole file.

    Returns
    -------
    metadata : dict
        :func:`read_header` of the text.
    header : list of str or None
        The fields of the first line that is neither blank nor a comment (None in a file
        without one).
    header_line : int
        Its line number (0 without one).
    rows : list of (int, list of str)
        Every later line that is neither blank nor a comment: line number and fields as
        written.
    """
    metadata = read_header(text.split("\n"))
    lines = data_lines(text)
    if not lines:
        return metadata, None, 0, []
    (header_line, first), *body = lines
    return (metadata, [h.strip() for h in first.split(",")], header_line,
            [(lineno, line.split(",")) for lineno, line in body])


#: Data rows :func:`table_parts` keeps for :func:`check_last_line` (it reads the last 51).
TAIL_ROWS = 51


def table_parts(text: str) -> tuple[dict, list | None, int, str, list]:
    """The parts of a large CSV with a ``# key: value`` header, without splitting every row.

    Parameters
    ----------
    text : str
        The whole file.

    Returns
    -------
    metadata, header, header_line : as :func:`header_and_rows`
    body : str
        The text after the header line (the data rows, as written).
    tail : list of (int, list of str)
        The last :data:`TAIL_ROWS` data rows, line number and fields (empty: no data rows),
        what :func:`check_last_line` needs.
    """
    lines = text.split("\n")
    metadata = read_header(lines)
    first = next((i for i, line in enumerate(lines)
                  if line.strip() and not line.lstrip().startswith(COMMENT)), None)
    if first is None:
        return metadata, None, 0, "", []
    header = [h.strip() for h in lines[first].removesuffix("\r").split(",")]
    tail = []
    for k in range(len(lines) - 1, first, -1):
        line = lines[k].removesuffix("\r")
        if line.strip() and not line.lstrip().startswith(COMMENT):
            tail.append((k + 1, line.split(",")))
            if len(tail) == TAIL_ROWS:
                break
    tail.reverse()
    body = text[sum(len(line) + 1 for line in lines[:first + 1]):]
    return metadata, header, first + 1, body, tail


def fast_number_array(body: str, n_columns: int) -> np.ndarray | None:
    """The data rows of ``body`` as one float array by numpy's C parser, or None when any of
    them is not plainly ``n_columns`` finite numbers (a comment, a carriage return, a bad or
    missing cell, NaN): the caller then reads them with :func:`number_array`, which names the
    line and column of the first fault.

    Parameters
    ----------
    body : str
        The data rows as written.
    n_columns : int
        Numbers per row.

    Returns
    -------
    numpy.ndarray, shape (n, n_columns), or None
        The numbers.
    """
    import io

    if COMMENT in body or "\r" in body:
        return None
    try:
        data = np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2, dtype=float)
    except ValueError:
        return None
    if data.shape[1] != n_columns or not np.all(np.isfinite(data)):
        return None
    return data


def check_format(metadata: dict, key: str, version: str, name: str, what: str) -> None:
    """Refuse a file whose ``# key: version`` line is missing or of another version.

    ``what`` says in the message which file was expected (e.g. ``"a forces CSV"``).

    Parameters
    ----------
    metadata : dict
        The header of the file (:func:`read_header`).
    key : str
        The format's key (e.g. ``"clmfit-forces"``).
    version : str
        The version expected (e.g. ``"1"``).
    name : str
        The file, for the message.
    what : str
        The file expected, in words.
    """
    found = metadata.get(key)
    if found != version:
        raise InputError(f"{name}: line 1: expected '# {key}: {version}' ({what})"
                         + (f", found version {found!r}" if found else ""))


def number_array(name: str, rows, columns, expected: str) -> np.ndarray:
    """The rows as one (n, len(columns)) float array, or one InputError for the first bad field.

    Parameters
    ----------
    name : str
        The file, for the message.
    rows : sequence of (int, sequence of str)
        The data rows as :func:`header_and_rows` gives them.
    columns : sequence of str
        The column names (a row must hold one field per column).
    expected : str
        What a row holds, in the message of a row of another width.

    Returns
    -------
    numpy.ndarray, shape (n, len(columns))
        The numbers.
    """
    for lineno, fields in rows:
        if len(fields) != len(columns):
            raise InputError(f"{name}: line {lineno}: {len(fields)} fields, expected "
                             f"{len(columns)} ({expected})")
    try:
        data = np.array([f for _, f in rows], dtype=float)
    except ValueError:
        data = None
    if data is None or not np.all(np.isfinite(data)):
        for lineno, fields in rows:  # locate the culprit, with its line and column
            for column, token in zip(columns, fields, strict=True):
                parse_number(token, f"{name}: line {lineno}: column {column}")
    return data


def check_last_line(text: str, name: str, rows, header=None) -> None:
    """Refuse a file cut inside its last number.

    When the text does not end with a newline and its last line is the last data row, the
    last value of that row must be written as the values of its column above it are: with an
    exponent if they all have one, with as many exponent digits as the fewest of theirs, with
    their number of decimals if they all have the same. Otherwise the file was cut short.

    Parameters
    ----------
    text : str
        The whole file.
    name : str
        The file, for the message.
    rows : sequence of (int, sequence of str)
        The data rows: line number and the fields as written.
    header : sequence of str, optional
        Column names, for the message.
    """
    if not rows or not text or text.endswith(("\n", "\r")):
        return
    lineno, fields = rows[-1]
    if lineno != len(text.splitlines()) or not fields:
        return
    c = len(fields) - 1
    above = [f[c] for _, f in rows[-51:-1] if len(f) == len(fields)]
    if not above:
        return
    last = _shape(fields[c])
    shapes = [_shape(t) for t in above]
    exps = [s[1] for s in shapes if s[0]]
    decimals = {s[2] for s in shapes}
    cut = ((last[0] is False and len(exps) == len(shapes))
           or (last[0] and exps and last[1] < min(exps))
           or (len(decimals) == 1 and last[2] != next(iter(decimals))))
    if cut:
        column = header[c] if header is not None and c < len(header) else f"#{c + 1}"
        raise InputError(
            f"{name}: line {lineno}: column {column}: {fields[c].strip()!r} is not written as "
            "the values above it are, and the file ends without a newline: it looks cut short "
            "(an interrupted copy or download); expected the whole file"
        )


def _shape(token: str) -> tuple:
    """(has an exponent, digits of the exponent, decimals of the mantissa) of a number."""
    t = token.strip().lstrip("+-").lower()
    mant, e, exp = t.partition("e")
    decimals = len(mant.partition(".")[2]) if "." in mant else -1
    return (bool(e), len(exp.lstrip("+-")) if e else 0, decimals)


def has_key(head: str, key: str) -> bool:
    """Whether the first lines of a file hold a ``# key: value`` comment (a sniffer's test)."""
    return any(pair is not None and pair[0] == key
               for pair in map(comment_pair, head.split("\n")))


def first_columns(head: str) -> list[str]:
    """The fields of the first line that is neither blank nor a comment ([] when none)."""
    lines = data_lines(head)
    return [c.strip() for c in lines[0][1].split(",")] if lines else []

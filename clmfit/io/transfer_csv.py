"""Read and write the transfer CSV, version 1: free-field transfer functions H(x, y, f).

::

    # clmfit-transfer: 1
    # force_N: 1.0
    # spacing_m: 0.6
    # rayleigh_speed_ms: 182.4
    # any_other_key: value          (soil properties as `clmfit soil` writes them, geometry)
    freq_hz,x_m,y_m,uz_re,uz_im

One row per (frequency, distance, offset): ``uz`` the vertical surface displacement [m] at
(x, y) under ``force_N`` [N] spread over foundation 0; x ≥ 0 on the grid j·spacing from 0 to
x_max (H(−x) = H(x) by symmetry), y the lateral distance from the track axis. Every
(frequency, distance, offset) appears exactly once.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from clmfit.errors import InputError
from clmfit.files.atomic import atomic_write
from clmfit.files.csvtext import (
    check_format,
    check_last_line,
    data_lines,
    fast_number_array,
    format_float,
    header_and_rows,
    metadata_float,
    number_array,
    one_line,
    table_parts,
)
from clmfit.files.text import read_text
from clmfit.io.spectra_records import PITCH_TOLERANCE
from clmfit.provenance import KEY as PROVENANCE_KEY
from clmfit.soil.transfer_result import TransferFunctions

FORMAT_KEY = "clmfit-transfer"
FORMAT_VERSION = "1"
COLUMNS = ("freq_hz", "x_m", "y_m", "uz_re", "uz_im")
#: Most rows written and read (100 frequencies × 8 distances × 2000 offsets): the writer
#: refuses what the reader (``clmfit vibration``) would.
MAX_ROWS = 2_000_000
#: Cost of writing [s per row] (five numbers formatted; measured 6.5 µs on a loaded 2-core
#: machine) and its table's memory [bytes per row] (measured 64).
WRITE_ROW_S = 8e-6
WRITE_ROW_BYTES = 80.0


def check_transfer_rows(shape, what: str = "the transfer CSV") -> int:
    """Raise :class:`InputError` when a table of ``shape`` (frequencies, distances, offsets)
    has more rows than :func:`read_transfer` reads; return the rows.

    Parameters
    ----------
    shape : tuple of int
        Frequencies, distances, offsets.
    what : str
        The file, for the message (default ``"the transfer CSV"``).

    Returns
    -------
    int
        The rows.
    """
    nf, nd, nx = (int(v) for v in shape)
    rows = nf * nd * nx
    if rows > MAX_ROWS:
        raise InputError(f"{what} would have {rows} rows ({nf} frequencies x {nd} distances x "
                         f"{nx} offsets), more than the {MAX_ROWS} clmfit vibration reads: "
                         "fewer frequencies or distances, or a shorter x_max_m")
    return rows


def write_transfer(path, transfer: TransferFunctions) -> None:
    """Write ``transfer`` as the transfer CSV v1 (atomically), displacements for 1 N.

    Parameters
    ----------
    path : str or os.PathLike
        The transfer CSV to write (replaced atomically; ``-`` for standard output).
    transfer : TransferFunctions
        The transfer functions [m/N].
    """
    meta = {k: v for k, v in transfer.metadata.items()
            if k not in (FORMAT_KEY, "force_N", "spacing_m", "rayleigh_speed_ms")}
    meta[PROVENANCE_KEY] = transfer.provenance.to_text()
    nf, nd, nx = transfer.H.shape
    check_transfer_rows(transfer.H.shape, str(path))
    f = np.repeat(transfer.freq_hz, nd * nx)
    y = np.tile(np.repeat(transfer.y_m, nx), nf)
    x = np.tile(transfer.x_m, nf * nd)
    H = transfer.H.ravel()
    with atomic_write(path) as fh:
        fh.write(f"# {FORMAT_KEY}: {FORMAT_VERSION}\n# force_N: 1.0\n"
                 f"# spacing_m: {format_float(transfer.spacing_m)}\n"
                 f"# rayleigh_speed_ms: {format_float(transfer.rayleigh_speed_ms)}\n")
        for k, v in meta.items():
            fh.write(f"# {k}: {one_line(v)}\n")
        fh.write(",".join(COLUMNS) + "\n")
        table = np.column_stack([f, x, y, H.real, H.imag])
        np.savetxt(fh, table, fmt=["%.10g", "%.10g", "%.10g", "%.12e", "%.12e"], delimiter=",")


def read_transfer(path) -> TransferFunctions:
    """Read a transfer CSV v1 into :class:`~clmfit.soil.transfer.TransferFunctions`.

    Parameters
    ----------
    path : str or os.PathLike
        The transfer CSV.

    Returns
    -------
    TransferFunctions
        The transfer functions.

    Raises
    ------
    InputError
        One line naming the file, line and column, for any malformed or incomplete input.
    """
    name = str(path)
    text = read_text(Path(path), "a transfer CSV")
    metadata, header, header_line, body, tail = table_parts(text)
    check_format(metadata, FORMAT_KEY, FORMAT_VERSION, name,
                 "a transfer CSV written by clmfit soil --transfer")
    if header is None or tuple(header) != COLUMNS:
        raise InputError(f"{name}: line {header_line or len(text.splitlines())}: expected the "
                         f"header '{','.join(COLUMNS)}'")
    if not tail:
        raise InputError(f"{name}: no data rows after the header on line {header_line}")
    check_last_line(text, name, tail, header)
    data = fast_number_array(body, len(COLUMNS))
    if data is None:  # some row is not plain numbers: the slow reader names it
        rows = header_and_rows(text)[3]
        _check_rows(name, len(rows))
        data = number_array(name, rows, COLUMNS, ','.join(COLUMNS))
    _check_rows(name, len(data))
    force = metadata_float(metadata, "force_N", name, default=1.0, positive=True)
    spacing = metadata_float(metadata, "spacing_m", name, default=None, positive=True)
    speed = metadata_float(metadata, "rayleigh_speed_ms", name, default=None, positive=True)
    for key, v in (("spacing_m", spacing), ("rayleigh_speed_ms", speed)):
        if v is None:
            raise InputError(f"{name}: header key {key} missing (a transfer CSV written by "
                             "clmfit soil --transfer has it)")
    return _assemble(name, data, _RowLines(text), force, spacing, speed, metadata)


def _check_rows(name: str, n: int) -> None:
    if n > MAX_ROWS:
        raise InputError(f"{name}: {n} rows, more than the {MAX_ROWS} clmfit reads")


class _RowLines:
    """The line number of each data row, found only when a message needs one."""

    def __init__(self, text: str):
        self._text = text
        self._numbers = None

    def __getitem__(self, i: int) -> int:
        if self._numbers is None:  # the header is the first data line
            self._numbers = [n for n, _ in data_lines(self._text)][1:]
        return self._numbers[i]


def _assemble(name, data, lines, force, spacing, speed, metadata) -> TransferFunctions:
    f, x, y = data[:, 0], data[:, 1], data[:, 2]
    for col, values, lo in (("freq_hz", f, 0.0), ("y_m", y, 0.0)):
        bad = values <= lo
        if bad.any():
            i = int(np.argmax(bad))
            raise InputError(f"{name}: line {lines[i]}: column {col}: {values[i]:g}, expected "
                             "a value > 0")
    j = np.rint(x / spacing)
    bad = (np.abs(x - j * spacing) > PITCH_TOLERANCE * spacing) | (j < 0)
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"{name}: line {lines[i]}: column x_m: {x[i]:g} is not a multiple "
                         f"j >= 0 of spacing_m = {spacing:g}")
    freqs, fi = np.unique(f, return_inverse=True)
    ys, yi = np.unique(y, return_inverse=True)
    nx = int(j.max()) + 1
    count = freqs.size * ys.size * nx
    if count != f.size:
        raise InputError(f"{name}: {f.size} rows, expected one per frequency, distance and "
                         f"offset 0..{(nx - 1) * spacing:g} m ({freqs.size} x {ys.size} x {nx} "
                         f"= {count})")
    H = np.full((freqs.size, ys.size, nx), np.nan + 0j)
    idx = (fi, yi, j.astype(int))
    flat = np.ravel_multi_index(idx, H.shape)
    order = np.argsort(flat, kind="stable")
    dup = np.flatnonzero(np.diff(flat[order]) == 0)
    if dup.size:
        i = int(order[dup[0] + 1])
        raise InputError(f"{name}: line {lines[i]}: frequency {f[i]:g} Hz, x = {x[i]:g} m, "
                         f"y = {y[i]:g} m appears twice")
    H[idx] = (data[:, 3] + 1j * data[:, 4]) / force
    if not math.isclose(float(np.abs(H).max()), 0.0) and not np.all(np.abs(H[:, :, 0]) > 0):
        raise InputError(f"{name}: the displacement at x = 0 is zero at some frequency; a "
                         "force on a soil always moves it")
    return TransferFunctions(freqs, np.arange(nx) * spacing, ys, H, spacing, speed,
                             dict(metadata), name)


def sniff(head: str) -> bool:
    """Whether the first lines of a file carry the ``# clmfit-transfer`` key."""
    from clmfit.files.csvtext import has_key

    return has_key(head, FORMAT_KEY)

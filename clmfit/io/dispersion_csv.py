"""Read and write the dispersion CSV, version 1: Rayleigh modes of a layered soil.

::

    # clmfit-dispersion: 1
    # provenance: {...}                 (the soil's profile, the band, the clmfit version)
    # modes: 3
    # rayleigh_speed_m_s: 181.88        (a homogeneous soil only)
    freq_hz,mode,phase_velocity_m_s,group_velocity_m_s

One row per frequency and mode (0 the fundamental), ``nan`` where the mode does not exist
there; the numbers are written with 17 significant digits, so a file read back gives the same
curves to the last bit. The text is :meth:`clmfit.soil.dispersion.DispersionCurves.csv_text`.
"""

from __future__ import annotations

import math

import numpy as np

from clmfit.errors import InputError
from clmfit.files.atomic import atomic_write
from clmfit.files.csvtext import (
    check_format,
    header_and_rows,
    metadata_float,
    number_array,
)
from clmfit.files.text import read_text
from clmfit.provenance import stored
from clmfit.soil.dispersion import COLUMNS, MAX_MODES, DispersionCurves

FORMAT_KEY = "clmfit-dispersion"
FORMAT_VERSION = "1"


def sniff(head: str) -> bool:
    """Whether the first lines of a file are a dispersion CSV's (``# clmfit-dispersion``).

    Parameters
    ----------
    head : str
        The first :data:`clmfit.files.formats.SNIFF_LINES` lines of a file.

    Returns
    -------
    bool
        Whether it is a dispersion CSV.
    """
    return head.lstrip().startswith(f"# {FORMAT_KEY}:")


def write_dispersion(path, curves: DispersionCurves) -> None:
    """Write ``curves`` as the dispersion CSV v1 (atomically; inside a batch of outputs).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file (``-``: standard output).
    curves : DispersionCurves
        What to write.
    """
    with atomic_write(path) as fh:
        fh.write(curves.csv_text())


def read_dispersion(path) -> DispersionCurves:
    """Read a dispersion CSV v1 back into :class:`~clmfit.soil.dispersion.DispersionCurves`.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.

    Returns
    -------
    DispersionCurves
        The curves, their provenance and (a homogeneous soil) the Rayleigh speed.

    Raises
    ------
    InputError
        One line naming the file (and line, column) for a malformed or incomplete file.
    """
    name = str(path)
    text = read_text(path, "a dispersion CSV")
    metadata, header, header_line, rows = header_and_rows(text)
    check_format(metadata, FORMAT_KEY, FORMAT_VERSION, name,
                 "a dispersion CSV written by clmfit dispersion")
    if header is None or tuple(header) != COLUMNS:
        raise InputError(f"{name}: line {header_line or 1}: expected the header "
                         f"'{','.join(COLUMNS)}'")
    if not rows:
        raise InputError(f"{name}: no data rows after the header on line {header_line}")
    data = _numbers(name, rows)
    modes = int(metadata_float(metadata, "modes", name, default=None, positive=True) or 0)
    if not 1 <= modes <= MAX_MODES:
        raise InputError(f"{name}: header key modes missing or not 1 to {MAX_MODES}")
    if len(data) % modes or not np.array_equal(data[:, 1], np.tile(np.arange(modes),
                                                                   len(data) // modes)):
        raise InputError(f"{name}: expected {modes} rows (modes 0 to {modes - 1}, in order) "
                         "per frequency")
    table = data.reshape(-1, modes, 4)
    f = table[:, 0, 0]
    if not np.all(table[:, :, 0] == f[:, None]) or np.any(np.diff(f) <= 0) or f[0] <= 0:
        raise InputError(f"{name}: column freq_hz: expected positive frequencies, increasing, "
                         "the same on the rows of one frequency")
    cr = None
    if "rayleigh_speed_m_s" in metadata:
        cr = metadata_float(metadata, "rayleigh_speed_m_s", name, default=None, positive=True)
    prov = stored(metadata, "dispersion", name)
    return DispersionCurves(f, table[:, :, 2].T, table[:, :, 3].T, prov, cr, name)


def _numbers(name: str, rows) -> np.ndarray:
    """The rows as floats; ``nan`` only in the velocity columns."""
    cells = [[c.strip() for c in fields] for _, fields in rows]
    nan_ok = [[("0" if i >= 2 and c.lower() == "nan" else c) for i, c in enumerate(r)]
              for r in cells]
    data = number_array(name, [(n, r) for (n, _), r in zip(rows, nan_ok, strict=True)],
                        COLUMNS, ",".join(COLUMNS))
    for k, r in enumerate(cells):
        for i in (2, 3):
            if r[i].lower() == "nan":
                data[k, i] = math.nan
    bad = (data[:, 2:] <= 0) & np.isfinite(data[:, 2:])
    if bad.any():
        k = int(np.argmax(bad.any(axis=1)))
        raise InputError(f"{name}: line {rows[k][0]}: expected velocities > 0 [m/s] or nan")
    return data

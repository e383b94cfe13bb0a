"""Reader of rail irregularity profiles: a CSV file with columns ``x_m`` and ``z_m``.

``x_m`` is the position along the rail [m] (0 at the first sleeper of the simulated track),
strictly increasing; ``z_m`` the height of the rail top above its nominal line [m] (positive up,
a bump). Lines beginning with ``#`` are comments. Extra columns are an error, so a file meant for
something else is not read silently.
"""

from __future__ import annotations

import csv
import math

import numpy as np

from clmfit.errors import InputError
from clmfit.files.csvtext import data_lines
from clmfit.files.text import read_text

COLUMNS = ("x_m", "z_m")


def read_irregularity(path) -> tuple[np.ndarray, np.ndarray]:
    """Read a profile.

    Parameters
    ----------
    path : str or os.PathLike
        The profile CSV (``x_m,z_m``).

    Returns
    -------
    (x, z) : two numpy.ndarray
        Positions [m] and rail-top heights [m].

    Raises
    ------
    InputError
        Missing file, wrong columns, non-numbers, positions not increasing, fewer than 2 rows.
    """
    name = str(path)
    text = read_text(path, "an irregularity CSV (x_m,z_m)")
    lines = data_lines(text)
    if not lines:
        raise InputError(f"{name}: empty; expected a header {','.join(COLUMNS)} and rows")
    header_no, header_line = lines[0]
    header = [h.strip() for h in next(csv.reader([header_line]))]
    if tuple(header) != COLUMNS:
        raise InputError(
            f"{name}: line {header_no}: columns {','.join(header)}; expected exactly "
            f"{','.join(COLUMNS)} (position [m], rail-top height [m], positive up)"
        )
    xs, zs = [], []
    for lineno, line in lines[1:]:
        row = next(csv.reader([line]))
        if len(row) != 2:
            raise InputError(f"{name}: line {lineno}: {len(row)} values, expected 2 (x_m, z_m)")
        vals = []
        for col, cell in zip(COLUMNS, row, strict=True):
            try:
                v = float(cell)
            except ValueError:
                raise InputError(
                    f"{name}: line {lineno}: {col} = {cell!r} is not a number"
                ) from None
            if not math.isfinite(v):
                raise InputError(f"{name}: line {lineno}: {col} = {cell!r} is not finite")
            vals.append(v)
        xs.append(vals[0])
        zs.append(vals[1])
    if len(xs) < 2:
        raise InputError(f"{name}: needs at least 2 rows of {','.join(COLUMNS)}")
    x = np.array(xs)
    bad = np.nonzero(np.diff(x) <= 0)[0]
    if bad.size:
        raise InputError(f"{name}: x_m must increase strictly (row {bad[0] + 2} of the data)")
    return x, np.array(zs)


def sniff(head: str) -> bool:
    """Whether the first data line of a file is the irregularity header ``x_m,z_m``."""
    from clmfit.files.csvtext import first_columns

    return tuple(first_columns(head)) == COLUMNS

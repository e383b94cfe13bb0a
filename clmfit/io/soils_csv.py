"""Read the soils CSV of ``clmfit predict``: one soil per row, columns ``E_pa,rho_kgm3,nu,beta_s``.

::

    E_pa,rho_kgm3,nu,beta_s
    160e6,1600,0.30,4e-4

All SI (E [Pa], ρ [kg/m³], ν [-], β [s]); other columns are kept and written back next to the
prediction. Lines starting with ``#`` are comments. The columns of a direct calibration (those
of a clmfit dataset, :data:`clmfit.surrogate.dataset_table.RESULT_COLUMNS`) are renamed
``direct_<name>`` in the output (:func:`output_columns`), so that no row mixes two sources.
"""

from __future__ import annotations

import csv
import warnings

import numpy as np

from clmfit.errors import ClmfitWarning, InputError
from clmfit.files.csvtext import data_lines, parse_number

#: Prefix of the input columns that hold a direct calibration, in the output CSV.
DIRECT_PREFIX = "direct_"


def output_columns(header, source: str) -> list:
    """The input columns as the output CSV names them: a direct calibration's get
    :data:`DIRECT_PREFIX`.

    Parameters
    ----------
    header : list of str
        The input's column names.
    source : str
        The file, for the message when two names clash.

    Returns
    -------
    list of str
        The names.
    """
    from clmfit.surrogate.dataset_table import RESULT_COLUMNS

    out = [f"{DIRECT_PREFIX}{c}" if c in RESULT_COLUMNS else c for c in header]
    clash = sorted({c for c in out if out.count(c) > 1})
    if clash:
        raise InputError(f"{source}: column {clash[0]} appears twice once the direct "
                         f"calibration's columns are renamed {DIRECT_PREFIX}<name>; rename it")
    return out


def read_soils_csv(path):
    """Read a CSV of soils with columns E_pa,rho_kgm3,nu,beta_s (SI), other columns kept.

    Every soil is checked as ``clmfit soil`` checks it
    (:func:`clmfit.soil.properties.check_property`): an empty cell, a non-number (``True``
    included), NaN/Inf or a non-physical value is refused naming the file, line and column; a
    value outside the typical range warns once per column.

    Parameters
    ----------
    path : str or os.PathLike
        The soils CSV.

    Returns
    -------
    header : list of str
        The column names.
    rows : list of list of str
        The cells of each row, as read.
    soils : numpy.ndarray, shape (n, 4)
        E [Pa], ρ [kg/m³], ν [-], β [s] of each row.
    """
    from clmfit.files.text import read_text
    from clmfit.soil.properties import INPUT_NAMES, check_property

    name = str(path)
    want = ",".join(INPUT_NAMES)
    text = read_text(path, f"a soils CSV with columns {want}")
    header, header_line, rows = None, 0, []
    for lineno, line in data_lines(text):
        fields = [f.strip() for f in next(csv.reader([line]), [])]
        if header is None:
            header, header_line = fields, lineno
            continue
        if len(fields) != len(header):
            raise InputError(f"{name}: line {lineno}: {len(fields)} fields, expected "
                             f"{len(header)} ({','.join(header)})")
        rows.append((lineno, fields))
    if header is None:
        raise InputError(f"{name}: empty file; expected a header with columns {want} (SI units)")
    missing = [c for c in INPUT_NAMES if c not in header]
    if missing:
        raise InputError(f"{name}: line {header_line}: missing column(s) {', '.join(missing)}; "
                         f"expected {want} (SI units)")
    twice = sorted({c for c in header if header.count(c) > 1})
    if twice:
        raise InputError(f"{name}: line {header_line}: column {twice[0]} appears twice")
    if not rows:
        raise InputError(f"{name}: no soils after the header on line {header_line}")
    cols = [header.index(c) for c in INPUT_NAMES]
    soils = np.empty((len(rows), len(INPUT_NAMES)))
    first_warning, n_warned = {}, dict.fromkeys(INPUT_NAMES, 0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for r, (lineno, fields) in enumerate(rows):
            for k, (field, c) in enumerate(zip(INPUT_NAMES, cols, strict=True)):
                where = f"{name}: line {lineno}: column {field}"
                before = len(caught)
                value = parse_number(fields[c], where, finite=False)  # check_property says
                soils[r, k] = check_property(field, value, where)
                if len(caught) > before:
                    first_warning.setdefault(field, caught[-1].message)
                    n_warned[field] += 1
    for field, message in first_warning.items():
        more = n_warned[field] - 1
        warnings.warn(f"{message}{f' (and {more} more row(s))' if more else ''}", ClmfitWarning,
                      stacklevel=2)
    return header, [fields for _, fields in rows], soils


def sniff(head: str) -> bool:
    """Whether a file looks like a soils CSV (what ``clmfit predict --csv`` reads, and writes
    with the parameters added): the four soil columns, no layer thickness, no clmfit key.
    """
    from clmfit.files.csvtext import first_columns
    from clmfit.soil.properties import INPUT_NAMES

    columns = first_columns(head)
    return (set(INPUT_NAMES) <= set(columns) and "thickness_m" not in columns
            and not any(line.lstrip("# ").startswith("clmfit-") for line in head.splitlines()
                        if line.startswith("#")))

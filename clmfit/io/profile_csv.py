"""Read a soil profile CSV (``layers.csv``): one row per layer, top down, the half-space last.

::

    thickness_m,E_pa,rho_kgm3,nu,beta_s
    2.0,60e6,1800,0.35,4e-4
    ,160e6,1900,0.30,4e-4

The last row has an empty thickness (or ``inf``): it is the half-space. A hysteretic damping
ratio column ``xi`` may replace ``beta_s`` (the profile then uses E* = E(1 + 2iξ)). Lines
starting with ``#`` are comments.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from clmfit.errors import InputError
from clmfit.files.csvtext import data_lines, parse_number
from clmfit.files.text import read_text
from clmfit.soil.profile import DAMPING_FIELDS, MAX_LAYERS, Layer, SoilProfile

REQUIRED = ("thickness_m", "E_pa", "rho_kgm3", "nu")

#: Messages name the columns as the file does.
_COLUMNS = {c: c for c in (*REQUIRED, *DAMPING_FIELDS.values())}


def read_profile(path) -> SoilProfile:
    """Read and validate a layered soil profile.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.

    Returns
    -------
    SoilProfile
        Damping model ``"stiffness"`` with a ``beta_s`` column, ``"hysteretic"`` with ``xi``.

    Raises
    ------
    InputError
        Naming the file, line and column at fault: a value outside the physical range of
        :mod:`clmfit.soil.properties` (``layers.csv: line 3: E_pa = 160 Pa: …``), more than
        :data:`clmfit.soil.profile.MAX_LAYERS` layers, a misplaced half-space.

    Warns
    -----
    ClmfitWarning
        A value outside the typical range of soils, with its line.
    """
    path = Path(path)
    name = str(path)
    text = read_text(path, "a soil profile CSV")
    header, rows = None, []
    for lineno, line in data_lines(text):
        fields = [f.strip() for f in next(csv.reader([line]))]
        if header is None:
            header, header_line = fields, lineno
        else:
            rows.append((lineno, fields))
    if header is None:
        raise InputError(f"{name}: empty file; expected a header 'thickness_m,E_pa,rho_kgm3,nu,"
                         "beta_s' (or xi instead of beta_s)")
    missing = [c for c in REQUIRED if c not in header]
    has_beta, has_xi = "beta_s" in header, "xi" in header
    if missing or has_beta == has_xi:
        want = "exactly one of beta_s or xi" if not missing else ", ".join(missing)
        raise InputError(f"{name}: line {header_line}: missing or ambiguous column(s): {want}; "
                         "expected 'thickness_m,E_pa,rho_kgm3,nu,beta_s' (or xi)")
    if not rows:
        raise InputError(f"{name}: no layers after the header on line {header_line}")
    if len(rows) > MAX_LAYERS + 1:
        raise InputError(f"{name}: {len(rows)} rows after the header on line {header_line}; at "
                         f"most {MAX_LAYERS} layers and the half-space are accepted")
    damping = "stiffness" if has_beta else "hysteretic"
    damp = DAMPING_FIELDS[damping]
    layers = []
    for i, (lineno, fields) in enumerate(rows):
        if len(fields) != len(header):
            raise InputError(f"{name}: line {lineno}: {len(fields)} fields, expected "
                             f"{len(header)} ({','.join(header)})")
        rec = dict(zip(header, fields, strict=True))
        where = f"{name}: line {lineno}"
        last = i == len(rows) - 1
        t_text = rec["thickness_m"]
        if t_text == "" or t_text.lower() == "inf":
            if not last:
                raise InputError(f"{name}: line {lineno}: empty thickness (a half-space) before "
                                 "the last row; only the last row may be the half-space")
            thickness = math.inf
        else:
            thickness = parse_number(t_text, f"{where}: column thickness_m")
            if last:
                raise InputError(f"{name}: line {lineno}: the last row has a thickness of "
                                 f"{t_text} m; expected an empty thickness there (the half-space)")
        values = {c: parse_number(rec[c], f"{where}: column {c}")
                  for c in ("E_pa", "rho_kgm3", "nu", damp)}
        layer = Layer(thickness, values["E_pa"], values["rho_kgm3"], values["nu"],
                      **{damp: values[damp]})
        layer.validate(f"{name}: line {lineno}", damping, _COLUMNS)
        layers.append(layer)
    # Every row was checked (and warned about) above, with its line.
    return SoilProfile(tuple(layers), damping).validate(name, warn=False)


def sniff(head: str) -> bool:
    """Whether the first data line of a file is a soil profile's header (``thickness_m``, …)."""
    from clmfit.files.csvtext import first_columns

    return set(REQUIRED) <= set(first_columns(head))

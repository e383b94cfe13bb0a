"""One entry point for every spectra input: pick the reader by extension and content.

* ``.rpt`` files, or text whose first table heading starts with ``X`` and names ``U:U3``
  curves → :func:`clmfit.io.abaqus.read_abaqus_report` (needs a node table);
* a spectra CSV v1 (``# clmfit-spectra: 1``, or a header with ``freq_hz``) →
  :func:`clmfit.io.spectra_csv.read_spectra`;
* anything else → :func:`clmfit.io.table.read_table`, which needs a column map.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from clmfit.errors import InputError
from clmfit.io.abaqus import X_HEADINGS, read_abaqus_report
from clmfit.io.nodes import read_node_table
from clmfit.io.spectra_csv import FORMAT_KEY, read_spectra
from clmfit.io.table import read_table
from clmfit.io.text import read_text
from clmfit.io.units import normalise_freq_unit
from clmfit.spectra import Spectra

_SNIFF_LINES = 200


def detect_format(path) -> str:
    """``"abaqus"``, ``"spectra-csv"`` or ``"table"`` for one input file."""
    p = Path(path)
    if p.suffix.lower() == ".rpt":
        return "abaqus"
    text = read_text(p, "a spectra file")
    seen_text = False
    for line in text.splitlines()[:_SNIFF_LINES]:
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            if s.lstrip("#").strip().startswith(FORMAT_KEY):
                return "spectra-csv"
            continue
        heads = re.split(r"\s{2,}", s)
        if heads[0].upper() in X_HEADINGS and len(heads) >= 2 and ":" in heads[1]:
            return "abaqus"
        cols = [c.strip() for c in s.split(",")]
        if "freq_hz" in cols:  # a spectra CSV v1, perhaps a broken one: read_spectra says
            return "spectra-csv"
        if any(d in s for d in ",;\t") or s[0].isdigit() or s[0] in "+-.":
            return "table"
        seen_text = True  # a report's header block, a whitespace table's header: read on
    return "table" if seen_text else "spectra-csv"  # an empty file: read_spectra says so


def load_spectra(
    path,
    *,
    nodes=None,
    spacing_m: float | None = None,
    freq_unit: str = "hz",
    force_n: float | None = None,
    columns=None,
) -> Spectra:
    """Read spectra from a spectra CSV v1, an ABAQUS XY report or a generic table.

    Parameters
    ----------
    path : str, os.PathLike or sequence of them
        The input; several files only for ABAQUS reports (one file per part).
    nodes : str, os.PathLike or NodeTable, optional
        The node table ``node,x_m[,y_m]`` (needed for ABAQUS reports and for tables with a
        ``node`` column).
    spacing_m : float, optional
        Foundation pitch [m] (FE exports only; inferred from the positions when None).
    freq_unit : str
        ``"hz"`` or ``"rad/s"`` (FE exports only).
    force_n : float, optional
        Force amplitude [N] (FE exports only; else from the header, else 1 N).
    columns : str or dict, optional
        Column map of a generic table (see :func:`clmfit.io.table.parse_columns`).

    Returns
    -------
    Spectra
        The same object whatever the source; provenance in ``metadata``. A frequency unit
        that looks wrong is reported with :class:`clmfit.errors.ClmfitWarning`.

    Raises
    ------
    InputError
        One line naming the file, line or option at fault.
    """
    paths = [path] if isinstance(path, (str, Path)) else list(path)
    if not paths:
        raise InputError("no input file given")
    unit = normalise_freq_unit(freq_unit)
    if spacing_m is not None and not (math.isfinite(spacing_m) and spacing_m > 0):
        raise InputError(f"--spacing {spacing_m:g}: expected a positive foundation pitch [m] "
                         "(the distance between neighbouring foundations)")
    node_table = nodes
    if isinstance(nodes, (str, Path)):
        node_table = read_node_table(nodes)
    kinds = {str(p): ("table" if columns is not None else detect_format(p)) for p in paths}
    if len(paths) > 1 and set(kinds.values()) != {"abaqus"}:
        others = [p for p, k in kinds.items() if k != "abaqus"]
        raise InputError(
            f"{others[0]}: several inputs are read only as ABAQUS reports (one per part); "
            "this file is not one"
        )
    kind = kinds[str(paths[0])]
    if kind == "abaqus":
        if node_table is None:
            raise InputError(
                f"{paths[0]}: an ABAQUS report names nodes; give --nodes NODES.csv "
                "(columns node,x_m[,y_m])"
            )
        return read_abaqus_report(paths, nodes=node_table, spacing_m=spacing_m,
                                  freq_unit=unit, force_n=force_n)
    if kind == "spectra-csv":
        given = [opt for opt, val in (("--nodes", nodes), ("--spacing", spacing_m),
                                      ("--force", force_n)) if val is not None]
        if unit != "hz":
            given.append("--freq-unit")
        if given:
            raise InputError(
                f"{paths[0]}: a spectra CSV v1 carries its own units, force and pitch; "
                f"{', '.join(given)} apply to FE exports only"
            )
        return read_spectra(paths[0])
    if columns is None:
        raise InputError(
            f"{paths[0]}: neither a spectra CSV v1 nor an ABAQUS report (.rpt); for another "
            "table give --columns freq=..,node=..,re=..,im=.. (or mag=..,phase=..)"
        )
    return read_table(paths[0], columns=columns, nodes=node_table, spacing_m=spacing_m,
                      freq_unit=unit, force_n=force_n)

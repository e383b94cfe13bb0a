"""One entry point for every spectra input: the format comes from the registry.

:func:`clmfit.files.formats.find_format` picks it (an explicit ``format=``, the suffix, the first
lines): a spectra CSV v1 (``# clmfit-spectra: 1`` or a ``freq_hz`` header), an ABAQUS XY report
(``.rpt``, or a table heading ``X`` then ``U:U3`` curves; needs a node table), or a generic table
read with a column map.
"""

from __future__ import annotations

import math
from pathlib import Path

from clmfit.errors import InputError
from clmfit.files.formats import as_paths, find_format
from clmfit.files.units import normalise_freq_unit
from clmfit.io.nodes import read_node_table
from clmfit.spectra import Spectra, spectra_arg  # noqa: F401 (spectra_arg re-exported)


def detect_format(path) -> str:
    """The registry's name of one spectra input's format (``"spectra-csv"``, ``"abaqus"``,
    ``"table"``, …).

    Parameters
    ----------
    path : str, os.PathLike or sequence of them
        The input.

    Returns
    -------
    str
        The format's name.
    """
    return find_format(path).name


def load_spectra(
    path,
    format: str | None = None,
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
        The input; several files only for a format that reads several (ABAQUS reports, one
        file per part).
    format : str, optional
        A name of :func:`clmfit.files.formats.format_names` (default: from the suffix and the
        content; ``"table"`` when ``columns`` is given).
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
    paths = as_paths(path)
    if not paths:
        raise InputError("no input file given")
    unit = normalise_freq_unit(freq_unit)
    if spacing_m is not None and not (math.isfinite(spacing_m) and spacing_m > 0):
        raise InputError(f"spacing_m {spacing_m:g}: expected a positive foundation pitch [m] "
                         "(the distance between neighbouring foundations)", field="spacing_m")
    node_table = read_node_table(nodes) if isinstance(nodes, (str, Path)) else nodes
    name = format if format is not None else ("table" if columns is not None else None)
    found = {str(p): find_format(p, name) for p in paths}
    fmt = found[str(paths[0])]
    if len(paths) > 1:
        other = next((p for p, f in found.items() if f != fmt or not f.several), None)
        if other is not None:
            raise InputError(
                f"{other}: several inputs are read only as ABAQUS reports (one per part); "
                "this file is not one"
            )
    return fmt.read(paths, nodes=node_table, spacing_m=spacing_m, freq_unit=unit,
                    force_n=force_n, columns=columns)

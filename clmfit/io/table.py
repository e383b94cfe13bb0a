"""Read a generic table of nodal displacements over frequency (COMSOL, Plaxis, Code_Aster…).

One row per (frequency, node), in a CSV (``,`` ``;`` or tab separated) or whitespace table,
with a column map that says which column holds what::

    freq=Freq,node=NodeID,re=uz_real,im=uz_imag        real and imaginary parts [m]
    freq=f,node=n,mag=amp,phase=phi                     magnitude [m] and phase [deg]
    freq=1,x=2,re=3,im=4                                columns by 1-based position

``node`` needs a node table (:mod:`clmfit.io.nodes`), whose nodes of one foundation are
averaged; ``x`` gives the foundation position [m] directly instead. Lines starting with ``#``
or ``%`` are comments; ``# force_N: 1000`` in them gives the force amplitude.
"""

from __future__ import annotations

import csv
import math
import re

import numpy as np

from clmfit.errors import InputError
from clmfit.files.csvtext import check_last_line, comment_pair, parse_number
from clmfit.files.formats import as_paths
from clmfit.files.text import is_number, read_text
from clmfit.files.units import (
    check_frequency_unit,
    header_force,
    normalise_freq_unit,
    per_newton,
    resolve_force,
    to_hz,
)
from clmfit.io.nodes import NodeTable, foundation_means, node_key
from clmfit.io.spectra_records import spectra_from_records
from clmfit.spectra import Spectra

FORMAT_NAME = "table"
COLUMN_KEYS = ("freq", "node", "x", "re", "im", "mag", "phase")
_COMMENT = ("#", "%")


def parse_columns(text) -> dict[str, str]:
    """Parse a column map ``freq=..,node=..,re=..,im=..`` (or ``mag=..,phase=..``, ``x=..``).

    Parameters
    ----------
    text : str or dict
        The map as given on the command line (a dict is checked and returned).

    Returns
    -------
    dict
        Standard name → column name (or 1-based position as a string).
    """
    if isinstance(text, dict):
        mapping = {str(k).strip().lower(): str(v).strip() for k, v in text.items()}
    else:
        mapping = {}
        for item in str(text).split(","):
            if not item.strip():
                continue
            key, sep, value = item.partition("=")
            key = key.strip().lower()
            if not sep or not value.strip():
                raise InputError(
                    f"columns: {item.strip()!r} is not KEY=COLUMN; expected e.g. "
                    "'freq=f,node=node,re=uz_re,im=uz_im'", field="columns"
                )
            if key in mapping:
                raise InputError(f"columns: {key} given twice", field="columns")
            mapping[key] = value.strip()
    unknown = [k for k in mapping if k not in COLUMN_KEYS]
    if unknown:
        raise InputError(
            f"columns: unknown key(s) {', '.join(unknown)}; expected {', '.join(COLUMN_KEYS)}",
            field="columns"
        )
    problems = []
    if "freq" not in mapping:
        problems.append("freq")
    if ("node" in mapping) == ("x" in mapping):
        problems.append("exactly one of node or x")
    cart, polar = {"re", "im"} & set(mapping), {"mag", "phase"} & set(mapping)
    if not ((cart == {"re", "im"} and not polar) or (polar == {"mag", "phase"} and not cart)):
        problems.append("re and im, or mag and phase")
    if problems:
        raise InputError(f"columns: expected {'; '.join(problems)} (got {_show(mapping)})",
                         field="columns")
    return mapping


def read_table(
    path,
    *,
    columns,
    nodes: NodeTable | None = None,
    spacing_m: float | None = None,
    freq_unit: str = "hz",
    force_n: float | None = None,
) -> Spectra:
    """Read a generic table of vertical displacements into a :class:`Spectra`.

    Parameters
    ----------
    path : str or os.PathLike
        The table.
    columns : str or dict
        The column map (see :func:`parse_columns`).
    nodes : NodeTable, optional
        Needed when the map has ``node``.
    spacing_m : float, optional
        Foundation pitch [m]; inferred when None.
    freq_unit : str
        ``"hz"`` or ``"rad/s"``.
    force_n : float, optional
        Force amplitude [N]; else ``force_N`` in the comments, else 1 N.

    Returns
    -------
    Spectra
        With the provenance (file, column map, node map, units) in its metadata.

    Raises
    ------
    InputError
        Naming the file and line: a column not in the header, a bad number, a node missing
        from the node table, a frequency of one node that does not increase.
    """
    name = str(path)
    mapping = parse_columns(columns)
    unit = normalise_freq_unit(freq_unit)
    if "node" in mapping and nodes is None:
        raise InputError(f"{name}: the column map names a node column; give nodes=NODES.csv",
                         field="nodes")
    text = read_text(path, "a table")
    header_keys: dict[str, str] = {}
    header: list[str] | None = None
    header_line = 0
    delim: str | None = None
    rows: list[tuple[int, list[str]]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith(_COMMENT):
            pair = comment_pair(stripped, _COMMENT)
            if pair is not None and not rows:
                header_keys.setdefault(*pair)
            continue
        if delim is None:
            delim = _delimiter(stripped)
        fields = _split(line, delim)
        if header is None and not rows and not all(is_number(f) for f in fields):
            header, header_line = fields, lineno
            continue
        rows.append((lineno, fields))
    if not rows:
        raise InputError(f"{name}: no data rows")
    check_last_line(text, name, rows, header)
    width = len(rows[0][1])
    index = {k: _column_index(name, header, header_line, k, v, width)
             for k, v in mapping.items()}

    freq, pos, node, uz, lines = [], [], [], [], []
    last: dict[str, tuple] = {}
    used: set = set()
    for lineno, fields in rows:
        if len(fields) != width:
            raise InputError(f"{name}: line {lineno}: {len(fields)} fields, expected {width}")

        def num(key, lineno=lineno, fields=fields):
            return parse_number(fields[index[key]],
                                f"{name}: line {lineno}: column {_label(header, index[key])}")

        f = num("freq")
        if "node" in mapping:
            raw = fields[index["node"]].strip()
            inst, label = node_key(raw)
            key = nodes.entry(inst, label, f"{name}: line {lineno}: ")
            if key is None:
                raise InputError(
                    f"{name}: line {lineno}: node {raw!r} is not in the node table {nodes.path}"
                )
            used.add(key)
            xpos = nodes.x_m[key]
            who = raw
        else:
            xpos = num("x")
            who = f"x = {xpos:g} m"
        if who in last and f <= last[who][0]:
            raise InputError(
                f"{name}: line {lineno}: frequency {f:g} after {last[who][0]:g} (line "
                f"{last[who][1]}) for {who}; the frequencies of each node must increase"
            )
        last[who] = (f, lineno)
        if "re" in mapping:
            z = complex(num("re"), num("im"))
        else:
            z = num("mag") * np.exp(1j * math.radians(num("phase")))
        freq.append(f)
        pos.append(xpos)
        node.append(who)
        uz.append(z)
        lines.append(lineno)

    if "node" in mapping:
        nodes.check_all_used(used, name)
    force, origin = resolve_force(force_n, header_force(header_keys), name)
    raw_f = np.asarray(freq, float)
    warning = check_frequency_unit(raw_f, unit, name)
    f_hz, X = to_hz(raw_f, unit), per_newton(uz, force, name, lines)
    if "node" in mapping:
        f_hz, pos, X, lines = foundation_means(f_hz, pos, node, X, lines, name)
    metadata = {
        "source_file": name,
        "source_format": FORMAT_NAME,
        "columns": _show(mapping),
        "freq_unit": unit,
        "source_force_N": f"{force:g} ({origin})",
    }
    if nodes is not None and "node" in mapping:
        metadata["node_map"] = nodes.path
    if warning:
        metadata["warning"] = warning
    return spectra_from_records(f_hz, pos, X, source=name, spacing_m=spacing_m,
                                metadata=metadata, lines=lines)


def sniff(head: str) -> bool:
    """Whether a file holds anything a column map could read: a line not blank nor ``#``.

    The fallback of :func:`clmfit.files.formats.find_format`: taken only when no other format
    claims the file.

    Parameters
    ----------
    head : str
        The first :data:`clmfit.files.formats.SNIFF_LINES` lines of a file.

    Returns
    -------
    bool
        Whether it has a data line.
    """
    return any(line.strip() and not line.lstrip().startswith("#") for line in head.splitlines())


def load(paths, *, nodes=None, spacing_m=None, freq_unit="hz", force_n=None,
         columns=None) -> Spectra:
    """:func:`read_table` of one file, which needs a column map (for
    :func:`clmfit.io.load_spectra`).

    Parameters
    ----------
    paths : str, os.PathLike or sequence of one
        The table.
    columns : str or dict
        Its column map (required; see :func:`parse_columns`).
    nodes, spacing_m, freq_unit, force_n
        Passed on to :func:`read_table`: the node table of a ``node`` column, the pitch [m],
        the frequency unit and the force amplitude [N].

    Returns
    -------
    Spectra
        The spectra.
    """
    paths = as_paths(paths)
    if columns is None:
        raise InputError(
            f"{paths[0]}: neither a spectra CSV v1 nor an ABAQUS report (.rpt); for another "
            "table give columns='freq=..,node=..,re=..,im=..' (or mag=..,phase=..)",
            field="columns"
        )
    return read_table(paths[0], columns=columns, nodes=nodes, spacing_m=spacing_m,
                      freq_unit=freq_unit, force_n=force_n)


def _delimiter(line: str) -> str | None:
    for d in (",", ";", "\t"):
        if d in line:
            return d
    return None


def _split(line: str, delim: str | None) -> list[str]:
    if delim is None:
        return line.split()
    return [f.strip() for f in next(csv.reader([line], delimiter=delim))]


def _column_index(name, header, header_line, key, value, width) -> int:
    if header is not None and value in header:
        if header.count(value) > 1:
            raise InputError(f"{name}: line {header_line}: column {value!r} appears twice")
        return header.index(value)
    if re.fullmatch(r"\d+", value):
        i = int(value) - 1
        if 0 <= i < width:
            return i
        raise InputError(
            f"columns: {key}={value}: the file {name} has {width} columns (positions "
            f"1..{width})", field="columns"
        )
    where = f"line {header_line}: " if header is not None else ""
    have = ", ".join(header) if header is not None else "no header line"
    raise InputError(
        f"{name}: {where}no column {value!r} (for {key} in columns); the columns are: {have}",
        field="columns"
    )


def _label(header, i) -> str:
    return header[i] if header is not None else f"#{i + 1}"


def _show(mapping: dict) -> str:
    return ",".join(f"{k}={v}" for k, v in mapping.items())

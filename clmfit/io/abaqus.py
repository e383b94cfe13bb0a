"""Read ABAQUS/CAE XY-data reports (``.rpt``) of a steady-state dynamics run.

Report → XY in ABAQUS/CAE (or ``session.writeXYReport``) writes plain text: an optional header
block, then one or more tables separated by blank lines. Each table has a heading line, a blank
line and rows of numbers; the first column, headed ``X``, is the frequency of the steady-state
dynamics step (cycles per time, i.e. Hz for SI models) and the others are XY-data curves::

                  X          U:U3 (Real) PI: PART-1-1 N: 101  U:U3 (Imaginary) PI: PART-1-1 N: 101

                 2.                -12.4583E-09                       -3.20015E-09
                 4.                -12.3810E-09                       -6.41152E-09

Headings are separated by two or more spaces. A heading names the variable and component
(``U:U3``; the history-output form ``Spatial displacement: U3`` is read too), the part instance
(``PI: PART-1-1``), the node (``N: 101`` or ``Node 101``) and which part of the complex result
the curve holds: ``Real``/``(Real)``/``Re``, ``Imaginary``/``(Imaginary)``/``(Imag)``/``Im``,
``Magnitude``/``(Mag)`` or ``Phase`` (degrees), anywhere in the heading. A heading without a
qualifier is the real part (ABAQUS's default numeric form for complex results). A leading ``_``
(ABAQUS's temporary XY-data names) and the word ``NODAL`` are ignored. Rows of the summary that
ABAQUS can append (``MINIMUM``, ``MAXIMUM``, ``AT X``, ``TOTAL``) are skipped.

Results are complex amplitudes for e^{iωt}, the convention clmfit uses, so uz = Re + i·Im.
A node table (:mod:`clmfit.io.nodes`) maps every node to its foundation; the nodes of one
foundation are averaged, and the result is divided by the force amplitude (``--force``, else a
``force_N: value`` line in the header block, else 1 N).

Longer than 400 lines because it is one reader: the heading grammar, the
table scanner and the node mapping serve only it (the writer is :mod:`clmfit.io.abaqus_writer`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from clmfit.errors import InputError
from clmfit.files.csvtext import check_last_line
from clmfit.files.formats import as_paths
from clmfit.files.text import read_text
from clmfit.files.units import (
    check_frequency_unit,
    header_force,
    normalise_freq_unit,
    per_newton,
    resolve_force,
    to_hz,
)
from clmfit.io.nodes import NodeTable, foundation_means
from clmfit.io.spectra_records import spectra_from_records
from clmfit.spectra import Spectra

FORMAT_NAME = "abaqus-xy-report"
X_HEADINGS = ("X", "FREQUENCY", "FREQ")
_SUMMARY_WORDS = ("MINIMUM", "MAXIMUM", "AT", "TOTAL")
_VARIABLES = ("U", "SPATIAL DISPLACEMENT", "DISPLACEMENT")
_PARTS = {
    "real": "re", "re": "re",
    "imaginary": "im", "imag": "im", "im": "im",
    "magnitude": "mag", "mag": "mag",
    "phase": "phase", "ph": "phase",
}
_IGNORED_WORDS = {"nodal", "complex", "part", "value", "values"}
_HEADING = re.compile(r"^_?(?P<var>[A-Za-z][A-Za-z ]*?):\s*(?P<comp>[A-Za-z]+\d*)(?P<rest>.*)$")
_INSTANCE = re.compile(r"\bPI:\s*(?P<inst>\S+)", re.IGNORECASE)
_NODE = re.compile(r"(?:\bN:|\bNode\b)\s*(?P<label>\d+)", re.IGNORECASE)
_NSET = re.compile(r"\bin\s+NSET\s+\S+", re.IGNORECASE)
_PARTNER = {"re": "im", "im": "re", "mag": "phase", "phase": "mag"}
_PART_NAMES = {"re": "real part", "im": "imaginary part", "mag": "magnitude", "phase": "phase"}


@dataclass(frozen=True)
class Heading:
    """What one column heading of an XY report names.

    Attributes
    ----------
    text : str
        The heading as written.
    component : str
        The result component, upper case (``"U3"``).
    instance : str
        The part instance, upper case (``""`` when the heading names none).
    label : str
        The node label.
    part : str
        ``"re"``, ``"im"``, ``"mag"`` or ``"phase"`` [deg].
    """

    text: str
    component: str
    instance: str
    label: str
    part: str

    @property
    def node(self) -> str:
        """``INSTANCE.label`` (or the bare label)."""
        return f"{self.instance}.{self.label}" if self.instance else self.label


def parse_heading(text: str) -> Heading | None:
    """Parse one column heading; None when it is not a nodal-displacement heading.

    Parameters
    ----------
    text : str
        A column heading of an XY report (e.g. ``U:U3 PI: PART-1-1 N: 123``).

    Returns
    -------
    Heading or None
        Variable, instance and node label.
    """
    m = _HEADING.match(text.strip())
    if not m or m.group("var").strip().upper() not in _VARIABLES:
        return None
    rest = m.group("rest")
    inst = _INSTANCE.search(rest)
    rest = _INSTANCE.sub(" ", rest)
    node = _NODE.search(rest)
    if node is None:
        return None
    rest = _NSET.sub(" ", _NODE.sub(" ", rest))
    parts = set()
    for word in re.sub(r"[()\[\]_,:;\-]", " ", rest).lower().split():
        if word in _PARTS:
            parts.add(_PARTS[word])
        elif word not in _IGNORED_WORDS:
            return None
    if len(parts) > 1:
        return None
    return Heading(
        text.strip(), m.group("comp").upper(), inst.group("inst").upper() if inst else "",
        node.group("label"), parts.pop() if parts else "re",
    )


@dataclass
class _Table:
    line: int
    headings: list
    rows: list  # (lineno, [floats])
    tokens: list = field(default_factory=list)  # (lineno, [str]) of the rows, as written


def parse_report(path) -> tuple[dict, list[_Table]]:
    """Split an XY report into its header keys and its tables (numbers, not yet interpreted).

    Parameters
    ----------
    path : str or os.PathLike
        The ABAQUS XY report (.rpt).

    Returns
    -------
    header : dict
        ``key → value`` of the ``key: value`` lines outside the tables.
    tables : list
        Each with the line of its heading, the headings and the rows (line, values).
    """
    name = str(path)
    text = read_text(path, "an ABAQUS XY report (.rpt)")
    header: dict[str, str] = {}
    tables: list[_Table] = []
    table: _Table | None = None
    in_summary = False
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        fields = stripped.split()
        headings = re.split(r"\s{2,}", stripped)
        if _is_x_heading(headings):
            table = _Table(lineno, headings[1:], [], [])
            tables.append(table)
            in_summary = False
            continue
        if table is not None and not in_summary and _is_number(fields[0]):
            values = []
            for c, tok in enumerate(fields):
                if not _is_number(tok):
                    col = table.headings[c - 1] if 0 < c <= len(table.headings) else f"{c + 1}"
                    raise InputError(
                        f"{name}: line {lineno}: column {col!r}: {tok!r} is not a number"
                    )
                values.append(float(tok))
            if len(values) != len(table.headings) + 1:
                raise InputError(
                    f"{name}: line {lineno}: {len(values)} numbers, expected "
                    f"{len(table.headings) + 1} (X and the {len(table.headings)} column(s) "
                    f"headed on line {table.line}; headings must be separated by two spaces)"
                )
            table.rows.append((lineno, values))
            table.tokens.append((lineno, fields))
            continue
        if fields[0].upper() in _SUMMARY_WORDS and (table is not None or in_summary):
            in_summary = True
            continue
        if _is_number(fields[0]):
            if in_summary:
                continue  # a row of the summary block
            raise InputError(
                f"{name}: line {lineno}: numbers without a column heading; expected a heading "
                "line starting with 'X' before the rows of a table"
            )
        table = None  # any other text ends a table: a header block follows
        in_summary = False
        key, sep, value = stripped.partition(":")
        if sep and key.strip():
            header.setdefault(key.strip(), value.strip())
    if not tables:
        raise InputError(
            f"{name}: no XY table found; expected a heading line starting with 'X' followed by "
            "curve names such as 'U:U3 PI: PART-1-1 N: 123'"
        )
    for t in tables:
        if not t.rows:
            raise InputError(f"{name}: line {t.line}: table without data rows")
    last = tables[-1]
    check_last_line(text, name, last.tokens, ["X", *last.headings])
    return header, tables


def read_abaqus_report(
    paths,
    *,
    nodes: NodeTable,
    spacing_m: float | None = None,
    freq_unit: str = "hz",
    force_n: float | None = None,
    component: str = "U3",
) -> Spectra:
    """Read one or more ABAQUS XY reports of U3 at surface nodes into a :class:`Spectra`.

    Parameters
    ----------
    paths : str, os.PathLike or sequence of them
        The report(s): several tables in one file, or one file per part, as ABAQUS wrote them.
    nodes : NodeTable
        Foundation position of every node (:func:`clmfit.io.nodes.read_node_table`).
    spacing_m : float, optional
        Foundation pitch [m]; inferred from the node positions when None.
    freq_unit : str
        Unit of the ``X`` column: ``"hz"`` (ABAQUS's cycles per time) or ``"rad/s"``.
    force_n : float, optional
        Force amplitude [N]; else the header's ``force_N``, else 1 N.
    component : str
        The displacement component that is vertical (``"U3"``; ``"U2"`` for a 2D model).

    Returns
    -------
    Spectra
        X = mean uz over each foundation / force [m/N], with the provenance in its metadata.

    Raises
    ------
    InputError
        One line naming the file and line: an unknown heading, a node missing from the node
        table, a real part without its imaginary part, a frequency that does not increase.
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    paths = [str(p) for p in paths]
    if not paths:
        raise InputError("no ABAQUS report given")
    unit = normalise_freq_unit(freq_unit)
    component = component.upper()
    multi = len(paths) > 1
    source = ", ".join(paths)

    def where(name, lineno):
        return f"{lineno} of {name}" if multi else lineno

    curves: dict[tuple, dict] = {}  # (instance, label) → part → {freq: (value, where)}
    used: set = set()
    first: dict[tuple, tuple] = {}  # (instance, label, part) → (file, line, heading)
    header: dict[str, str] = {}
    for name in paths:
        head, tables = parse_report(name)
        for k, v in head.items():
            header.setdefault(k, v)
        for t in tables:
            _check_increasing(name, t)
            for c, text in enumerate(t.headings, start=1):
                h = parse_heading(text)
                if h is None:
                    raise InputError(
                        f"{name}: line {t.line}: column heading {text!r} is not understood; "
                        f"expected e.g. 'U:{component} PI: PART-1-1 N: 123' with (Real), "
                        "(Imaginary), (Magnitude) or (Phase)"
                    )
                if h.component != component:
                    raise InputError(
                        f"{name}: line {t.line}: column {text!r} holds {h.component}; expected "
                        f"the vertical displacement {component}"
                    )
                first.setdefault((h.instance, h.label, h.part), (name, t.line, text))
                series = curves.setdefault((h.instance, h.label), {}).setdefault(h.part, {})
                for lineno, values in t.rows:
                    f = values[0]
                    if f in series:
                        raise InputError(
                            f"{name}: line {lineno}: node {h.node} ({_PART_NAMES[h.part]}) at "
                            f"X = {f:g} given twice (first on line {series[f][1]})"
                        )
                    series[f] = (values[c], where(name, lineno))

    force, origin = resolve_force(force_n, header_force(header), source)
    freq, x, node, uz, lines = [], [], [], [], []
    for (inst, label), parts in curves.items():
        nname = f"{inst}.{label}" if inst else label
        kinds = set(parts)
        polar = bool(kinds & {"mag", "phase"})
        if polar and kinds & {"re", "im"}:
            fname, fline, text = first[(inst, label, "mag" if "mag" in kinds else "phase")]
            raise InputError(
                f"{fname}: line {fline}: column {text!r}: node {nname} is given both as real/"
                "imaginary parts and as magnitude/phase; expected one form"
            )
        for part in kinds:
            if _PARTNER[part] not in kinds:
                fname, fline, text = first[(inst, label, part)]
                want = _PART_NAMES[_PARTNER[part]]
                raise InputError(
                    f"{fname}: line {fline}: column {text!r}: the {_PART_NAMES[part]} of node "
                    f"{nname} without its {want}; expected a column for the {want} of node "
                    f"{nname} too"
                )
        a_part, b_part = ("mag", "phase") if polar else ("re", "im")
        a, b = parts[a_part], parts[b_part]
        for f in sorted(set(a) ^ set(b)):
            have = a_part if f in a else b_part
            at = (a if f in a else b)[f][1]
            raise InputError(
                f"{source}: line {at}: node {nname} has its {_PART_NAMES[have]} at X = {f:g} "
                f"but not its {_PART_NAMES[_PARTNER[have]]}"
            )
        fname, fline, text = first[(inst, label, a_part)]
        key = nodes.entry(inst, label, f"{fname}: line {fline}: ")
        if key is None:
            raise InputError(
                f"{fname}: line {fline}: column {text!r}: node {nname} is not in the node "
                f"table {nodes.path}"
            )
        used.add(key)
        xpos = nodes.x_m[key]
        for f in a:
            va, at = a[f]
            vb = b[f][0]
            z = va * np.exp(1j * math.radians(vb)) if polar else complex(va, vb)
            freq.append(f)
            x.append(xpos)
            node.append(nname)
            uz.append(z)
            lines.append(at)

    nodes.check_all_used(used, source)
    raw = np.asarray(freq, float)
    warning = check_frequency_unit(raw, unit, source)
    lines_arr = np.asarray(lines, dtype=object if multi else int)
    fq, xq, Xq, lq = foundation_means(to_hz(raw, unit), x, node,
                                      per_newton(uz, force, source, lines_arr), lines_arr, source)
    metadata = {
        "source_file": source,
        "source_format": FORMAT_NAME,
        "node_map": nodes.path,
        "nodes_per_foundation": _per_foundation(x, node),
        "component": component,
        "freq_unit": unit,
        "source_force_N": f"{force:g} ({origin})",
    }
    if warning:
        metadata["warning"] = warning
    return spectra_from_records(fq, xq, Xq, source=source, spacing_m=spacing_m,
                                metadata=metadata, lines=lq)


def sniff(head: str) -> bool:
    """Whether the first lines of a file hold an XY table heading (``X`` then ``U:U3 ...``).

    Parameters
    ----------
    head : str
        The first :data:`clmfit.files.formats.SNIFF_LINES` lines of a file.

    Returns
    -------
    bool
        Whether the file looks like an XY report.
    """
    for line in head.splitlines():
        headings = re.split(r"\s{2,}", line.strip())
        if _is_x_heading(headings) and ":" in headings[1]:
            return True
    return False


def load(paths, *, nodes=None, spacing_m=None, freq_unit="hz", force_n=None,
         columns=None) -> Spectra:
    """:func:`read_abaqus_report` of one or more reports, which need a node table (for
    :func:`clmfit.io.load_spectra`).

    Parameters
    ----------
    paths : str, os.PathLike or sequence of them
        The XY report(s), one per part.
    nodes : str, os.PathLike or NodeTable
        The node table ``node,x_m[,y_m]`` that places the report's nodes (required).
    spacing_m, freq_unit, force_n
        Passed on to :func:`read_abaqus_report`: the pitch [m] (inferred when None), the
        frequency unit (``"hz"`` or ``"rad/s"``) and the force amplitude [N].
    columns : None
        Not used (a column map is for generic tables).

    Returns
    -------
    Spectra
        The spectra of the reports.
    """
    paths = as_paths(paths)
    if nodes is None:
        raise InputError(
            f"{paths[0]}: an ABAQUS report names nodes; give nodes=NODES.csv "
            "(columns node,x_m[,y_m])", field="nodes"
        )
    return read_abaqus_report(paths, nodes=nodes, spacing_m=spacing_m, freq_unit=freq_unit,
                              force_n=force_n)


def _is_x_heading(headings) -> bool:
    return headings[0].upper() in X_HEADINGS and len(headings) >= 2


def _is_number(tok: str) -> bool:
    try:
        return math.isfinite(float(tok))
    except ValueError:
        return False


def _check_increasing(name: str, t: _Table) -> None:
    prev = None
    for lineno, values in t.rows:
        if prev is not None and values[0] <= prev:
            raise InputError(
                f"{name}: line {lineno}: X = {values[0]:g} after {prev:g}; the frequency column "
                f"of the table headed on line {t.line} must increase"
            )
        prev = values[0]


def _per_foundation(x, node) -> str:
    groups: dict[float, set] = {}
    for xi, n in zip(x, node, strict=True):
        groups.setdefault(round(float(xi), 6), set()).add(n)
    counts = {len(v) for v in groups.values()}
    if len(counts) == 1:
        return str(counts.pop())
    return "; ".join(f"x={k:g}: {len(v)}" for k, v in sorted(groups.items()))

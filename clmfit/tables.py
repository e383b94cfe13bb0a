"""The one table of CLM and Lysmer parameters, in the units of the paper's Table 1.

m_f [kg], k_f [MN/m], d_f [kNs/m], k_c [MN/m], d_c [kNs/m]: a :class:`ParameterTable` holds
labelled rows of formatted cells, one column per parameter, and renders itself as text (for
``print`` and the CLI), as Markdown, as HTML (for ``_repr_html_``), and as the columns, units
and rows of a report :class:`clmfit.report.document.Table`. Every place that shows parameters
builds one here, so the units, headings and held/stderr marks are written once.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass

from clmfit.units import PARAMETER_NAMES, TABLE1_UNITS

#: The mark of a parameter held by an active constraint (it has no standard error).
HELD = "held"
#: The cell of a number that is not finite or not recorded.
MISSING = "—"


def in_table1_units(name: str, value_si: float) -> float:
    """``value_si`` [SI] of parameter ``name`` in the units of the paper's Table 1.

    Parameters
    ----------
    name : str
        A parameter name of :data:`TABLE1_UNITS`.
    value_si : float
        Its value [SI].

    Returns
    -------
    float
        The value in the Table 1 unit (e.g. MN/m for k_f).
    """
    return float(value_si) * TABLE1_UNITS[name][0]


def unit(name: str) -> str:
    """The Table 1 unit of a parameter, e.g. ``"MN/m"``.

    Parameters
    ----------
    name : str
        A parameter name of :data:`TABLE1_UNITS`.

    Returns
    -------
    str
        Its Table 1 unit.
    """
    return TABLE1_UNITS[name][1]


def heading(name: str) -> str:
    """The column heading of a parameter, e.g. ``"k_f [MN/m]"``.

    Parameters
    ----------
    name : str
        A parameter name of :data:`TABLE1_UNITS` (e.g. ``"k_f"``).

    Returns
    -------
    str
        The name followed by its Table 1 unit in brackets.
    """
    return f"{name} [{unit(name)}]"


def significant(value: float, digits: int = 5) -> str:
    """``value`` with ``digits`` significant digits, :data:`MISSING` when not finite.

    Parameters
    ----------
    value : float
        The number.
    digits : int
        Significant digits (default 5).

    Returns
    -------
    str
        The formatted number.
    """
    value = float(value)
    return f"{value:.{digits}g}" if math.isfinite(value) else MISSING


def decimals(value: float, places: int = 2) -> str:
    """``value`` with ``places`` decimals, :data:`MISSING` when not finite.

    Parameters
    ----------
    value : float
        The number.
    places : int
        Digits after the decimal point (default 2).

    Returns
    -------
    str
        The formatted number.
    """
    value = float(value)
    return f"{value:.{places}f}" if math.isfinite(value) else MISSING


def value_cells(params, names=PARAMETER_NAMES, number=significant) -> tuple:
    """Cells of a parameter set (anything with attributes m_f… [SI]) in Table 1 units.

    ``number(value) -> str`` formats each engineering value (default 5 significant digits).

    Parameters
    ----------
    params : object
        Anything with the parameters as attributes [SI].
    names : sequence of str
        The parameters, in order (default :data:`PARAMETER_NAMES`).
    number : callable
        ``number(value) -> str`` (default :func:`significant`).

    Returns
    -------
    tuple of str
        One cell per name.
    """
    return tuple(number(in_table1_units(k, getattr(params, k))) for k in names)


def stderr_cells(stderr: dict, names=PARAMETER_NAMES, held=(), digits: int = 2) -> tuple:
    """Cells of standard errors [SI]: ``±`` and ``digits`` significant digits in Table 1 units,
    :data:`HELD` for a parameter in ``held``, :data:`MISSING` where none is known.

    Parameters
    ----------
    stderr : dict
        Standard errors [SI] keyed by parameter name; missing or non-finite ones show
        :data:`MISSING`.
    names : sequence of str
        The parameters, in order (default :data:`PARAMETER_NAMES`).
    held : collection of str
        Parameters held fixed in the fit (shown :data:`HELD`).
    digits : int
        Significant digits (default 2).

    Returns
    -------
    tuple of str
        One cell per name.
    """
    cells = []
    for k in names:
        se = stderr.get(k)
        if k in held:
            cells.append(HELD)
        elif isinstance(se, int | float) and math.isfinite(se):
            cells.append("±" + significant(in_table1_units(k, se), digits))
        else:
            cells.append(MISSING)
    return tuple(cells)


@dataclass(frozen=True)
class ParameterTable:
    """Rows of formatted parameter cells, one column per parameter (Table 1 units).

    Attributes
    ----------
    names : tuple of str
        The parameter columns, a subset of :data:`clmfit.units.PARAMETER_NAMES` in order.
    rows : tuple of (str, tuple of str)
        Row label and one cell per column.
    caption : str
        What the table shows.
    corner : str
        Heading of the label column (empty by default).
    """

    names: tuple
    rows: tuple
    caption: str = ""
    corner: str = ""

    @property
    def headings(self) -> tuple:
        """``name [unit]`` of each column."""
        return tuple(heading(k) for k in self.names)

    @property
    def units(self) -> tuple:
        """``[unit]`` of each column, after an empty cell for the labels (a report's units row)."""
        return ("", *(f"[{unit(k)}]" for k in self.names))

    @property
    def columns(self) -> tuple:
        """The label column's heading and the parameter names (a report's columns)."""
        return (self.corner, *self.names)

    @property
    def cells(self) -> tuple:
        """Each row as label then cells (a report's rows)."""
        return tuple((label, *cells) for label, cells in self.rows)

    @property
    def has_held(self) -> bool:
        """Whether some cell marks a parameter held by an active constraint."""
        return any(HELD in cells for _, cells in self.rows)

    def text(self, width: int = 13, indent: str = "", labels: bool = True,
             notes: dict | None = None) -> str:
        """The table as aligned text: a heading line ``name [unit]``, then one line per row.

        Parameters
        ----------
        width : int
            Least width of a column; each column is as wide as its heading at least.
        indent : str
            Put before every line.
        labels : bool
            Whether to show the row labels (a first, left-aligned column).
        notes : dict, optional
            Row label → text appended to that row's line.

        Returns
        -------
        str
            The table.
        """
        w = max(width, *(len(h) for h in self.headings))
        lw = max((len(label) for label, _ in self.rows), default=0) if labels else 0
        lines = [indent + " " * lw + "".join(h.rjust(w) for h in self.headings)]
        for label, cells in self.rows:
            lines.append(indent + label[:lw].ljust(lw) + "".join(c.rjust(w) for c in cells)
                         + (notes or {}).get(label, ""))
        return "\n".join(lines)

    def markdown(self) -> str:
        """The table as Markdown (a heading row ``name [unit]``, one row per parameter set).

        Returns
        -------
        str
            The table.
        """
        corner = f" {self.corner} " if self.corner else " "
        lines = [f"|{corner}| " + " | ".join(self.headings) + " |",
                 "|---" * (len(self.names) + 1) + "|"]
        lines += ["| " + label + " | " + " | ".join(cells) + " |" for label, cells in self.rows]
        return "\n".join(lines)

    def html(self) -> str:
        """The table as an HTML ``<table>`` (for a notebook's ``_repr_html_``).

        Returns
        -------
        str
            The table.
        """
        esc = html.escape
        head = "".join(f"<th>{esc(k)}<br>[{esc(unit(k))}]</th>" for k in self.names)
        body = "".join(
            f"<tr><th style='text-align:left'>{esc(label)}</th>"
            + "".join(f"<td>{esc(c)}</td>" for c in cells) + "</tr>"
            for label, cells in self.rows)
        caption = f"<caption>{esc(self.caption)}</caption>" if self.caption else ""
        return (f"<table>{caption}<thead><tr><th>{esc(self.corner)}</th>{head}</tr></thead>"
                f"<tbody>{body}</tbody></table>")


def parameter_table(params, names=PARAMETER_NAMES, label: str = "", caption: str = "",
                    number=significant) -> ParameterTable:
    """One parameter set as a one-row table (``label`` names the row).

    Parameters
    ----------
    params : object
        Anything with the parameters as attributes [SI].
    names : sequence of str
        The columns, in order (default :data:`PARAMETER_NAMES`).
    label : str
        The row's label (default none).
    caption : str
        The table's caption (default none).
    number : callable
        Formats each value in Table 1 units (default :func:`significant`).

    Returns
    -------
    ParameterTable
        The table.
    """
    return ParameterTable(tuple(names), ((label, value_cells(params, names, number)),), caption)


def calibration_table(params, stderr: dict, names=PARAMETER_NAMES, held=(), value_label="fitted",
                      digits: int = 5, stderr_digits: int = 2,
                      caption: str = "") -> ParameterTable:
    """A fitted set and its standard errors: rows ``value_label`` and ``standard error``.

    Parameters
    ----------
    params : CLMParameters
        The values [SI].
    stderr : dict
        Standard error of each parameter [SI]; NaN or absent where none is known.
    names : sequence of str
        The parameters shown (five for the CLM, m_f, k_f, d_f for Lysmer).
    held : collection of str
        Parameters held by an active constraint (marked :data:`HELD`).
    value_label : str
        Label of the values' row.
    digits, stderr_digits : int
        Significant digits of the values and of the standard errors.
    caption : str
        What the table shows.

    Returns
    -------
    ParameterTable
        The table.
    """
    names = tuple(names)
    rows = ((value_label, value_cells(params, names, lambda v: significant(v, digits))),
            ("standard error", stderr_cells(stderr, names, held, stderr_digits)))
    return ParameterTable(names, rows, caption)


def parameter_lines(params, names=PARAMETER_NAMES, indent: str = "  ") -> str:
    """One line per parameter, ``m_f  =    146.780 kg`` (three decimals, Table 1 units).

    Parameters
    ----------
    params : object
        Anything with the parameters as attributes [SI].
    names : sequence of str
        The parameters shown, in order (default :data:`PARAMETER_NAMES`).
    indent : str
        Text before each line (default two spaces).

    Returns
    -------
    str
        The lines joined by newlines.
    """
    return "\n".join(f"{indent}{k:4} = {in_table1_units(k, getattr(params, k)):10.3f} {unit(k)}"
                     for k in names)


def parameter_inline(params, names=PARAMETER_NAMES, digits: int = 4) -> str:
    """The parameters on one line, ``m_f 146.8 kg, k_f 36.24 MN/m, …`` (Table 1 units).

    Parameters
    ----------
    params : object
        Anything with the parameters as attributes [SI] (CLMParameters, ExtendedCLM terms).
    names : sequence of str
        The parameters shown, in order (default :data:`PARAMETER_NAMES`).
    digits : int
        Significant digits (default 4).

    Returns
    -------
    str
        One line, comma-separated.
    """
    return ", ".join(f"{k} {in_table1_units(k, getattr(params, k)):.{digits}g} {unit(k)}"
                     for k in names)

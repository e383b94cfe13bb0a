"""The neutral document model of a report: a title, a date line and a list of blocks.

Sections turn result objects into these blocks; the HTML and PDF renderers turn the blocks into
files. Neither the sections nor the blocks know about either format, so both files say the same
things.

Blocks
------
:class:`Heading`, :class:`Paragraph`, :class:`KeyValues` (a two-column table of labelled
values), :class:`Table` (column headings, optional units row, rows of cells), :class:`Notice`
(a boxed list of warnings) and :class:`Figure` (a function that draws into a matplotlib figure
or subfigure of a given size).

Every string of a block is plain text: renderers escape it for HTML and draw it literally in
the PDF (a ``$`` is a dollar sign, not mathtext).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Heading:
    """A heading; level 1 opens a section (on a new page in the PDF when it does not fit).

    Attributes
    ----------
    text : str
        The heading.
    level : int
        1 for a section, 2 for a subsection.
    new_page : bool
        Start a new page in print whatever is left of the current one (the first section after
        page 1, which is the answer alone).
    """

    text: str
    level: int = 1
    new_page: bool = False


@dataclass(frozen=True)
class Paragraph:
    """A paragraph of plain text (no markup; renderers escape it).

    Parameters
    ----------
    text : str
        The paragraph's text.
    """

    text: str


@dataclass(frozen=True)
class Notice:
    """A boxed list of warnings the reader must not miss (e.g. a poor fit).

    Attributes
    ----------
    title : str
        The box's heading, e.g. ``"Warnings"``.
    items : tuple of str
        One warning per entry.
    """

    title: str
    items: tuple


@dataclass(frozen=True)
class KeyValues:
    """A two-column table of labelled values.

    Attributes
    ----------
    rows : tuple of (str, str)
        Label and value, already formatted with their units.
    caption : str
        Optional title of the table.
    """

    rows: tuple
    caption: str = ""


@dataclass(frozen=True)
class Table:
    """A table of formatted cells.

    Attributes
    ----------
    columns : tuple of str
        Column headings; the first column usually labels the rows.
    rows : tuple of tuple of str
        The cells, one tuple per row, as many cells as ``columns``.
    units : tuple of str
        Optional units row under the headings (as in the paper's Table 1); empty for none.
    caption : str
        Title of the table.
    """

    columns: tuple
    rows: tuple
    units: tuple = ()
    caption: str = ""

    def __post_init__(self):
        width = len(self.columns)
        if self.units and len(self.units) != width:
            raise ValueError(f"units has {len(self.units)} cells, expected {width}")
        for r in self.rows:
            if len(r) != width:
                raise ValueError(f"row {r!r} has {len(r)} cells, expected {width}")


@dataclass(frozen=True)
class Figure:
    """A figure drawn on demand into a matplotlib ``Figure`` or ``SubFigure``.

    Attributes
    ----------
    draw : callable
        ``draw(fig)`` adds axes to ``fig`` and draws; it must lay out its axes relative to the
        figure (gridspec margins), since the PDF gives it a subfigure of a page.
    caption : str
        What the figure shows.
    width_in, height_in : float
        Preferred size [in]; the HTML image has this size and aspect.
    min_height_in : float
        Smallest height the PDF may shrink it to in order to keep it on the page [in].
    key : str
        Name by which the text cites it (:func:`clmfit.report.refs.fig`); the report numbers
        figures in reading order.
    """

    draw: Callable
    caption: str
    width_in: float = 7.0
    height_in: float = 6.0
    min_height_in: float = 4.5
    key: str = ""


@dataclass(frozen=True)
class Document:
    """A whole report.

    Attributes
    ----------
    title : str
        Title of the report.
    date : str
        The date line; the only content that changes when the same inputs are reported again.
    blocks : tuple
        The blocks, in reading order.
    """

    title: str
    date: str
    blocks: tuple = field(default_factory=tuple)

    @property
    def figures(self) -> list:
        """The :class:`Figure` blocks."""
        return [b for b in self.blocks if isinstance(b, Figure)]

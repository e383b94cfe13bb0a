"""Render a report :class:`~clmfit.report.document.Document` as a multi-page A4 PDF.

matplotlib's PDF backend draws every page: text and tables as text (Type 3 fonts with glyph
names, so the text can be searched and copied), figures as vectors in a subfigure of the page.
Layout is a single top-to-bottom flow: a section (level-1 heading) starts a new page only when
it does not fit on the current one (see :func:`paginate`), a block that does not fit moves to
the next page (tables split between rows, repeating their headings), a figure shrinks down to
its ``min_height_in`` to stay on the page, and when it still does not fit the text after it
fills the page first. Every page has the report title and date at the top and "page i of N" at
the bottom.
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

from clmfit.report.document import (
    Document,
    Figure,
    Heading,
    KeyValues,
    Notice,
    Paragraph,
    Table,
)
from clmfit.report.paginate import PAGE_IN, _content, paginate

BODY_PT = 9.0
SMALL_PT = 8.0
LINE = 1.4  # line height / font size
CHAR_EM = 0.53  # mean advance of a character of DejaVu Sans [em], for wrapping
GAP_IN = 0.14


def _line_in(pt: float) -> float:
    return pt * LINE / 72.0


def _chars(width_in: float, pt: float) -> int:
    return max(8, int(width_in * 72.0 / (CHAR_EM * pt)))


def _text_width_in(text: str, pt: float, weight: str = "normal") -> float:
    """Width of ``text`` as the page draws it [in]: measured on the font (DejaVu Sans), as the
    mean advance (:data:`CHAR_EM`) would make bold headings too narrow.
    """
    return _measured_in(text, weight) * pt


@lru_cache(maxsize=4096)
def _measured_in(text: str, weight: str) -> float:
    """Advance of ``text`` at 1 pt [in]."""
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextToPath

    if not text:
        return 0.0
    width, _, _ = TextToPath().get_text_width_height_descent(
        text, FontProperties(family="DejaVu Sans", weight=weight, size=1.0), ismath=False)
    return width / 72.0


@dataclass
class _Item:
    """One unbreakable piece of the flow: ``draw(page, y_top_in, height_in)``."""

    height: float
    draw: Callable
    keep_with_next: bool = False
    min_height: float | None = None  # shrinkable (figures)
    section_start: bool = False
    new_page: bool = False
    repeat_head: list | None = None  # rows repeated when a table continues on a new page


class _Page:
    """An A4 page (matplotlib Figure) with drawing helpers in inches from the top left."""

    def __init__(self):
        from matplotlib.figure import Figure as MplFigure

        self.fig = MplFigure(figsize=PAGE_IN)
        self.w, self.h = PAGE_IN

    def text(self, x_in, y_in, s, pt=BODY_PT, weight="normal", ha="left", color="black"):
        # echoed text is text, never markup: no mathtext for "$...$" in a name or title
        self.fig.text(x_in / self.w, 1 - y_in / self.h, s, fontsize=pt, fontweight=weight,
                      ha=ha, va="top", color=color, parse_math=False)

    def hline(self, x0_in, x1_in, y_in, lw=0.5, color="0.6"):
        from matplotlib.lines import Line2D

        y = 1 - y_in / self.h
        self.fig.add_artist(Line2D([x0_in / self.w, x1_in / self.w], [y, y], lw=lw, color=color,
                                   transform=self.fig.transFigure))

    def box(self, x0_in, y0_in, x1_in, y1_in, edge="#b35900", face="#fff4e5"):
        from matplotlib.patches import Rectangle

        self.fig.add_artist(Rectangle((x0_in / self.w, 1 - y1_in / self.h),
                                      (x1_in - x0_in) / self.w, (y1_in - y0_in) / self.h,
                                      transform=self.fig.transFigure, edgecolor=edge,
                                      facecolor=face, lw=1.2, zorder=-1))


def _wrap(text: str, width_in: float, pt: float) -> list[str]:
    return textwrap.wrap(text, _chars(width_in, pt), break_long_words=True) or [""]


def _lines_item(lines, pt, weight="normal", color="black", gap=GAP_IN, keep=False,
                section_start=False):
    left, _, _ = _content()
    lh = _line_in(pt)

    def draw(page, y, h):
        for i, line in enumerate(lines):
            page.text(left, y + i * lh, line, pt=pt, weight=weight, color=color)

    return _Item(lh * len(lines) + gap, draw, keep_with_next=keep, section_start=section_start)


def _heading_items(block: Heading):
    _, width, _ = _content()
    pt = 14.0 if block.level == 1 else 11.0
    lines = _wrap(block.text, width, pt)
    item = _lines_item(lines, pt, weight="bold", gap=0.08, keep=True,
                       section_start=block.level == 1)
    item.new_page = block.new_page
    return [item]


def _paragraph_items(block: Paragraph):
    _, width, _ = _content()
    return [_lines_item(_wrap(block.text, width, BODY_PT), BODY_PT)]


#: A table (or key–value list) up to this share of the page's text area is kept on one page:
#: it moves whole to the next page rather than leave a few rows on a page of their own.
KEEP_WHOLE_SHARE = 0.3
#: A longer table breaks only where at least this many rows stay on each side of the break.
MIN_ROWS_AT_BREAK = 6


def _keep_rows_together(items, n_rows: int) -> list:
    """Chain the items of a table whose last ``n_rows`` items are its rows
    (``keep_with_next``): the whole table when it is short (:data:`KEEP_WHOLE_SHARE`), else
    its first and last :data:`MIN_ROWS_AT_BREAK` rows, so no page holds an orphan few rows.
    """
    _, _, height = _content()
    if sum(it.height for it in items) <= KEEP_WHOLE_SHARE * height:
        chained = range(len(items) - 1)
    else:
        first = len(items) - n_rows
        k = min(MIN_ROWS_AT_BREAK, n_rows // 2)
        chained = [*range(first + k - 1), *range(len(items) - k, len(items) - 1)]
    for i in chained:
        items[i].keep_with_next = True
    return items


def _key_value_items(block: KeyValues):
    left, width, _ = _content()
    lh = _line_in(BODY_PT)
    label_w = min(max(_text_width_in(k, BODY_PT) for k, _ in block.rows) + 0.2, 0.4 * width)
    value_w = width - label_w
    items = []
    if block.caption:
        items.append(_lines_item([block.caption], BODY_PT, weight="bold", gap=0.02, keep=True))
    for i, (k, v) in enumerate(block.rows):
        klines = _wrap(k, label_w - 0.15, BODY_PT)
        vlines = _wrap(v, value_w, BODY_PT)
        n = max(len(klines), len(vlines))
        last = i == len(block.rows) - 1

        def draw(page, y, h, klines=klines, vlines=vlines, n=n, last=last):
            for j, line in enumerate(klines):
                page.text(left, y + j * lh, line, color="0.25")
            for j, line in enumerate(vlines):
                page.text(left + label_w, y + j * lh, line)
            page.hline(left, left + width, y + n * lh + 0.01, lw=0.3, color="0.8")

        items.append(_Item(n * lh + 0.03 + (GAP_IN if last else 0.0), draw))
    return _keep_rows_together(items, len(block.rows))


def _notice_items(block: Notice):
    """The warnings in a framed box, kept on one page (it is short)."""
    left, width, _ = _content()
    pad = 0.1
    lh = _line_in(BODY_PT)
    lines = []
    for text in block.items:
        wrapped = _wrap(text, width - 2 * pad - 0.15, BODY_PT)
        lines += [("• " if i == 0 else "  ") + line for i, line in enumerate(wrapped)]
    height = 2 * pad + lh * (len(lines) + 1)

    def draw(page, y, h):
        page.box(left, y, left + width, y + height)
        page.text(left + pad, y + pad, block.title, weight="bold", color="#8a4500")
        for i, line in enumerate(lines, start=1):
            page.text(left + pad, y + pad + i * lh, line)

    return [_Item(height + GAP_IN, draw)]


def _table_items(block: Table):
    left, width, _ = _content()
    ncol = len(block.columns)
    cols = list(zip(block.columns, block.units or ("",) * ncol, *block.rows, strict=True))
    pad = 0.18
    pt = BODY_PT
    while True:
        widths = [max(_text_width_in(col[0], pt, "bold"),
                      *(_text_width_in(c, pt) for c in col[1:])) + pad for col in cols]
        if sum(widths) <= width or pt <= 6.0:
            break
        pt -= 0.5
    if sum(widths) > width:  # still too wide: share the width out
        widths = [w * width / sum(widths) for w in widths]
    lh = _line_in(pt)
    xs = [left]
    for w in widths[:-1]:
        xs.append(xs[-1] + w)
    total = sum(widths)

    def row_drawer(cells, weight="normal", rule_below=False, rule_above=False):
        def draw(page, y, h):
            if rule_above:
                page.hline(left, left + total, y, lw=0.8, color="black")
            for c, (x, w, cell) in enumerate(zip(xs, widths, cells, strict=True)):
                if c == 0:
                    page.text(x, y + 0.03, cell, pt=pt, weight=weight)
                else:
                    page.text(x + w - pad / 2, y + 0.03, cell, pt=pt, weight=weight, ha="right")
            if rule_below:
                page.hline(left, left + total, y + lh + 0.04, lw=0.5, color="black")

        return draw

    head = [_Item(lh + 0.04, row_drawer(block.columns, "bold", rule_above=True,
                                        rule_below=not block.units))]
    if block.units:
        head.append(_Item(lh + 0.04, row_drawer(block.units, rule_below=True)))
    items = []
    if block.caption:
        items.append(_lines_item(_wrap(block.caption, width, BODY_PT), BODY_PT, weight="bold",
                                 gap=0.03, keep=True))
    for it in head:
        it.keep_with_next = True
    items += head
    for i, row in enumerate(block.rows):
        last = i == len(block.rows) - 1
        items.append(_Item(lh + 0.04 + (0.06 + GAP_IN if last else 0.0),
                           row_drawer(row, rule_below=last), repeat_head=head))
    return _keep_rows_together(items, len(block.rows))


def _figure_items(block: Figure):
    left, width, _ = _content()
    cap = _wrap(block.caption, width, SMALL_PT)
    cap_h = _line_in(SMALL_PT) * len(cap) + 0.05
    scale = min(1.0, width / block.width_in)
    pref = block.height_in * scale
    minimum = min(block.min_height_in * scale, pref)

    def draw(page, y, h):
        fig_h = h - cap_h - GAP_IN
        # subfigures fill their grid cell (margins are ignored), so place it by ratios
        gs = page.fig.add_gridspec(
            3, 3, width_ratios=[left, width, page.w - left - width],
            height_ratios=[y, fig_h, page.h - y - fig_h], wspace=0, hspace=0,
            left=0, right=1, top=1, bottom=0,
        )
        block.draw(page.fig.add_subfigure(gs[1, 1]))
        for i, line in enumerate(cap):
            page.text(left, y + fig_h + 0.04 + i * _line_in(SMALL_PT), line, pt=SMALL_PT,
                      color="0.25")

    extra = cap_h + GAP_IN
    return [_Item(pref + extra, draw, min_height=minimum + extra)]


_ITEMS = {
    Heading: _heading_items,
    Paragraph: _paragraph_items,
    KeyValues: _key_value_items,
    Table: _table_items,
    Notice: _notice_items,
    Figure: _figure_items,
}


def _items(doc: Document):
    _, width, _ = _content()
    items = [
        _lines_item(_wrap(doc.title, width, 16.0), 16.0, weight="bold", gap=0.02),
        _lines_item([f"Report date: {doc.date}"], BODY_PT, color="0.35"),
    ]
    for block in doc.blocks:
        try:
            make = _ITEMS[type(block)]
        except KeyError:
            raise TypeError(f"no PDF layout for a {type(block).__name__}") from None
        items.extend(make(block))
    return items


def render_pdf(doc: Document, fh) -> int:
    """Write the document as a PDF to the binary file ``fh``; returns the number of pages.

    Parameters
    ----------
    doc : Document
        The report.
    fh : file
        An open binary file.

    Returns
    -------
    int
        The pages written.
    """
    from matplotlib.backends.backend_pdf import PdfPages

    from clmfit.report.figures import style

    with style():
        pages = paginate(_items(doc))
        meta = {"Title": doc.title, "Creator": "clmfit", "Producer": "clmfit",
                "CreationDate": None, "ModDate": None}
        left, width, _ = _content()
        with PdfPages(fh, metadata=meta) as pdf:
            for number, placed in enumerate(pages, start=1):
                page = _Page()
                page.text(left, 0.4, doc.title, pt=SMALL_PT, color="0.4")
                page.text(left + width, 0.4, doc.date, pt=SMALL_PT, color="0.4", ha="right")
                page.text(PAGE_IN[0] / 2, PAGE_IN[1] - 0.55, f"page {number} of {len(pages)}",
                          pt=SMALL_PT, color="0.3", ha="center")
                for item, y, h in placed:
                    item.draw(page, y, h)
                pdf.savefig(page.fig)
    return len(pages)

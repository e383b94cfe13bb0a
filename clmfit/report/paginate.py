"""Page geometry of the PDF report and the breaking of its items into A4 pages.

:func:`paginate` keeps a heading with what follows it, starts a section on a new page when less
than :data:`SECTION_START_ROOM` of the page is left, and pulls short items forward so that a
figure that does not fit leaves no gap; :func:`page_fill` measures how full each page is.
"""

from __future__ import annotations

PAGE_IN = (8.27, 11.69)  # A4 portrait [in]
MARGIN_IN = {"left": 0.75, "right": 0.75, "top": 0.75, "bottom": 0.8}


def _content():
    """Left edge, width and height [in] of the text area of a page."""
    left = MARGIN_IN["left"]
    width = PAGE_IN[0] - left - MARGIN_IN["right"]
    height = PAGE_IN[1] - MARGIN_IN["top"] - MARGIN_IN["bottom"]
    return left, width, height


def _need(items, i) -> float:
    """Height [in] of item ``i`` and of the items it must stay with, figures at their least."""
    need = 0.0
    j = i
    while True:
        it = items[j]
        need += it.min_height if it.min_height is not None else it.height
        if not (it.keep_with_next and j + 1 < len(items)):
            return need
        j += 1


def _chain_end(items, i) -> int:
    j = i
    while items[j].keep_with_next and j + 1 < len(items):
        j += 1
    return j


def _section_height(items, i) -> float:
    """Height [in] of the section starting at item ``i``, figures at their least."""
    total = 0.0
    for j in range(i, len(items)):
        if j > i and items[j].section_start:
            break
        it = items[j]
        total += it.min_height if it.min_height is not None else it.height
    return total


#: A section that does not fit in what is left of the page still starts there when at least
#: this share of the page is left (rather than leave the page half empty).
SECTION_START_ROOM = 0.5
#: The last section, when it would spill less than this share of a page onto the next one,
#: starts on a new page instead (when it fits on one): the report does not end on a page of
#: a few orphan rows.
SECTION_SPILL = 0.25


def _pull_forward(items, i, room) -> None:
    """Move the text and tables after the figure ``items[i]`` that fit in ``room`` [in] in front
    of it (the figure then opens the next page instead of leaving this one half empty).
    """
    k = i + 1
    moved = []
    while k < len(items) and not items[k].section_start and items[k].min_height is None:
        end = _chain_end(items, k)
        if any(items[m].min_height is not None for m in range(k, end + 1)):
            break
        need = _need(items, k)
        if need > room:
            break
        moved += items[k:end + 1]
        room -= need
        k = end + 1
    if moved:
        items[i:k] = [*moved, items[i]]


def paginate(items) -> list[list[tuple]]:
    """Place items on pages: a list per page of (item, y_top [in], height [in]).

    A section starts on a new page only when it does not fit in what is left of the current
    one and less than :data:`SECTION_START_ROOM` of the page is left, or when it is the last
    and would spill less than :data:`SECTION_SPILL` of a page onto the next (and fits on a new
    one); a figure that does not fit lets the text and tables after it fill the page first.

    Parameters
    ----------
    items : sequence
        The document's items in order (as :func:`clmfit.report.pdf` lays them out), each with
        its height [in], whether it starts a section or a page, and a figure's least height.

    Returns
    -------
    list of list of tuple
        The pages.
    """
    _, _, height = _content()
    top = MARGIN_IN["top"]
    items = list(items)
    pages: list[list[tuple]] = [[]]
    y = 0.0

    def new_page():
        nonlocal y
        pages.append([])
        y = 0.0

    i = 0
    while i < len(items):
        it = items[i]
        if it.section_start and pages[-1]:
            section = _section_height(items, i)
            left = height - y
            last = not any(items[j].section_start for j in range(i + 1, len(items)))
            short_spill = last and section - left < SECTION_SPILL * height <= height - section
            if it.new_page or (section > left and (left < SECTION_START_ROOM * height
                                                   or short_spill)):
                new_page()
        need = _need(items, i)
        if y + need > height and pages[-1]:
            if it.min_height is not None:
                _pull_forward(items, i, height - y)
                if items[i] is not it:
                    continue
            new_page()
            if it.repeat_head:
                for h in it.repeat_head:
                    pages[-1].append((h, top + y, h.height))
                    y += h.height
        h = it.height
        if it.min_height is not None:
            h = max(min(it.height, height - y), min(it.min_height, height - y))
        pages[-1].append((it, top + y, h))
        y += h
        i += 1
    return pages


def page_fill(pages) -> list[float]:
    """How much of each page's text area the placed items use [-], from 0 to 1.

    Parameters
    ----------
    pages : list of list of tuple
        The pages of :func:`paginate`.

    Returns
    -------
    list of float
        One share per page.
    """
    _, _, height = _content()
    top = MARGIN_IN["top"]
    return [max((y + h - top for _, y, h in placed), default=0.0) / height for placed in pages]

"""Render a report :class:`~clmfit.report.document.Document` as one self-contained HTML file.

Figures are inline SVG images (``data:`` URLs), the style sheet is inline, there are no scripts
and no external references (a Content-Security-Policy forbids them too); the page reflows on a
phone and prints on A4 (sections flow on; figures, table rows and the warnings box are not
split, and a table's headings repeat on every page it covers). All text is escaped. Equal
documents give equal files, and the date is on a line of its own.
"""

from __future__ import annotations

import base64
import io
from html import escape

from clmfit.report.document import (
    Document,
    Figure,
    Heading,
    KeyValues,
    Notice,
    Paragraph,
    Table,
)

#: The page loads nothing: inline styles and data: images only, no scripts, no connections.
CSP = "default-src 'none'; img-src data:; style-src 'unsafe-inline'"

CSS = """\
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,"Helvetica Neue",Arial,sans-serif;
line-height:1.45;color:#1b1b1b;background:#fff;margin:0 auto;max-width:52rem;padding:1rem}
h1{font-size:1.6rem;margin:.5rem 0}
h2{font-size:1.3rem;margin:2.2rem 0 .6rem;padding-bottom:.2rem;border-bottom:1px solid #bbb}
h3{font-size:1.1rem;margin:1.4rem 0 .4rem}
p.date{color:#555;margin-top:0}
.scroll{overflow-x:auto;margin:.6rem 0 1rem}
table{border-collapse:collapse;font-variant-numeric:tabular-nums}
caption{caption-side:top;text-align:left;font-weight:600;padding:.2rem 0}
th,td{border:1px solid #c8c8c8;padding:.25rem .55rem;vertical-align:top}
thead th{background:#f2f2f2;text-align:center}
tbody th{text-align:left;font-weight:600;background:#fafafa}
td.num{text-align:right;white-space:nowrap}
table.kv td{word-break:break-word}
figure{margin:1rem 0}
figure img{display:block;max-width:100%;height:auto}
figcaption{font-size:.92rem;color:#444;margin-top:.3rem}
.notice{border:2px solid #b35900;background:#fff4e5;padding:.5rem .9rem;margin:1rem 0}
.notice h3{margin:.1rem 0 .3rem;color:#8a4500}
.notice ul{margin:.2rem 0;padding-left:1.2rem}
@page{size:A4;margin:18mm 16mm 20mm}
@media print{body{max-width:none;padding:0;font-size:10pt}h2{margin-top:1.4rem}
h2,h3,caption{break-after:avoid}.new-page{break-before:page}figure,tr,.notice{break-inside:avoid}
thead{display:table-header-group}figure img{max-height:160mm;width:auto}
.scroll{overflow:visible}}
"""


def render_html(doc: Document) -> str:
    """The document as an HTML5 page (str).

    Parameters
    ----------
    doc : Document
        The report.

    Returns
    -------
    str
        The page.
    """
    body = [
        f"<h1>{escape(doc.title)}</h1>\n",
        f'<p class="date">Report date: {escape(doc.date)}</p>\n',
    ]
    for block in doc.blocks:
        body.append(_block(block))
    return (
        "<!DOCTYPE html>\n"
        '<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f'<meta http-equiv="Content-Security-Policy" content="{CSP}">\n'
        f"<title>{escape(doc.title)}</title>\n<style>\n{CSS}</style>\n</head>\n<body>\n"
        + "".join(body)
        + "</body>\n</html>\n"
    )


def _block(block) -> str:
    if isinstance(block, Heading):
        level = min(block.level + 1, 6)
        cls = ' class="new-page"' if block.new_page else ""
        return f"<h{level}{cls}>{escape(block.text)}</h{level}>\n"
    if isinstance(block, Paragraph):
        return f"<p>{escape(block.text)}</p>\n"
    if isinstance(block, KeyValues):
        return _key_values(block)
    if isinstance(block, Table):
        return _table(block)
    if isinstance(block, Notice):
        items = "".join(f"<li>{escape(t)}</li>\n" for t in block.items)
        return (f'<div class="notice" role="note"><h3>{escape(block.title)}</h3>\n'
                f"<ul>\n{items}</ul></div>\n")
    if isinstance(block, Figure):
        return _figure(block)
    raise TypeError(f"no HTML for a {type(block).__name__}")


def _caption(text: str) -> str:
    return f"<caption>{escape(text)}</caption>" if text else ""


def _key_values(block: KeyValues) -> str:
    rows = "".join(
        f'<tr><th scope="row">{escape(k)}</th><td>{escape(v)}</td></tr>\n' for k, v in block.rows
    )
    return (f'<div class="scroll"><table class="kv">{_caption(block.caption)}\n<tbody>\n{rows}'
            "</tbody></table></div>\n")


def _table(block: Table) -> str:
    head = "<tr>" + "".join(f'<th scope="col">{escape(c)}</th>' for c in block.columns) + "</tr>"
    if block.units:
        head += "\n<tr>" + "".join(f"<th>{escape(u)}</th>" for u in block.units) + "</tr>"
    rows = []
    for row in block.rows:
        first, *rest = row
        cells = "".join(f'<td class="num">{escape(c)}</td>' for c in rest)
        rows.append(f'<tr><th scope="row">{escape(first)}</th>{cells}</tr>\n')
    return (f'<div class="scroll"><table>{_caption(block.caption)}\n<thead>\n{head}\n</thead>\n'
            f"<tbody>\n{''.join(rows)}</tbody></table></div>\n")


def figure_svg(block: Figure) -> bytes:
    """The figure drawn at its preferred size, as SVG bytes without a date.

    Parameters
    ----------
    block : Figure
        The report's figure block.

    Returns
    -------
    bytes
        The SVG.
    """
    from clmfit.plotting import new_figure, style

    with style():
        fig = new_figure(block.width_in, block.height_in)
        block.draw(fig)
        buf = io.BytesIO()
        fig.savefig(buf, format="svg", metadata={"Date": None})
    return buf.getvalue()


def _figure(block: Figure) -> str:
    data = base64.b64encode(figure_svg(block)).decode("ascii")
    w, h = round(block.width_in * 96), round(block.height_in * 96)
    alt = escape(block.caption, quote=True)
    return (f'<figure><img width="{w}" height="{h}" alt="{alt}" '
            f'src="data:image/svg+xml;base64,{data}">\n'
            f"<figcaption>{escape(block.caption)}</figcaption></figure>\n")

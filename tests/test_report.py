"""Reports: the document built from results, its HTML (in a headless browser) and its PDF.

The spectra are those of an infinite CLM chain computed by quadrature over the chain wavenumber
(conftest), independently of the fit, so the parameters the report states can be checked against
the chain's own parameters.
"""

import json
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from conftest import TABLE1, chain_spectra_by_quadrature

from clmfit.cli import main
from clmfit.errors import InputError
from clmfit.fit import fit_clm, fit_lysmer
from clmfit.io import write_spectra
from clmfit.report import build_report, report_paths, write_report
from clmfit.report import paginate as paginate_module
from clmfit.report import pdf as pdf_module
from clmfit.report.build import report_date
from clmfit.report.document import Heading, KeyValues, Table
from clmfit.report.figures import calibration_figure
from clmfit.units import PARAMETER_NAMES, TABLE1_UNITS

ROOT = Path(__file__).resolve().parents[1]
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


@pytest.fixture(scope="module")
def results():
    spectra = chain_spectra_by_quadrature(TABLE1, np.arange(2.0, 82.0, 2.0), n=12)
    return fit_clm(spectra), fit_lysmer(spectra)


@pytest.fixture(scope="module")
def report(results, tmp_path_factory):
    """The report of both fits, written once: (document, html path, pdf path)."""
    doc = build_report(results, metadata={"note": "test <b>&</b> report"}, date="2026-01-02")
    html_path, pdf_path = write_report(doc, tmp_path_factory.mktemp("report") / "r")
    return doc, html_path, pdf_path


def _cells(doc):
    """Every formatted value the document states (key–value values and table cells)."""
    out = []
    for b in doc.blocks:
        if isinstance(b, KeyValues):
            out += [v for _, v in b.rows]
        elif isinstance(b, Table):
            out += [c for row in b.rows for c in row[1:]]
    return out


def _squash(text):
    return re.sub(r"\s+", "", text)


# --- the document -------------------------------------------------------------------------


def test_sections_follow_the_section_order_and_skip_missing_results(results):
    clm, lysmer = results
    heads = [b.text for b in build_report([lysmer, None, clm], date="d").blocks
             if isinstance(b, Heading) and b.level == 1]
    assert heads == ["Summary", "CLM calibration", "Lysmer analogue (single foundation)",
                     "References", "Appendix: inputs, versions, settings and timings"]
    only = build_report([clm], date="d")
    assert [b.text for b in only.blocks if isinstance(b, Heading)][1:-2] == ["CLM calibration"]
    assert len(only.figures) == 2  # data against fit, residuals
    with pytest.raises(InputError, match="results: no report section for a dict"):
        build_report([{"not": "a result"}])


def test_parameter_table_states_the_chain_parameters_in_table1_units(results):
    # Reference: the chain the spectra were computed from (quadrature, not the fit's model).
    # The table prints 5 significant digits, so each value is within 1e-4 (relative).
    doc = build_report([results[0]], date="d")
    table = next(b for b in doc.blocks if isinstance(b, Table))
    assert table.columns[1:] == PARAMETER_NAMES
    assert table.units[1:] == tuple(f"[{TABLE1_UNITS[k][1]}]" for k in PARAMETER_NAMES)
    fitted = dict(zip(PARAMETER_NAMES, table.rows[0][1:], strict=True))
    for k in PARAMETER_NAMES:
        expected = getattr(TABLE1, k) * TABLE1_UNITS[k][0]
        assert float(fitted[k]) == pytest.approx(expected, rel=1e-4), k
    assert table.rows[1][0] == "standard error"
    assert all(c.startswith("±") for c in table.rows[1][1:])


def test_a_held_parameter_is_reported_with_its_constraint():
    # Bounding d_c >= 0 on a chain whose d_c is negative makes the bound active at the optimum,
    # so d_c is held at 0 and has no standard error.
    spectra = chain_spectra_by_quadrature(TABLE1, np.arange(2.0, 82.0, 4.0), n=8)
    doc = build_report([fit_clm(spectra, bounds={"d_c": (0.0, None)})], date="d")
    table = next(b for b in doc.blocks if isinstance(b, Table))
    assert table.rows[0][-1] == "0" and table.rows[1][-1] == "held"
    assert "held: fixed by an active constraint" in table.caption
    pairs = dict(kv for b in doc.blocks if isinstance(b, KeyValues) for kv in b.rows)
    assert pairs["active constraints"] == "d_c >= 0"
    assert pairs["extra bounds (SI)"] == "d_c ≥ 0"


def test_provenance_names_file_settings_and_version(results):
    from clmfit import __version__

    doc = build_report(results, date="d")
    pairs = dict(kv for b in doc.blocks if isinstance(b, KeyValues) for kv in b.rows)
    assert pairs["clmfit version"] == __version__
    assert pairs["spectra file"] == "chain"
    assert pairs["band used"] == "2–80 Hz (40 frequencies)"
    assert pairs["foundations summed"].startswith("2n+1 = 25 (n = 12, pitch 0.6 m")
    assert pairs["weighting"].startswith("relative")
    assert pairs["active constraints"] == "none"


def test_report_date_honours_source_date_epoch(monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "86400")
    assert report_date() == "1970-01-02 00:00 UTC"


def test_calibration_figure_plots_the_data_it_is_given(results):
    clm, lysmer = results
    fig = calibration_figure(clm)
    assert len(fig.axes) == 6  # Re and Im of P1 and P2, and two residual panels
    re_p1 = next(ax for ax in fig.axes if ax.get_ylabel() == "Re P1 [MN/m]")
    np.testing.assert_array_equal(re_p1.lines[0].get_ydata(), clm.data["P1"].real / 1e6)
    assert len(calibration_figure(lysmer).axes) == 3


# --- HTML ---------------------------------------------------------------------------------


class _Tags(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.refs = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.refs += [(tag, k, v) for k, v in attrs if k in ("src", "href", "srcset", "data")]


def test_html_is_self_contained_escaped_and_uses_real_tables(report):
    doc, html_path, _ = report
    text = html_path.read_text(encoding="utf-8")
    parser = _Tags()
    parser.feed(text)
    assert "script" not in parser.tags and "link" not in parser.tags
    assert parser.refs and all(v.startswith("data:image/svg+xml;base64,") for _, _, v in
                               parser.refs)
    assert len(parser.refs) == len(doc.figures)
    n_tables = sum(isinstance(b, KeyValues | Table) for b in doc.blocks)
    assert parser.tags.count("table") == n_tables
    assert "test &lt;b&gt;&amp;&lt;/b&gt; report" in text and "<b>" not in text
    assert '<meta name="viewport"' in text
    for cell in _cells(doc):  # every stated value appears, escaped, in a table cell
        assert f">{cell.replace('&', '&amp;').replace('<', '&lt;').replace('>', '&gt;')}<" \
            in text, cell


def _browser():
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


def _page_requests(net_log: Path):
    """URLs the page asked the network stack for (requests whose top frame is a file:// page).

    Chromium's own background requests (updates, sign-in) carry no file:// isolation key and
    are left out; the control test below shows a page's request is caught.
    """
    log = json.loads(net_log.read_text())
    types = {v: k for k, v in log["constants"]["logEventTypes"].items()}
    urls = []
    for e in log["events"]:
        p = e.get("params") or {}
        if types.get(e["type"]) == "URL_REQUEST_START_JOB" and "url" in p:
            if "file://" in p.get("network_isolation_key", "") or p.get("initiator") == "null":
                urls.append(p["url"])
    return urls


def _screenshot(browser, page: Path, tmp: Path):
    png, net = tmp / f"{page.stem}.png", tmp / f"{page.stem}.json"
    cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", "--disable-extensions", f"--user-data-dir={tmp / 'profile'}",
           f"--screenshot={png}", "--window-size=412,1400", f"--log-net-log={net}",
           page.resolve().as_uri()]
    subprocess.run(cmd, capture_output=True, timeout=60, check=False)
    assert png.is_file(), f"{browser} wrote no screenshot"
    return png, net


def test_html_renders_in_headless_chromium_without_network(report, tmp_path):
    browser = _browser()
    if browser is None:
        pytest.skip("no chromium binary found (install Debian's chromium; see .ci/chromium.sh)")
    import matplotlib.image

    _, html_path, _ = report
    png, net = _screenshot(browser, html_path, tmp_path)
    img = matplotlib.image.imread(png)[..., :3].mean(axis=2)
    # A blank page is uniform: its grey levels have no spread and no dark pixels.
    assert img.std() > 0.05 and (img < 0.5).mean() > 0.01
    assert _page_requests(net) == []

    # Control: the same check catches a page that does load something from the network.
    control = tmp_path / "control.html"
    control.write_text('<!DOCTYPE html><p>control</p><img src="http://192.0.2.1/x.png">')
    _, net = _screenshot(browser, control, tmp_path)
    assert _page_requests(net) == ["http://192.0.2.1/x.png"]


# --- PDF ----------------------------------------------------------------------------------


def test_pdf_is_a4_with_numbered_pages_each_with_text_and_a_vector_figure(report):
    import pypdf

    doc, _, pdf_path = report
    reader = pypdf.PdfReader(pdf_path)
    n = len(reader.pages)
    assert n == len(paginate_module.paginate(pdf_module._items(doc))) and n >= 2
    texts = []
    for i, page in enumerate(reader.pages, start=1):
        w, h = float(page.mediabox.width), float(page.mediabox.height)
        assert (w, h) == pytest.approx((595.3, 841.9), abs=0.5)  # A4 [pt]
        text = page.extract_text()
        texts.append(text)
        assert f"page {i} of {n}" in text
        if not re.search(r"^Figure \d+\. ", text, re.M):  # a page of text: page 1, references
            continue
        assert "frequency [Hz]" in text  # the x label of every figure
        content = page.get_contents().get_data()
        # a vector figure: a hundred and more path segments and marker forms (data points, ticks),
        # against a few dozen rules for the tables; and no raster image
        ops = len(re.findall(rb"\s(?:l|c|re|Do)\n", content))
        assert ops > 150, f"page {i}: {ops} drawing operations, no vector figure"
        xobjects = page["/Resources"].get("/XObject", {})
        assert all(x.get_object()["/Subtype"] == "/Form" for x in xobjects.values())
    # one source, two formats: every value the document states is in the PDF's text
    squashed = _squash("".join(texts))
    for cell in _cells(doc):
        assert _squash(cell) in squashed, cell


def test_pdf_splits_long_tables_repeating_headings_and_text_pages_have_no_figure_ops():
    import io

    import pypdf

    from clmfit.report.document import Document

    rows = tuple((f"row {i}", f"{i * 0.5:g}") for i in range(120))
    doc = Document("long", "d", (Heading("Section"), Table(("x", "y"), rows, ("", "[m]"), "T")))
    buf = io.BytesIO()
    n = pdf_module.render_pdf(doc, buf)
    pages = pypdf.PdfReader(io.BytesIO(buf.getvalue())).pages
    assert n == len(pages) >= 2
    text = [p.extract_text() for p in pages]
    assert all("[m]" in t for t in text)  # the units row heads every part of the table
    assert all(f"row {i}" in "".join(text) for i in range(120))
    # control for the figure check above: a page of text and rules has few drawing operations
    for p in pages:
        assert len(re.findall(rb"\s(?:l|c|re|Do)\n", p.get_contents().get_data())) < 100


# --- files and the command line -----------------------------------------------------------


def test_report_paths_strip_a_format_suffix():
    assert report_paths("out/cal") == (Path("out/cal.html"), Path("out/cal.pdf"))
    assert report_paths("out/cal.pdf") == (Path("out/cal.html"), Path("out/cal.pdf"))


def test_failed_render_leaves_old_report_and_no_temporary_file(results, tmp_path, monkeypatch):
    old_html, old_pdf = tmp_path / "r.html", tmp_path / "r.pdf"
    old_html.write_text("old")
    old_pdf.write_text("old")

    def broken(doc, fh):
        fh.write(b"%PDF-1.4 half")
        raise RuntimeError("disk full")

    monkeypatch.setattr(pdf_module, "render_pdf", broken)
    doc = build_report([results[1]], date="d")
    with pytest.raises(RuntimeError, match="disk full"):
        write_report(doc, tmp_path / "r")
    assert old_html.read_text() == "old" and old_pdf.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.html", "r.pdf"]


@pytest.fixture
def spectra_file(tmp_path):
    path = tmp_path / "spectra.csv"
    spectra = chain_spectra_by_quadrature(TABLE1, np.arange(2.0, 82.0, 4.0), n=8)
    write_spectra(path, spectra, metadata={"E_Pa": "1.6e8", "note": "a <soil> & more"})
    return path


@pytest.mark.parametrize("out", ["missing/r", "spectra.csv/r"])
def test_unwritable_output_is_one_line_exit_2_and_writes_nothing(spectra_file, out, capsys):
    before = sorted(spectra_file.parent.rglob("*"))
    prefix = spectra_file.parent / out
    assert main(["report", "--soil", str(spectra_file), "-o", str(prefix)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("clmfit report: error:"), err
    assert "r.html" in err
    assert sorted(spectra_file.parent.rglob("*")) == before
    assert main(["calibrate", str(spectra_file), "--report", str(prefix)]) == 2


def test_calibrate_report_writes_both_files(spectra_file, capsys):
    prefix = spectra_file.parent / "calibration"
    assert main(["calibrate", str(spectra_file), "--report", str(prefix)]) == 0
    assert "k_f [MN/m]" in capsys.readouterr().out  # the table is still printed
    html = Path(f"{prefix}.html").read_text(encoding="utf-8")
    # the Lysmer fit was not asked for
    assert '<h2 class="new-page">CLM calibration</h2>' in html and "Lysmer" not in html
    assert "a &lt;soil&gt; &amp; more" in html  # header metadata, escaped
    assert Path(f"{prefix}.pdf").read_bytes()[:5] == b"%PDF-"

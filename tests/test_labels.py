"""What a person reads on figures and tables: plain numbers on log axes, θ as multiples of π,
nominal one-third-octave bands, units on every column, E in MPa, no orphan rows on a page."""

import numpy as np
import pytest
from conftest import TABLE1

import clmfit
from clmfit.plotting import pi_multiple
from clmfit.report import paginate as paginate_module
from clmfit.report import pdf as pdf_module
from clmfit.report.document import Document, KeyValues, Paragraph, Table
from clmfit.report.vibration_sections import vibration_blocks
from clmfit.track.deviation import deviation_summary
from clmfit.vibration.metrics import band_centres, nominal_centre
from clmfit.vibration.summary import VibrationSummary


def _labels(axis):
    """Every tick label of a drawn axis, major and minor (empty ones left out)."""
    return [t.get_text() for minor in (False, True)
            for t in axis.get_ticklabels(minor=minor) if t.get_text()]


@pytest.fixture(scope="module")
def receptances():
    freq = np.arange(2.0, 81.0, 2.0)
    return [clmfit.track_receptance(clmfit.TrackParameters(), foundation, freq)
            for foundation in (clmfit.Foundation("winkler"),
                               clmfit.Foundation("clm", parameters=TABLE1))]


def test_log_frequency_axes_read_plain_numbers(receptances):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = receptances[0].plot()
    FigureCanvasAgg(fig).draw()
    ax_m, ax_p = fig.axes[:2]
    freq = _labels(ax_p.xaxis)
    assert {"10", "20", "30"} <= set(freq), freq  # 2–80 Hz: minor ticks labelled, plainly
    assert not any("times" in t or "^" in t for t in freq), freq
    # magnitudes of 1e-9 m/N keep their powers of ten: 0.000000001 would be unreadable
    assert all("10^{" in t for t in _labels(ax_m.yaxis))


def test_theta_legends_are_multiples_of_pi():
    values = [0.0, np.pi, np.pi / 2, 3 * np.pi / 4, np.pi / 3, 0.37 * np.pi]
    assert [pi_multiple(t) for t in values] == ["0", "π", "π/2", "3π/4", "π/3", "0.37π"]


def test_one_third_octave_bands_carry_their_nominal_iec_labels():
    centres = band_centres(0.8, 100.0)
    assert [nominal_centre(f) for f in centres] == [
        "0.8", "1", "1.25", "1.6", "2", "2.5", "3.15", "4", "5", "6.3", "8", "10", "12.5",
        "16", "20", "25", "31.5", "40", "50", "63", "80", "100"]


def _summary():
    band = band_centres(1.0, 50.0)
    levels = np.full((2, len(band)), 40.0)
    levels[0, 6] = levels[1, 11] = 70.0  # peaks in the 3.98 Hz (4 Hz) and 12.59 Hz bands
    return VibrationSummary(np.array([[0.0, 8.0], [0.0, 16.0]]), np.array([1.0, 0.5]),
                            np.array([0.4, 0.2]), band, levels,
                            metadata={"soil_E_pa": "160000000", "soil_nu": "0.3"})


def test_vibration_tables_name_the_nominal_band_and_give_e_in_mpa():
    summary = _summary()
    text = str(summary)
    assert "4 Hz, 70.0 dB" in text and "12.5 Hz, 70.0 dB" in text and "3.98" not in text
    blocks = vibration_blocks(summary)
    table = next(b for b in blocks if isinstance(b, Table))
    assert [r[-1] for r in table.rows] == ["4 Hz, 70.0 dB", "12.5 Hz, 70.0 dB"]
    inputs = dict(next(b for b in blocks if isinstance(b, KeyValues)).rows)
    assert inputs["soil E [MPa]"] == "160" and "soil E [Pa]" not in inputs


def test_receptance_deviation_table_gives_the_peaks_units(receptances):
    head = deviation_summary(receptances, reference="winkler").table().splitlines()[1]
    assert "1st peak [Hz]" in head and "ref peak [Hz]" in head


def _rows_per_page(blocks):
    """How many rows of the one table in ``blocks`` each page holds (pages without any left
    out): a table's rows are the items that repeat its head on a new page."""
    pages = paginate_module.paginate(pdf_module._items(Document("t", "d", tuple(blocks))))
    counts = [sum(1 for it, _, _ in placed if it.repeat_head) for placed in pages]
    return [c for c in counts if c]


def test_a_short_table_moves_whole_rather_than_leave_rows_on_a_page_of_their_own():
    rows = tuple((f"row {i}", str(i)) for i in range(12))
    for filler in (2300, 2500, 2700):  # the table meets the page end at different rows
        blocks = [Paragraph("x " * filler), Table(("name", "value"), rows, caption="short")]
        assert _rows_per_page(blocks) == [12], filler


def test_a_long_table_breaks_with_enough_rows_on_both_sides():
    rows = tuple((f"row {i}", str(i)) for i in range(70))
    for filler in range(200, 2800, 300):
        blocks = [Paragraph("x " * filler), Table(("name", "value"), rows, caption="long")]
        counts = _rows_per_page(blocks)
        assert sum(counts) == 70 and min(counts) >= pdf_module.MIN_ROWS_AT_BREAK, (filler,
                                                                                   counts)


def test_the_last_section_starts_a_new_page_rather_than_end_on_a_few_orphan_rows():
    from clmfit.report.document import Heading

    rows = tuple((f"key {i}", "value") for i in range(30))
    for filler in (700, 900):  # the appendix would spill 6 rows (14 % of a page) otherwise
        blocks = (Heading("A"), Paragraph("x " * filler), Heading("Appendix"), KeyValues(rows))
        pages = paginate_module.paginate(pdf_module._items(Document("t", "d", blocks)))
        assert len(pages) == 2 and pages[1][0][0].section_start, filler
        assert sum(1 for it, _, _ in pages[1] if it.min_height is None) == 1 + len(rows)

"""The issue's acceptance: the track on the extended CLM follows the track on the half-space.

Reference: the same track (default :class:`TrackParameters`) on the soil's own compliances X_j
(``--foundation halfspace``), computed by the receptance code's adaptive Floquet rule; the
extended chain is fitted with the default tolerance (1 % RMS, 3 % largest). Soils: the two the
project ships and one generated here with :func:`clmfit.soil_spectra` (a coarse grid).
"""

from pathlib import Path

import numpy as np
import pytest

import clmfit
from clmfit.errors import InputError
from clmfit.soil import FoundationGeometry, Layer, SoilProfile
from clmfit.track.foundations import Foundation, read_extended_calibration

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = {"table1": ROOT / "datasets" / "table1_soil.csv",
           "layered": ROOT / "datasets" / "layered_soft_over_stiff.csv"}


def _generated():
    """A stiff-over-soft-ish two-layer soil the tests do not ship: 2 m at 80 MPa on 300 MPa."""
    profile = SoilProfile((Layer(2.0, 80e6, 1800, 0.33, 6e-4),
                           Layer(np.inf, 300e6, 2000, 0.3, 3e-4)))
    return clmfit.soil_spectra(profile, FoundationGeometry(n=12), np.arange(2.0, 101.0, 2.0))


@pytest.fixture(scope="module", params=["table1", "layered", "generated"])
def case(request):
    sp = _generated() if request.param == "generated" else clmfit.load_spectra(
        SHIPPED[request.param])
    fit = clmfit.fit_clm_extended(sp)
    f = sp.select(1.0, 100.0).freq_hz
    track = clmfit.TrackParameters()
    hs = clmfit.track_receptance(track, Foundation("halfspace", spectra=sp), f, n_transfer=0)
    ext = clmfit.track_receptance(track, Foundation("clm-extended", extended=fit.model), f,
                                  n_transfer=0)
    return request.param, fit, hs, ext


def test_the_extended_track_follows_the_halfspace_track(case):
    name, fit, hs, ext = case
    assert fit.met, fit
    for position in ("sleeper", "midspan"):
        e = np.abs(np.abs(ext.point[position]) / np.abs(hs.point[position]) - 1)
        assert np.sqrt(np.mean(e**2)) <= 0.01, (name, position)
        assert e.max() <= 0.03, (name, position)


def test_the_fit_estimate_of_the_track_error_is_the_receptance_codes(case):
    # the fit's own estimate (64 Floquet phases) against the adaptive rule: same to 1e-3
    name, fit, hs, ext = case
    e = max(np.sqrt(np.mean((np.abs(ext.point[p]) / np.abs(hs.point[p]) - 1) ** 2))
            for p in ("sleeper", "midspan"))
    assert abs(e - fit.best.track_rms) < 1e-3, name


def test_no_negative_dissipation_on_the_check_grid(case):
    name, fit, *_ = case
    assert fit.best.margin >= -1e-9, name
    # and on an independent grid, 4x denser in θ than the fit and 8x per decade
    w = np.geomspace(2 * np.pi * 0.01, 2 * np.pi * 1e4, 96 * 6)
    P = fit.model.stiffness(w, np.linspace(0, np.pi, 129))
    assert np.min(P.imag / np.abs(P)) > -1e-6, name
    assert fit.model.m_f >= 0


def test_the_calibration_json_round_trips(case, tmp_path):
    _, fit, *_ = case
    path = tmp_path / "x.json"
    fit.save(path)
    back = clmfit.load_extended_calibration(path)
    np.testing.assert_array_equal(back.model.coefficients, fit.model.coefficients)
    np.testing.assert_array_equal(back.model.poles, fit.model.poles)
    assert [c.as_dict() for c in back.candidates] == [c.as_dict() for c in fit.candidates]
    assert back.chosen == fit.chosen
    assert read_extended_calibration(path, "--params").model.m_f == fit.model.m_f
    with pytest.raises(InputError, match="extended CLM calibration"):
        clmfit.load_calibration(path, model="clm")  # a five-parameter one asked for
    again = clmfit.load_calibration(path)  # one loader for every model of the format
    assert isinstance(again, type(back)) and again.to_dict() == back.to_dict()
    assert str(back).splitlines()[1:] == str(fit).splitlines()[1:]


def test_the_result_prints_and_plots(case, tmp_path):
    name, fit, *_ = case
    assert "\n" not in repr(fit) and "array" not in repr(fit)
    text = str(fit)
    assert "<- chosen" in text and "passivity" in text and "weighting" in text
    assert "<table>" in fit._repr_html_()
    fig = fit.plot()
    assert len(fig.axes[0].lines) == 2 * 5
    if name == "layered":
        fig.savefig(tmp_path / "extended.png")

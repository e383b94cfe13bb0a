"""The extended CLM: its equivalence with today's CLM, its realisation, and exact recovery.

References: :func:`clmfit.model.chain_stiffness` (the five-parameter chain), an independent
network solve of the realisation's elements (:func:`network_stiffness`), and spectra of an
exact extended chain built here by θ-quadrature, X_j = (1/2π)∫ e^{−ijθ}/P(θ) dθ.
"""

from pathlib import Path

import numpy as np
import pytest

import clmfit
from clmfit.errors import InputError
from clmfit.extended.fit_core import check_grids, fit_fixed, passivity_margin
from clmfit.extended.model import ExtendedCLM
from clmfit.extended.realisation import elements, network_stiffness
from clmfit.model import CLMParameters, chain_stiffness
from clmfit.spectra import Spectra

ROOT = Path(__file__).resolve().parents[1]
CHAIN = ROOT / "datasets" / "clm_chain_table1.csv"
#: The chain of datasets/clm_chain_table1.csv (its header, Table 1 of the paper).
TABLE1 = CLMParameters(146.78, 3.624e7, 73560.0, 1.243e7, -8250.0)


def _exact_chain() -> ExtendedCLM:
    """A passive chain: K = 2, one complex pair (−15 ± 40i Hz), every element positive."""
    pole = 2 * np.pi * complex(-15.0, 40.0)
    rows = [[40e6, 50e3, 5e6, 3e6], [5e6, 10e3, 1e6, 0.5e6], [1e6, 2e3, 0.3e6, 0.2e6]]
    return ExtendedCLM(50.0, np.array([pole]), np.array(rows))


def _spectra_by_quadrature(model: ExtendedCLM, freq_hz, n=20, n_theta=512) -> Spectra:
    """X_j = (1/2π) ∫ e^{−ijθ} / P(θ, ω) dθ by the trapezoid rule (exponentially accurate for
    a periodic analytic integrand)."""
    theta = 2 * np.pi * np.arange(n_theta) / n_theta
    j = np.arange(-n, n + 1)
    inv = 1.0 / model.stiffness(2 * np.pi * np.asarray(freq_hz), theta)
    X = inv @ np.exp(-1j * np.outer(theta, j)) / n_theta
    return Spectra(np.asarray(freq_hz, dtype=float), j, X, 0.6, source="exact extended chain")


def test_k1_without_poles_is_todays_clm():
    w = 2 * np.pi * np.linspace(0.5, 300, 40)
    theta = np.linspace(0, np.pi, 17)
    ours = ExtendedCLM.from_clm(TABLE1).stiffness(w, theta)
    ref = chain_stiffness(TABLE1, w[:, None], theta[None, :])
    assert np.max(np.abs(ours - ref) / np.abs(ref)) < 1e-13


def test_fit_with_k1_order0_on_the_clm_chain_gives_the_clm_back():
    # exact spectra of the five-parameter chain: K = 1, no poles is that chain, so the fit
    # over every θ recovers the five numbers of the file's header (4 significant digits there)
    r = clmfit.fit_clm_extended(clmfit.load_spectra(CHAIN), neighbours=1, order=0)
    m = r.model
    got = [m.m_f, *m.coefficients[0], *m.coefficients[1]]
    want = [TABLE1.m_f, TABLE1.k_f, TABLE1.d_f, TABLE1.k_c, TABLE1.d_c]
    np.testing.assert_allclose(got, want, rtol=2e-3)
    assert r.best.impedance_rms < 1e-3


def test_the_realisation_is_the_model():
    m = _exact_chain()
    real = ExtendedCLM(30.0, np.array([-2 * np.pi * 12.0 + 0j, 2 * np.pi * complex(-8, 60)]),
                       np.random.default_rng(1).normal(size=(4, 5)) * 1e6)
    w, theta = 2 * np.pi * np.geomspace(0.3, 400, 30), np.linspace(0, np.pi, 9)
    for model in (m, real):
        ref = model.stiffness(w, theta)
        net = network_stiffness(elements(model), w, theta)
        assert np.max(np.abs(net - ref)) < 1e-9 * np.max(np.abs(ref))


def test_exact_chain_is_recovered():
    truth = _exact_chain()
    sp = _spectra_by_quadrature(truth, np.arange(1.0, 101.0))
    r = clmfit.fit_clm_extended(sp, neighbours=2, order=2)
    got = r.model
    np.testing.assert_allclose(got.poles, truth.poles, rtol=1e-6)
    np.testing.assert_allclose(got.m_f, truth.m_f, rtol=1e-5)
    scale = np.abs(truth.coefficients).max(axis=1, keepdims=True)
    assert np.max(np.abs(got.coefficients - truth.coefficients) / scale) < 1e-5
    assert r.best.track_rms < 1e-6 and r.met


def test_passivity_is_enforced_and_holds_on_a_denser_grid():
    # the layered soil: without constraints the fit of this size is active somewhere
    sp = clmfit.load_spectra(ROOT / "datasets" / "layered_soft_over_stiff.csv").select(0, 100)
    theta = np.linspace(0, np.pi, 33)
    P = 1.0 / (sp.X @ np.exp(1j * np.outer(sp.j, theta)))
    core = fit_fixed(sp.omega, theta, P, 3, 4)
    assert core.solver == "CLARABEL" and core.active > 0
    # an independent grid: 4x denser than the fit's in theta, 8x per decade, 3 decades out
    w = np.geomspace(sp.omega[0] / 1e3, sp.omega[-1] * 1e3, 96 * 9)
    t = np.linspace(0, np.pi, 129)
    Pm = core.model.stiffness(w, t)
    assert np.min(Pm.imag / np.abs(Pm)) > -1e-7
    assert passivity_margin(core.model, *check_grids(sp.omega, theta, core.model.poles)) > -1e-9
    # the same size and poles without the constraints has negative dissipation: they matter
    free = fit_fixed(sp.omega, theta, P, 3, 4, poles=core.model.poles, constrained=False)
    Pf = free.model.stiffness(w, t)
    assert np.min(Pf.imag / np.abs(Pf)) < -1e-3 and free.margin < -1e-3
    assert free.rel_rms < core.rel_rms  # and fit a little closer: the constraints cost


def test_bad_sizes_and_poles_are_refused():
    sp = clmfit.load_spectra(CHAIN)
    for kwargs, field in (({"neighbours": 0}, "neighbours"), ({"order": -1}, "order"),
                          ({"tolerance": 0.0}, "tolerance"),
                          ({"fit_fmin_hz": 50, "fit_fmax_hz": 10}, "fit_fmin_hz")):
        with pytest.raises(InputError) as err:
            clmfit.fit_clm_extended(sp, **kwargs)
        assert err.value.field == field
    with pytest.raises(InputError):
        ExtendedCLM(1.0, np.array([1.0 + 0j]), np.zeros((2, 3)))  # an unstable pole


def test_an_active_chain_is_refused_as_a_foundation():
    from clmfit.track.foundations import Foundation

    ok = _exact_chain()
    Foundation("clm-extended", extended=ok)  # passive: every element positive
    rows = ok.coefficients.copy()
    rows[0, 1] = -rows[0, 1]  # a negative ground dashpot: Im P < 0 at low frequency, θ = 0
    with pytest.raises(InputError, match="not passive"):
        Foundation("clm-extended", extended=ExtendedCLM(ok.m_f, ok.poles, rows))


def test_the_cutting_planes_reach_the_minimiser_under_every_row():
    # reference: cvxpy with Clarabel (the project's lsq path) given at once every row of the
    # fit's passivity grid, the minima of Im P/|P| between the check grid's frequencies and the
    # exact minima over theta of Im P and of the limits at the answer (clmfit.extended.
    # passivity); the cutting-plane answer, which meets them all, has (nearly) the same objective
    from clmfit.extended.design import (
        _limit_weights,
        design_points,
        model_from_x,
        passivity_omega,
        passivity_rows,
        x_from_model,
    )
    from clmfit.extended.fit_core import _exact_rows, check_band, refined_minima, weighted_system
    from clmfit.extended.passivity import (
        check_frequencies,
        cosine_coefficients,
        cosine_minimum,
        passivity_violation,
    )
    from clmfit.lsq.conic import _solve_cvxpy

    sp = clmfit.load_spectra(ROOT / "datasets" / "layered_soft_over_stiff.csv").select(0, 100)
    theta = np.linspace(0, np.pi, 33)
    P = 1.0 / (sp.X @ np.exp(1j * np.outer(sp.j, theta)))
    core = fit_fixed(sp.omega, theta, P, 2, 4)
    poles = core.model.poles
    R, qb, col = weighted_system(sp.omega, theta, P, 2, poles)
    grids = check_grids(sp.omega, theta, poles)
    w_min, t_min, _ = refined_minima(core.model, *grids)
    w_x = check_frequencies(core.model, check_band(sp.omega))
    t_x = cosine_minimum(cosine_coefficients(core.model.terms(w_x).imag))[1]
    t_lim = [cosine_minimum(cosine_coefficients(y[None, :]))[1][0]
             for y in (core.model.coefficients[:, 0], *(core.model.coefficients @ _limit_weights(
                 poles, which) for which in ("low", "high")))]
    exact = np.vstack([passivity_rows(np.zeros(0), np.array(t_lim), 2, poles)[0][:-1],
                       design_points(w_x, t_x, 2, poles).imag])
    G = np.vstack([passivity_rows(passivity_omega(sp.omega, poles), theta, 2, poles)[0],
                   design_points(w_min, t_min, 2, poles).imag, exact]) / col
    G /= np.maximum(np.linalg.norm(G, axis=1, keepdims=True), 1e-300)
    y_ref, status = _solve_cvxpy("CLARABEL", R, qb, G, np.zeros(G.shape[0]))
    for _ in range(10):  # the reference too, until it is passive exactly in theta
        ref_model = model_from_x(y_ref / col, 2, poles)
        if passivity_violation(ref_model, check_band(sp.omega)) is None:
            break
        more = _exact_rows(ref_model, sp.omega, col)
        G = np.vstack([G, more / np.linalg.norm(more, axis=1, keepdims=True)])
        y_ref, status = _solve_cvxpy("CLARABEL", R, qb, G, np.zeros(G.shape[0]))
    assert status == "optimal"
    assert passivity_violation(ref_model, check_band(sp.omega)) is None
    ours = np.sum((R @ (x_from_model(core.model) * col) - qb) ** 2)
    ref = np.sum((R @ y_ref - qb) ** 2)
    # ours meets these rows and the check grid's too, which can only raise the objective;
    # measured 5e-6 above, to within Clarabel's tolerance of the reference
    assert ref * (1 - 1e-7) <= ours <= ref * (1 + 1e-4)
    # without the rows between grid points the minimiser dissipates negatively there
    n_grid = G.shape[0] - w_min.size - exact.shape[0]
    y_grid, _ = _solve_cvxpy("CLARABEL", R, qb, G[:n_grid], np.zeros(n_grid))
    assert passivity_margin(model_from_x(y_grid / col, 2, poles), *grids) < -1e-5


def _resampled(spectra, n_freq):
    """The spectra interpolated onto ``n_freq`` frequencies of their band (cheap, no solve)."""
    import dataclasses

    f = np.linspace(spectra.freq_hz[0], spectra.freq_hz[-1], n_freq)
    X = np.stack([np.interp(f, spectra.freq_hz, spectra.X[:, j].real)
                  + 1j * np.interp(f, spectra.freq_hz, spectra.X[:, j].imag)
                  for j in range(spectra.X.shape[1])], axis=1)
    return dataclasses.replace(spectra, freq_hz=f, X=X)


@pytest.mark.parametrize(("n_freq", "kwargs", "words"), [
    (9901, {"neighbours": 6, "order": 16}, "9901 frequencies up to K = 6, order 16 would take"),
    (9901, {}, "9901 frequencies up to K = 6, order 8 would take"),  # the largest size tried
])
def test_an_extended_fit_too_big_for_memory_is_refused_before_any_work(n_freq, kwargs, words,
                                                                       monkeypatch):
    """9901 frequencies at K = 6, order 16 once took 4.7 GB with no estimate."""
    import clmfit.extended.fit as fit

    def no_work(*args, **kwargs):
        raise AssertionError("fitted before the size was checked")

    monkeypatch.setattr(fit, "soil_impedance", no_work)
    big = _resampled(clmfit.load_spectra(ROOT / "datasets" / "table1_soil.csv"), n_freq)
    with pytest.raises(InputError, match=words) as err:
        clmfit.fit_clm_extended(big, **kwargs)
    gib = float(str(err.value).split("would take ~")[1].split(" GiB")[0])
    assert 2 < gib < 6, err.value
    assert fit.fit_memory(100, 6, 16) < 0.15 * fit.MAX_FIT_BYTES  # a usual band is far below

"""Calibration of the CLM and Lysmer parameters.

References: exact spectra of infinite CLM chains by wavenumber quadrature (conftest), for which
the sums P1, P2 equal the model's impedances; scipy's bounded least squares and SLSQP as
independent solvers of the constrained problems.
"""

import numpy as np
import pytest
from conftest import OTHER_SETS, TABLE1, chain_spectra_by_quadrature
from scipy.optimize import lsq_linear, minimize

from clmfit.errors import InputError
from clmfit.fit import fit_clm, fit_lysmer
from clmfit.lsq import DEFAULT_SOLVERS, EXACT_SOLVER
from clmfit.model import CLMParameters, infinite_chain_compliance, p1, p2
from clmfit.spectra import Spectra, spectra_impedances

FREQ = np.arange(1.0, 101.0)


def test_closed_form_chain_matches_wavenumber_quadrature():
    """The closed form of model.py against the θ-quadrature of the chain (independent)."""
    for params in (TABLE1, *OTHER_SETS):
        s = chain_spectra_by_quadrature(params, FREQ, n=15)
        exact = infinite_chain_compliance(params, s.omega, s.j)
        assert np.max(np.abs(exact - s.X)) <= 1e-12 * np.max(np.abs(s.X))


def test_sums_of_infinite_chain_are_model_impedances(table1_spectra):
    """Σ X_j = 1/P(0) and Σ (−1)^j X_j = 1/P(π) for the infinite chain (Eqs. 2–3)."""
    P1, P2 = spectra_impedances(table1_spectra)
    w = table1_spectra.omega
    np.testing.assert_allclose(P1, p1(TABLE1, w), rtol=1e-9)
    np.testing.assert_allclose(P2, p2(TABLE1, w), rtol=1e-9)


@pytest.mark.parametrize("params", [TABLE1, *OTHER_SETS], ids=["table1", "stiff", "soft"])
def test_exact_spectra_recover_parameters(params):
    s = chain_spectra_by_quadrature(params, FREQ, n=60)
    r = fit_clm(s)
    np.testing.assert_allclose(r.parameters.as_array(), params.as_array(), rtol=1e-6)
    assert r.parameters.d_c < 0
    assert r.active_constraints == ()
    assert r.solver == EXACT_SOLVER
    assert r.rel_rms_p1 < 1e-8 and r.rel_rms_p2 < 1e-8
    assert r.n == 60 and r.fmax_hz == 100.0


def test_absolute_weighting_also_recovers(table1_spectra):
    r = fit_clm(table1_spectra, weighting="absolute")
    np.testing.assert_allclose(r.parameters.as_array(), TABLE1.as_array(), rtol=1e-6)


# independent noise on the two sides makes the spectra asymmetric by ~1.5 %: every seed warns
# (above SYMMETRY_WARNING), which is not what this test is about
@pytest.mark.filterwarnings("ignore:.*not symmetric:clmfit.errors.ClmfitWarning")
def test_noisy_spectra_true_values_within_three_standard_errors():
    """Seeded complex noise: coverage of the 3σ intervals and calibration of σ itself.

    Noise of 0.2 % of |X_0| on every X_j, circular complex Gaussian. With correctly scaled
    standard errors each |error|/σ is about standard normal: nearly all seeds have all five
    within 3σ, and the RMS of error/σ over all seeds and parameters is near 1.
    """
    base = chain_spectra_by_quadrature(TABLE1, FREQ, n=20)
    truth = TABLE1.as_array()
    seeds = range(40)
    z_all, inside = [], 0
    for seed in seeds:
        rng = np.random.default_rng(seed)
        scale = 2e-3 * np.abs(base.X[:, [base.n]])
        noise = scale * (rng.standard_normal(base.X.shape) + 1j * rng.standard_normal(base.X.shape))
        s = Spectra(base.freq_hz, base.j, base.X + noise / np.sqrt(2), base.spacing_m)
        r = fit_clm(s)
        assert r.active_constraints == ()
        se = np.array([r.stderr[k] for k in r.fitted])
        z = (r.parameters.as_array() - truth) / se
        z_all.append(z)
        inside += np.all(np.abs(z) < 3)
    z_all = np.array(z_all)
    assert inside >= 37, f"only {inside} of 40 seeds had all five within 3 sigma"
    rms = np.sqrt(np.mean(z_all**2))
    assert 0.6 < rms < 1.6, f"RMS of error/sigma = {rms:.2f}, expected about 1"


def _weighted_design(spectra):
    """The weighted linear system, written out here from Eqs. (2)–(3) independently."""
    P1, P2 = spectra_impedances(spectra)
    w = spectra.omega
    z, o = np.zeros_like(w), np.ones_like(w)
    rows, rhs = [], []
    for P, c in ((P1, 0.0), (P2, 4.0)):
        wt = 1 / np.abs(P)
        rows.append(np.column_stack([-(w**2), o, z, c * o, z]) * wt[:, None])
        rhs.append(P.real * wt)
        rows.append(np.column_stack([z, z, w, z, c * w]) * wt[:, None])
        rhs.append(P.imag * wt)
    return np.vstack(rows), np.concatenate(rhs)


def test_active_user_bound_matches_scipy_bounded_lstsq(table1_spectra):
    bounds = {"k_c": (None, 5e6)}
    r = fit_clm(table1_spectra, bounds=bounds)
    A, b = _weighted_design(table1_spectra.select(fmax_hz=100))
    col = np.linalg.norm(A, axis=0)
    ref = lsq_linear(A / col, b, bounds=(np.r_[0, 0, 0, -np.inf, -np.inf] * col,
                                         np.r_[np.inf, np.inf, np.inf, 5e6, np.inf] * col),
                     tol=1e-14, method="bvls")
    np.testing.assert_allclose(r.parameters.as_array(), ref.x / col, rtol=1e-6)
    assert r.parameters.k_c == pytest.approx(5e6, rel=1e-12)
    assert r.active_constraints == ("k_c <= 5e+06",)
    assert np.isnan(r.stderr["k_c"]) and np.isfinite(r.stderr["m_f"])


def test_structural_constraint_active_matches_slsqp():
    """Data whose unconstrained fit has k_f + 4k_c < 0: the constraint must hold with equality."""
    w = 2 * np.pi * FREQ
    P1 = 30e6 - w**2 * 100 + 1j * w * 50e3
    P2 = -5e6 - w**2 * 100 + 1j * w * 20e3  # k_f + 4 k_c = -5 MN/m in the data
    X0, X1 = (1 / P1 + 1 / P2) / 2, (1 / P1 - 1 / P2) / 4
    s = Spectra(FREQ, np.arange(-1, 2), np.column_stack([X1, X0, X1]), 0.6)
    r = fit_clm(s)
    q = r.parameters
    assert "k_f + 4 k_c >= 0" in r.active_constraints
    assert q.k_f + 4 * q.k_c == pytest.approx(0.0, abs=1e-6 * q.k_f)

    A, b = _weighted_design(s)
    col = np.linalg.norm(A, axis=0)
    cons = [{"type": "ineq", "fun": lambda y, g=g: g @ (y / col)}
            for g in np.array([[1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 0, 1, 0, 0],
                               [0, 1, 0, 4, 0], [0, 0, 1, 0, 4]], float)]
    y0 = q.as_array() * col * 1.01
    ref = minimize(lambda y: np.sum((A / col @ y - b) ** 2), y0, constraints=cons,
                   method="SLSQP", options={"ftol": 1e-16, "maxiter": 500})
    np.testing.assert_allclose(q.as_array(), ref.x / col, rtol=1e-5, atol=1e-3)


def test_infeasible_bounds_raise():
    s = chain_spectra_by_quadrature(TABLE1, FREQ, n=5)
    with pytest.raises(InputError, match="infeasible"):
        fit_clm(s, bounds={"k_f": (None, 1e6), "k_c": (None, -1e6)})
    with pytest.raises(InputError, match="lower"):
        fit_clm(s, bounds={"m_f": (10, 5)})


def test_fallback_when_clarabel_fails(monkeypatch, table1_spectra):
    import cvxpy as cp

    original = cp.Problem.solve

    def failing(self, *args, solver=None, **kw):
        if solver == "CLARABEL":
            raise cp.error.SolverError("simulated failure")
        return original(self, *args, solver=solver, **kw)

    monkeypatch.setattr(cp.Problem, "solve", failing)
    r = fit_clm(table1_spectra, solvers=DEFAULT_SOLVERS)  # the cvxpy path alone
    assert r.solver != "CLARABEL"
    assert r.solver_failures and "CLARABEL" in r.solver_failures[0]
    np.testing.assert_allclose(r.parameters.as_array(), TABLE1.as_array(), rtol=1e-5)


def test_band_and_n_are_applied_and_recorded(table1_spectra):
    r = fit_clm(table1_spectra, fmin_hz=5, fmax_hz=50, n=10)
    assert r.freq_hz.min() == 5 and r.freq_hz.max() == 50 and r.n == 10
    d = r.to_dict()
    assert d["fit"]["fmin_hz"] == 5 and d["fit"]["fmax_hz"] == 50 and d["fit"]["n"] == 10
    with pytest.raises(InputError, match="at least 3"):
        fit_clm(table1_spectra, fmin_hz=10, fmax_hz=11)


def test_evaluate_at_any_frequency(table1_spectra):
    r = fit_clm(table1_spectra)
    f = np.array([0.5, 17.3, 250.0])
    np.testing.assert_allclose(r.evaluate(f)["P2"], p2(TABLE1, 2 * np.pi * f), rtol=1e-6)


def test_lysmer_recovers_single_foundation():
    """An uncoupled chain (k_c = d_c = 0) is a set of Lysmer oscillators: F/X_0 = P exactly."""
    params = CLMParameters(m_f=120.0, k_f=50e6, d_f=90e3)
    s = chain_spectra_by_quadrature(params, FREQ, n=3)
    r = fit_lysmer(s)
    assert r.model == "lysmer" and r.fitted == ("m_f", "k_f", "d_f")
    np.testing.assert_allclose(r.parameters.as_array(), params.as_array(), rtol=1e-6,
                               atol=1e-9)
    assert r.rel_rms_p1 < 1e-9 and np.isnan(r.rel_rms_p2)


@pytest.mark.parametrize("params", [TABLE1, *OTHER_SETS], ids=["table1", "stiff", "soft"])
def test_released_fit_of_exact_chain_spectra_is_the_constrained_fit(params):
    """m_f > 0 and no constraint active: dropping m_f >= 0 changes nothing (same truth)."""
    s = chain_spectra_by_quadrature(params, FREQ, n=60)
    r = fit_clm(s, mass_nonnegative=False)
    np.testing.assert_allclose(r.parameters.as_array(), params.as_array(), rtol=1e-6)
    np.testing.assert_allclose(r.parameters.as_array(), fit_clm(s).parameters.as_array(),
                               rtol=1e-9)
    assert r.active_constraints == ()


def _negative_mass_spectra(perturb):
    """Three-receiver spectra whose P1, P2 are CLM impedances with m_f = -40 kg (times a smooth
    complex factor 1 + perturb * (f/100)^2 i, which no CLM reproduces exactly)."""
    q = CLMParameters(m_f=-40.0, k_f=60e6, d_f=120e3, k_c=15e6, d_c=-20e3)
    w = 2 * np.pi * FREQ
    g = 1 + 1j * perturb * (FREQ / 100) ** 2
    P1, P2 = p1(q, w) * g, p2(q, w) * g
    X0, X1 = (1 / P1 + 1 / P2) / 2, (1 / P1 - 1 / P2) / 4
    return q, Spectra(FREQ, np.arange(-1, 2), np.column_stack([X1, X0, X1]), 0.6)


@pytest.mark.parametrize("perturb", [0.0, 0.05], ids=["exact", "perturbed"])
def test_released_and_constrained_fits_when_the_mass_constraint_binds(perturb):
    """A convex least-squares problem without m_f >= 0 whose minimiser has m_f < 0.

    Theory (strictly convex problem): the constrained minimiser lies on m_f = 0, so
    m_f = max(0, m_f_unc). The other parameters do NOT stay: m_f appears only in the real rows,
    so d_f, d_c (imaginary rows) are those of the released fit, while k_f, k_c are refitted
    with m_f held at 0. References: scipy's bounded least squares (lsq_linear, BVLS) for both
    problems, the structural constraints checked inactive in them.
    """
    q, s = _negative_mass_spectra(perturb)
    con = fit_clm(s)
    rel = fit_clm(s, mass_nonnegative=False)
    if perturb == 0:  # exact data of a negative mass: the released fit returns them
        np.testing.assert_allclose(rel.parameters.as_array(), q.as_array(), rtol=1e-6)
    A, b = _weighted_design(s)
    col = np.linalg.norm(A, axis=0)
    inf = np.inf
    for lower_m, res in ((0.0, con), (-inf, rel)):
        ref = lsq_linear(A / col, b, bounds=(np.r_[lower_m, 0, 0, -inf, -inf],
                                             np.full(5, inf)), tol=1e-14, method="bvls")
        x = ref.x / col
        assert x[1] + 4 * x[3] > 0 and x[2] + 4 * x[4] > 0  # structural rows inactive
        np.testing.assert_allclose(res.parameters.as_array(), x, rtol=1e-6, atol=1e-6)
    m_unc = rel.parameters.m_f
    assert m_unc < -1.0 and con.parameters.m_f == 0.0 == max(0.0, m_unc)
    assert con.active_constraints == ("m_f >= 0",) and rel.active_constraints == ()
    c, r = con.parameters, rel.parameters
    assert c.d_f == pytest.approx(r.d_f, rel=1e-9) and c.d_c == pytest.approx(r.d_c, rel=1e-9)
    # k_f, k_c take up part of the released fit's -ω²m_f > 0 (a stiffness growing with ω²):
    # k_f rises, so the released k_f is not the constrained one
    assert c.k_f > r.k_f * (1 + 1e-3)
    assert abs(c.k_c - r.k_c) > 1e-3 * abs(r.k_c)


def test_polish_puts_an_interior_answer_on_its_constraint():
    """An interior-point answer stopped short of a bound (m_f = 0.025 instead of 0) is moved
    onto it exactly; the reference is the equality-constrained minimiser computed by hand."""
    from clmfit.lsq import _polish

    rng = np.random.default_rng(3)
    A = rng.standard_normal((40, 3))
    b = A @ np.array([-0.5, 1.0, 2.0]) + 0.01 * rng.standard_normal(40)  # wants x0 < 0
    C, d = np.eye(3)[:1], np.zeros(1)  # x0 >= 0
    exact = np.r_[0.0, np.linalg.lstsq(A[:, 1:], b, rcond=None)[0]]
    y, active, polished = _polish(A, b, C, d, exact + np.array([2.5e-2, 1e-3, -1e-3]))
    assert polished and list(active) == [0]
    np.testing.assert_allclose(y, exact, rtol=1e-12, atol=1e-14)

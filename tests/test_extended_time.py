"""The extended CLM in the time domain: the finite FE track against the Floquet model.

References, all independent of the FE assembly:

- the extended chain's own rational formula P(θ, ω) (:meth:`ExtendedCLM.stiffness`), against
  the FE matrices of one cell summed as a Floquet mode and condensed;
- the Floquet receptance of the infinite track (:func:`clmfit.track.receptance
  .track_receptance`), against the static and the harmonic steady-state response of the
  finite FE track stepped by the Newmark scheme of ``simulate``;
- the energy identity of the Newmark average-acceleration scheme (ΔE = −dt v̄ᵀ C v̄), for the
  free decay on the fitted extended chain of the layered soil in its network form (symmetric
  matrices, a mechanical energy), with a non-passive chain as the negative control;
- the network form itself, against the default states form (:mod:`clmfit.run.fe_extended`):
  the same trajectory step by step, so the states form never gains energy either.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

import clmfit
from clmfit.extended.model import ExtendedCLM
from clmfit.extended.realisation import elements, network_stiffness
from clmfit.run.fe import assemble_track
from clmfit.run.fe_extended import internal_names
from clmfit.run.integrate import integrate
from clmfit.run.newmark import banded_factor
from clmfit.run.vehicle import VehicleParameters
from clmfit.track.foundations import Foundation
from clmfit.track.parameters import TrackParameters
from clmfit.track.receptance import track_receptance

TRACK = TrackParameters()


@pytest.fixture(scope="module")
def table1():
    """The extended chain fitted to the Table 1 soil (K = 3, order 2)."""
    return clmfit.fit_clm_extended(clmfit.load_spectra("datasets/table1_soil.csv")).model


@pytest.fixture(scope="module")
def layered():
    """The extended chain fitted to the layered soil (K = 4, order 8)."""
    return clmfit.fit_clm_extended(
        clmfit.load_spectra("datasets/layered_soft_over_stiff.csv")).model


@pytest.fixture(scope="module")
def mixed():
    """A K = 2 chain with a real pole (a Maxwell term, which the fitted chains of the shipped
    soils do not have) and a complex pair, every amplitude positive (passive:
    ``check_passive`` accepts it)."""
    poles = np.array([-400.0 + 0.0j, -90.0 + 260.0j])
    c = np.array([[1.0e8, 4.0e4, 2.0e7, 1.0e7, 5.0e6],
                  [1.5e7, 2.0e3, 3.0e6, 1.0e6, 5.0e5],
                  [4.0e6, 1.0e3, 1.0e6, 5.0e5, 2.0e5]])
    return ExtendedCLM(20.0, poles, c)


def _floquet_cell(fe, model, omega, theta, j):
    """P(θ, ω) of the FE track's foundation network at sleeper j: the rows of its foundation
    and internal dofs, the columns of every cell j + m with phase e^{imθ}, the ballast
    removed, the internal dofs condensed."""
    z = (fe.K + 1j * omega * fe.C - omega**2 * fe.M).tocsr()
    rows = np.r_[fe.foundation_dof[j], fe.internal_dof[j]]
    cell = np.zeros((rows.size, rows.size), dtype=complex)
    for m in range(-model.K, model.K + 1):
        cols = np.r_[fe.foundation_dof[j + m], fe.internal_dof[j + m]]
        cell += z[rows][:, cols].toarray() * np.exp(1j * m * theta)
    cell[0, 0] -= TRACK.k_b + 1j * omega * TRACK.d_b
    return cell[0, 0] - cell[0, 1:] @ np.linalg.solve(cell[1:, 1:], cell[1:, 0])


@pytest.mark.parametrize("form", ["states", "network"])
def test_fe_cell_is_the_extended_chain(layered, form):
    fe = assemble_track(TRACK, "clm-extended", layered, 20, 2, realisation=form)
    # one internal dof per pole (states), or per pole, term and k (network)
    nq = (len(layered.poles) if form == "states" else
          len({d for e in elements(layered) for d in e["joins"] if d.startswith("q")}))
    assert fe.internal_dof.shape == (20, nq) and nq == len(internal_names(layered, form))
    # numbered along the track: each sleeper's internal dofs right after its foundation dof
    assert np.all(fe.internal_dof[:, 0] == fe.foundation_dof + 1)
    worst = 0.0
    net = elements(layered)
    for f_hz in (0.5, 7.0, 33.0, 120.0):
        w = 2 * np.pi * f_hz
        for theta in (0.0, 0.4, 1.7, np.pi):
            ref = layered.stiffness([w], [theta])[0, 0]
            described = network_stiffness(net, [w], [theta])[0, 0]  # realisation.py's own
            got = _floquet_cell(fe, layered, w, theta, 10)
            worst = max(worst, abs(got - ref) / abs(ref), abs(got - described) / abs(ref))
    assert worst < 1e-10  # measured 1e-15: one network assembled three ways, round-off only


@pytest.mark.parametrize("form", ["states", "network"])
def test_fe_cell_with_a_real_pole_is_the_chain(mixed, form):
    """The real pole's state (q̇ + p q = p u_j in the states form, a spring and dashpot in
    series in the network), next to a pair, against the rational formula."""
    fe = assemble_track(TRACK, "clm-extended", mixed, 12, 1, realisation=form)
    worst = 0.0
    for f_hz in (0.3, 9.0, 60.0, 400.0):
        for theta in (0.0, 1.1, np.pi):
            ref = mixed.stiffness([2 * np.pi * f_hz], [theta])[0, 0]
            got = _floquet_cell(fe, mixed, 2 * np.pi * f_hz, theta, 6)
            worst = max(worst, abs(got - ref) / abs(ref))
    assert worst < 1e-10  # round-off: one chain assembled two ways


def test_states_form_steps_as_the_network_with_a_real_pole(mixed):
    """As the test below, on the chain with a Maxwell term: the first-order state steps to
    the same trajectory as its spring-dashpot pair (measured 8e-14 of the peak; the chain is
    passive by ``check_passive``, and the network's energy falls at every step)."""
    runs = [_free_decay(assemble_track(TRACK, "clm-extended", mixed, 21, 2, realisation=form),
                        n_steps=800) for form in ("states", "network")]
    (_, u_s, fe_s), (e_n, u_n, fe_n) = runs
    a = u_s[:, np.setdiff1d(np.arange(fe_s.n_dof), fe_s.internal_dof.ravel())]
    b = u_n[:, np.setdiff1d(np.arange(fe_n.n_dof), fe_n.internal_dof.ravel())]
    assert np.abs(a - b).max() <= 1e-9 * np.abs(b).max()
    assert np.diff(e_n).max() <= 1e-12 * e_n[0]  # a passive chain: the network loses energy


@pytest.mark.parametrize("form", ["states", "network"])
def test_track_ends_are_free(layered, form):
    """Under a uniform static displacement of every foundation (internal dofs condensed at
    ω = 0) the couplings, which depend on relative motion only, carry nothing, so each
    foundation feels k_0 alone, the end ones included: the cells at the ends have lost the
    elements to foundations off the track instead of being tied to a fixed ground there."""
    fe = assemble_track(TRACK, "clm-extended", layered, 12, 1, realisation=form)
    f, q = fe.foundation_dof, fe.internal_dof.ravel()
    k = fe.K.toarray()
    k[f, f] -= TRACK.k_b  # the ballast
    kff, kfq, kqf, kqq = (k[np.ix_(r, c)] for r, c in ((f, f), (f, q), (q, f), (q, q)))
    static = kff - kfq @ np.linalg.solve(kqq, kqf)
    force = static @ np.ones(len(f))
    np.testing.assert_allclose(force, layered.coefficients[0, 0], rtol=1e-9)


def test_static_response_is_the_floquet_one(table1, layered):
    for model in (table1, layered):
        fe = assemble_track(TRACK, "clm-extended", model, 61, 4)
        x = fe.x_sleepers[30]
        static = fe.rail_deflection(fe.static_response(x, 1.0), x)
        rec = track_receptance(TRACK, Foundation("clm-extended", extended=model), [0.01],
                               positions=("sleeper",))
        alpha = complex(np.ravel(rec.point["sleeper"])[0])
        # 0.01 Hz is static to (ω/ω_track)² ~ 1e-8; the 36 m finite track to the decay of the
        # static bowl (measured 1e-7 off)
        assert abs(static / alpha.real - 1) < 1e-4


def _harmonic_amplitude(fe, x, f_hz, steps_per_period=100, periods=30):
    """Steady-state rail deflection at x [m] per unit harmonic force there, from the Newmark
    recurrence of ``simulate`` (A u₊ = B u + D u₋ + f₊ + 2f + f₋), ramped in over 4 periods,
    read over the last 5 periods as a complex amplitude (u = Im(α e^{iωt}) for sin ωt)."""
    w, dt = 2 * np.pi * f_hz, 1.0 / (f_hz * steps_per_period)
    M, C, K = fe.M, fe.C, fe.K
    lu = banded_factor(K + (2 / dt) * C + (4 / dt**2) * M, definite=False)
    b_mat = ((8 / dt**2) * M - 2 * K).tocsr()
    d_mat = (-(K - (2 / dt) * C + (4 / dt**2) * M)).tocsr()
    load = fe.load_vector(x, 1.0)
    t = np.arange(periods * steps_per_period + 1) * dt
    g = np.sin(w * t) * np.where(t * f_hz < 4, 0.5 * (1 - np.cos(np.pi * t * f_hz / 4)), 1.0)
    e, xi = fe.locate(x)
    dofs, shape = fe.element_dofs(e), fe.shape(xi)
    u_old, u = np.zeros(fe.n_dof), np.zeros(fe.n_dof)
    hist = np.zeros(t.size)
    for i in range(1, t.size - 1):
        u_new = lu.solve(b_mat @ u + d_mat @ u_old + load * (g[i + 1] + 2 * g[i] + g[i - 1]))
        u_old, u = u, u_new
        hist[i + 1] = shape @ u[dofs]
    last = t > t[-1] - 5 / f_hz
    basis = np.column_stack([np.sin(w * t[last]), np.cos(w * t[last])])
    s, c = np.linalg.lstsq(basis, hist[last], rcond=None)[0]
    return s + 1j * c


def test_harmonic_steady_state_is_the_floquet_receptance(table1):
    """Within 0.5 %: the scheme's own error is its period error (ω dt)²/12 = 3e-4 at 100 steps
    per period, times the receptance's slope (up to ~3 near the track's resonance), and the
    36 m track's ends reflect little (the soil damps the waves): with 200 steps per period on
    101 sleepers the errors fall to 7e-6, 7e-5, 2.6e-4, so neither is near the bound."""
    fe = assemble_track(TRACK, "clm-extended", table1, 61, 4)
    x = fe.x_sleepers[30]
    freqs = [10.0, 40.0, 80.0]
    rec = track_receptance(TRACK, Foundation("clm-extended", extended=table1), freqs,
                           positions=("sleeper",))
    alpha = np.ravel(rec.point["sleeper"])
    for f_hz, a in zip(freqs, alpha, strict=True):
        got = _harmonic_amplitude(fe, x, f_hz)
        assert abs(got / a - 1) < 5e-3, f_hz  # measured 3e-5, 3e-4, 1.0e-3


def test_quasi_static_run_is_the_static_receptance(table1):
    """The wheel crawling at 5 km/h: the rail under the reference sleeper, as the wheel passes
    over it, deflects by the wheel load times the static receptance of the infinite track."""
    fe = assemble_track(TRACK, "clm-extended", table1, 61, 2)
    x_ref = fe.x_sleepers[30]
    res = integrate(fe, VehicleParameters(), 5 / 3.6, 1e-4, x_ref - 0.3, x_ref + 0.3)
    rec = track_receptance(TRACK, Foundation("clm-extended", extended=table1), [0.01],
                           positions=("sleeper",))
    static = res.static_wheel_load * complex(np.ravel(rec.point["sleeper"])[0]).real
    # measured 1e-5: the dynamic effect of 5 km/h and the finite track; 1 % is the bound
    assert abs(res.rail_ref.max() / static - 1) < 0.01


def _free_decay(fe, dt=1e-4, n_steps=2000):
    """Newmark average acceleration (velocity form, the same A) from the track's static shape
    under 100 kN at the middle sleeper, released at rest: E = ½vᵀMv + ½uᵀKu and u every step,
    and the track."""
    M, C, K = fe.M, fe.C, fe.K
    lu = banded_factor(K + (2 / dt) * C + (4 / dt**2) * M, definite=False)
    u = fe.static_response(fe.x_sleepers[fe.n_sleepers // 2], 1e5)
    v = np.zeros(fe.n_dof)
    energy, path = [0.5 * u @ (K @ u)], [u]
    for _ in range(n_steps):
        u_new = lu.solve((4 / dt**2) * (M @ u) + (4 / dt) * (M @ v) + (2 / dt) * (C @ u)
                         - K @ u)
        v = 2 * (u_new - u) / dt - v
        u = u_new
        energy.append(0.5 * v @ (M @ v) + 0.5 * u @ (K @ u))
        path.append(u)
    return np.array(energy), np.array(path), fe


def test_free_decay_never_gains_energy(layered):
    """The scheme changes E by −dt v̄ᵀCv̄ exactly; the extended chain has elements of negative
    value, so that is not ≤ 0 term by term, but the passive chain as a whole dissipates: E
    never grows (beyond round-off, 1e-12 E₀) and the run decays. A chain made non-passive
    (d_0 < 0, 3× the size of its fitted value) gains energy in some steps: the test can fail.
    In the network form, whose E is the mechanical energy; the next test ties the states form's
    steps to these."""
    fe = assemble_track(TRACK, "clm-extended", layered, 31, 2, realisation="network")
    e = _free_decay(fe)[0]
    assert np.diff(e).max() <= 1e-12 * e[0]  # measured −1e-8 E₀ (every step loses energy)
    assert e[-1] < 1e-3 * e[0]  # measured 3e-5 after 0.2 s

    c = layered.coefficients.copy()
    c[0, 1] = -3 * abs(c[0, 1])
    active = ExtendedCLM(layered.m_f, layered.poles, c)
    e_bad = _free_decay(assemble_track(TRACK, "clm-extended", active, 31, 2,
                                       realisation="network"))[0]
    assert np.diff(e_bad).max() > 1e-7 * e_bad[0]


def test_states_form_steps_as_the_network(layered):
    """The two forms realise one P(θ, ω), and the trapezoidal rule of the scheme maps each to
    the same discrete transfer function: released from the same static shape, the rail,
    sleepers and foundations follow one trajectory, step by step, to round-off (measured
    3e-13 of the peak over 2000 steps), so the energy test above holds for the states form."""
    runs = [_free_decay(assemble_track(TRACK, "clm-extended", layered, 31, 2,
                                       realisation=form))
            for form in ("states", "network")]
    (_, u_s, fe_s), (_, u_n, fe_n) = runs
    track = np.setdiff1d(np.arange(fe_s.n_dof), fe_s.internal_dof.ravel())
    same = np.setdiff1d(np.arange(fe_n.n_dof), fe_n.internal_dof.ravel())
    assert track.size == same.size
    a, b = u_s[:, track], u_n[:, same]
    assert np.abs(a - b).max() <= 1e-9 * np.abs(b).max()
    assert np.abs(b[-1]).max() < 0.1 * np.abs(b[0]).max()  # and the run decays


@pytest.mark.parametrize("form", ["states", "network"])
def test_indefinite_matrix_refused_when_definite_required(layered, form):
    fe = assemble_track(TRACK, "clm-extended", layered, 10, 1, realisation=form)
    a = fe.K + 1e4 * fe.C + 4e8 * fe.M
    from clmfit.errors import SolverError

    with pytest.raises(SolverError, match="not positive definite"):  # or not symmetric
        banded_factor(a, definite=True)
    singular = sp.csr_matrix((3, 3))
    with pytest.raises(SolverError, match="singular"):
        banded_factor(singular + sp.diags([1.0, 0.0, 1.0]), definite=False)


def test_extended_chain_of_the_clm_runs_as_the_clm():
    """K = 1 without poles is today's CLM (ExtendedCLM.from_clm): the same matrices, so the same
    run to round-off, through the extended assembly and solver choice."""
    from clmfit.track.soil_scaling import TABLE1_MANUAL

    runs = []
    for kind, soil in (("clm", TABLE1_MANUAL), ("clm-extended",
                                                 ExtendedCLM.from_clm(TABLE1_MANUAL))):
        fe = assemble_track(TRACK, kind, soil, 24, 2)
        assert fe.n_dof == 24 * 6 - 2 * 1  # rail w, θ per node; sleeper and foundation
        xr = fe.x_sleepers[12]
        runs.append(integrate(fe, VehicleParameters(), 300 / 3.6, 1e-4, xr - 2.5, xr + 2.5))
    for name in ("rail_ref", "foundation_ref", "contact_force"):
        a, b = getattr(runs[0], name), getattr(runs[1], name)
        assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max(), name


def test_time_step_sees_the_extended_cell():
    """The extended cell's local mode reduces to the CLM's √((k_b + k_f + 4k_c)/m_f)/2π for
    the chain of today's CLM, and to the pole's |a|/2π when a heavy foundation mass makes the
    mass mode slow."""
    from clmfit.run.time_step import extended_cell_hz, local_modes
    from clmfit.track.soil_scaling import TABLE1_MANUAL

    veh = VehicleParameters()
    clm = local_modes(assemble_track(TRACK, "clm", TABLE1_MANUAL, 5, 1), veh, 9.4e10)
    ext = local_modes(assemble_track(TRACK, "clm-extended", ExtendedCLM.from_clm(TABLE1_MANUAL),
                                     5, 1), veh, 9.4e10)
    assert ext.foundation_hz == pytest.approx(clm.foundation_hz, rel=1e-12)
    heavy = ExtendedCLM(1e7, np.array([-50.0 + 2000.0j]), np.array([[1e6, 0.0, 1e5, 1e5]]))
    assert extended_cell_hz(heavy, TRACK.k_b) == pytest.approx(abs(heavy.poles[0]) / (2 * np.pi))

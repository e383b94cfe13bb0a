"""The vehicles start in their steady ride on a drawn rail, not at rest above their wheels: two
passes that start at other distances from the same (anchored) rail give the same forces there.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from clmfit.run.train_start import profile_cosines, start_decay_m, steady_departure
from clmfit.run.vehicle import VehicleParameters
from clmfit.run.vehicle_parts import vehicle_parts

V = 300 / 3.6


def _ride(parts, cosines, offsets, x0, length_m):
    """The bodies and bogies ridden from rest above their wheels over ``length_m`` of the
    cosines, the wheelsets following them (an ODE, solved by scipy): their departure from rest
    above the wheels at the end, and at every metre."""
    M, C, K = (m.toarray() for m in (parts.M, parts.C, parts.K))
    wheel = np.asarray(parts.wheel)
    free = np.setdiff1d(np.arange(M.shape[0]), wheel)
    mf, cf, kf = (X[np.ix_(free, free)] for X in (M, C, K))
    cw, kw = C[np.ix_(free, wheel)], K[np.ix_(free, wheel)]
    ts = -np.arange(np.floor(length_m), -0.5, -1.0) / V  # every metre, ending at t = 0
    t0 = ts[0]

    amp, k, phi = (np.array([c[j] for c in cosines]) for j in range(3))  # (axles, waves)
    x_axle = (x0 - np.asarray(offsets))[:, None]

    def wheels(t):  # wheelset displacement (down) and velocity: −r and −ṙ under each axle
        arg = k * (x_axle + V * t) + phi
        return -(amp * np.cos(arg)).sum(axis=1), (amp * k * V * np.sin(arg)).sum(axis=1)

    quasi = -np.linalg.solve(kf, kw)
    minv = np.linalg.inv(mf)

    def rhs(t, y):
        z, dz = wheels(t)
        q, dq = y[:free.size], y[free.size:]
        return np.concatenate([dq, minv @ (-(cf @ dq) - kf @ q - cw @ dz - kw @ z)])

    z0, dz0 = wheels(t0)
    y0 = np.concatenate([quasi @ z0, quasi @ dz0])
    sol = solve_ivp(rhs, (t0, 0.0), y0, t_eval=ts, rtol=1e-8, atol=1e-11, method="DOP853")
    dep = sol.y[:free.size] - np.array([quasi @ wheels(t)[0] for t in sol.t]).T
    return free, dep


def test_the_steady_start_is_where_a_long_ride_from_rest_ends():
    """Two of the paper's axles 3 m apart, wheels following two cosines (40 m and 15 m): after
    a ride from rest of 12 decay lengths of the slowest mode (the car body's bounce, 0.84 Hz,
    ζ = 0.06: 259 m at 300 km/h, e^-9 = 1.2e-4 of the start's departure left), the ODE's bodies
    and bogies depart from rest above their wheels by the steady state of the frequency-domain
    solve, to 3e-4 of that departure (the remainder, 1.2e-4, and the ODE's tolerance). The ride's
    departure decays, against the steady state, as e^(-x / start_decay_m), to 2 %."""
    vehicles = [VehicleParameters(), VehicleParameters()]
    offsets = np.array([0.0, 3.0])
    parts = vehicle_parts(vehicles)
    decay = start_decay_m(parts, V)
    assert decay == pytest.approx(258.5, abs=1.0)  # v / (ζω), ζω = 0.322 1/s
    k = 2 * np.pi / np.array([40.0, 15.0])
    cos = (np.array([3e-3, 0.5e-3]), k, np.array([0.3, 2.0]))
    cosines = (cos, cos)
    x0 = 123.4
    free, ride = _ride(parts, cosines, offsets, x0, 9 * decay)
    steady = steady_departure(parts, cosines, x0, offsets, V, [0.0])[0]
    assert np.all(steady[np.asarray(parts.wheel)] == 0)
    scale = np.abs(ride).max()
    assert scale > 1e-3  # the start from rest departs by millimetres
    assert np.abs(ride[:, -1] - steady[free]).max() < 3e-4 * scale
    # the remembered start: the ride's distance from the steady state decays at the rate of
    # the slowest mode (a line fitted to the log of the body's peaks from 2 to 8 lengths)
    times = (np.arange(ride.shape[1]) - ride.shape[1] + 1) / V
    gap = np.abs(ride - steady_departure(parts, cosines, x0, offsets, V, times)[:, free].T)[0]
    peaks = np.nonzero((gap[1:-1] > gap[:-2]) & (gap[1:-1] >= gap[2:]))[0] + 1
    peaks = peaks[(peaks > 2 * decay) & (peaks < 8 * decay)]
    slope = np.polyfit(peaks.astype(float), np.log(gap[peaks]), 1)[0]
    assert -1 / slope == pytest.approx(decay, rel=0.02)


def test_profile_cosines_of_a_rail_and_its_wheels():
    """A drawn rail's cosines (coherence 0.5: the left rail's and the independent part's,
    anchored at 11 m) rebuild its mean at the samples to round-off; an Excitation adds each
    axle's wheel harmonics; a profile of samples only or a smooth rail has none."""
    from clmfit.run.rail_profiles import draw_rails
    from clmfit.run.track_spectra import track_spectrum
    from clmfit.run.wheel_defects import Excitation

    rails = draw_rails(track_spectrum("german-low"), 30.0, seed=2, coherence=0.5,
                       band_m=(0.5, 50.0), dx=0.05, origin_m=11.0)
    rail = rails.irregularity()
    A, k, phi = profile_cosines(rail, 1)[0]
    x = rails.x[::7]
    z = (A[None, :] * np.cos(np.outer(x, k) + phi[None, :])).sum(axis=1)
    assert np.abs(z - rails.mean[::7]).max() < 1e-12 * np.abs(rails.mean).max()
    wheel = (np.array([1e-4]), np.array([2.0]), np.array([0.5]))
    ex = Excitation(rail, None, None, (wheel, wheel), 2.9, {})
    assert profile_cosines(ex, 2)[1][0].size == A.size + 1
    assert profile_cosines(Excitation(None, None, None, (wheel,), 2.9, {}), 1)[0][0].size == 1
    assert profile_cosines(lambda x: 0 * x, 1) is None
    assert profile_cosines(None, 1) is None
    from clmfit.run.irregularity import Irregularity
    from clmfit.run.train_start import AT_REST, STEADY, start_words

    assert start_words(rail) == STEADY and start_words(None) == STEADY
    assert start_words(Irregularity(rails.x, rails.mean, "measured")) == AT_REST


def _pass(window_m):
    from clmfit.run.rail_profiles import anchor_m
    from clmfit.studies.simulation import simulate

    run = simulate(foundations="clm", irregularity="german-low", seed=0,
                   forces_length_m=window_m, forces_taper_m=0.0)
    res = run.results[0]
    a = anchor_m(run.plan, 0.6)
    return res, a, res.x_wheel - a


def _differences(short, long_):
    """Largest differences of the contact force and of the raw soil forces of two passes at
    the same positions from the anchor, over their peaks."""
    (ra, aa, ua), (rb, ab, ub) = short, long_
    shift = round((ub[0] - ua[0]) / (ua[1] - ua[0]))  # steps: the same positions
    assert shift < 0 and np.abs(ub[-shift:][:10] - ua[:10]).max() < 1e-9
    n = min(ua.size, ub.size + shift)
    u = ua[:n]
    # both 30 m past their starts (the wheel's fast transient), 10 m before the nearer end of
    # a rail (its end's own effect)
    keep = (u > max(ua[0], ub[0]) + 30.0) & (u < min(ua[-1], ub[-1]) - 10.0)
    f = np.abs(rb.contact_force[-shift:][:n] - ra.contact_force[:n])[keep].max()
    f /= ra.contact_force.max()
    # soil forces of the short window's sleepers, found in the long one by their positions
    sa = ra.x_sleepers[ra.soil_force_sleepers] - aa
    jb = [int(np.argmin(np.abs(rb.x_sleepers[rb.soil_force_sleepers] - ab - s))) for s in sa]
    every = ra.soil_force_every
    assert rb.soil_force_every == every and shift % every == 0
    fa, fb = ra.soil_force, rb.soil_force[-shift // every:][:, jb]
    m = min(fa.shape[0], fb.shape[0])
    on = keep[::every][:m]
    s = np.abs(fb[:m] - fa[:m])[on].max() / np.abs(fa).max()
    return f, s


def test_two_windows_give_the_same_forces_on_the_shared_rail():
    """One axle at 300 km/h over german-low, seed 0, soil-force windows of 40 m and 70 m (their
    middles, where the rail is anchored, 15 m apart: the longer window's pass starts 15 m
    farther from the same rail). From 30 m past the later start to 10 m before the nearer rail
    end, the contact force and the soil forces of the shared sleepers agree to 3e-4 of their
    peaks (measured 1.0e-4: what the steady start leaves of the car body's start, the track's
    share, remembered over 259 m per 1/e).
    """
    f, s = _differences(_pass(40.0), _pass(70.0))
    assert f < 3e-4 and s < 3e-4


def test_started_at_rest_above_the_wheels_the_two_windows_differ(monkeypatch):
    """The passes of the test above started as before the steady start (the bodies at rest
    above their wheels) differ by over 1e-2 of the peaks (measured 3.7 %): the car body's
    bounce from the start, 0.84 Hz at ζ = 0.06, still rings where the windows meet."""
    import clmfit.run.integrate as integrate

    monkeypatch.setattr(integrate, "profile_cosines", lambda *args: None)
    f, s = _differences(_pass(40.0), _pass(70.0))
    assert f > 1e-2 and s > 1e-2

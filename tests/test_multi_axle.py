"""Several axles on the track at once (:func:`clmfit.run.integrate.integrate` with ``vehicles``
and ``axle_offsets``) and the soil forces a run records.

References used here: the static equilibrium of the whole track (the ballast carries every
wheel load to the ground), the compiled stepping against the reference loop (round-off), and,
for superposition, an independent Newmark integration of the linear track written in this file:
the track is linear, so a two-axle run differs from the sum of its single-axle runs only by the
track's response to the change of the contact forces, which is what the contact (and the
vehicles it couples) explains.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse.linalg import splu

from clmfit.errors import InputError
from clmfit.run.fe import assemble_track, hermite
from clmfit.run.integrate import integrate
from clmfit.run.irregularity import Irregularity
from clmfit.run.vehicle import VehicleParameters
from clmfit.track.parameters import TrackParameters
from clmfit.track.soil_scaling import TABLE1_MANUAL

SPEED = 300 / 3.6  # [m/s]
DT = 1e-4  # [s]
BOGIE = 2.5  # [m]


def _track(foundation="clm", n_sleepers=40):
    return assemble_track(TrackParameters(), foundation, TABLE1_MANUAL, n_sleepers, 4)


def _rough(fe):
    xs = np.linspace(0.0, fe.length, 4000)  # 0.2 mm at 1.3 m: 64 Hz at 300 km/h
    return Irregularity(xs, 2e-4 * np.sin(2 * np.pi * xs / 1.3), "sine")


def _run(fe, offsets, x0, x1, method="auto", irregularity=None, vehicles=None):
    v = VehicleParameters()
    return integrate(fe, v, SPEED, DT, x0, x1, vehicles=vehicles or [v] * len(offsets),
                    axle_offsets=offsets, irregularity=irregularity,
                    soil_force_sleepers=np.arange(fe.n_sleepers), method=method)


@pytest.mark.parametrize("foundation", ["clm", "winkler"])
def test_static_start_ballast_carries_every_wheel_load(foundation):
    fe = _track(foundation)
    light = VehicleParameters(m_c=8e3)
    res = _run(fe, [0.0, BOGIE, 9.0], 12.0, 13.0, vehicles=[VehicleParameters(), light, light])
    loads = res.axle_static_loads
    assert loads[1] < loads[0]
    # statics: the rail's ends are free, so the ballast springs carry the wheel loads; the
    # dampers of the moving static bowls add almost nothing to the sum (measured 6e-7)
    assert res.soil_force[0].sum() == pytest.approx(loads.sum(), rel=1e-5)
    assert res.axle_contact_force[0] == pytest.approx(loads, rel=1e-12)
    assert res.contact_force is not None and res.n_axles == 3


def test_compiled_equals_reference_with_three_axles():
    fe = _track()
    runs = [_run(fe, [0.0, BOGIE, 7.0], 13.0, 17.0, method=m, irregularity=_rough(fe))
            for m in ("numpy", "compiled")]
    for name in ("rail_ref", "foundation_ref", "rail_wheel", "z_vehicle", "axle_contact_force",
                 "soil_force"):
        ref, fast = (getattr(r, name) for r in runs)
        # round-off of two orderings of the same operations (measured ~1e-12)
        assert np.abs(fast - ref).max() <= 1e-10 * np.abs(ref).max(), name
    assert runs[0].contact_loss_steps == runs[1].contact_loss_steps


def _linear_track_response(fe, res, d_force):
    """Ballast forces of the track alone driven by moving forces ``d_force`` (steps, axles) [N]
    at the run's wheel positions, from rest: the Newmark average-acceleration recurrence with
    velocities, written here independently of the project's time stepping."""
    M, C, K = (m.tocsc() for m in (fe.M, fe.C, fe.K))
    dt = res.dt
    lu = splu((K + (2 / dt) * C + (4 / dt**2) * M).tocsc())
    n = fe.n_dof
    u, v, a = np.zeros(n), np.zeros(n), np.zeros(n)
    top = fe.sleeper_dof
    below = fe.foundation_dof
    e = np.zeros((len(res.t) + 1, fe.n_sleepers))  # ballast compressions; one step past
    for i in range(1, len(res.t)):
        f = np.zeros(n)
        for k, off in enumerate(res.axle_offsets):
            el, xi = fe.locate(res.x_wheel[i] - off)
            f[fe.element_dofs(el)] += d_force[i, k] * hermite(xi, fe.element_length)
        rhs = f + M @ ((4 / dt**2) * u + (4 / dt) * v + a) + C @ ((2 / dt) * u + v)
        u_new = lu.solve(rhs)
        v_new = (2 / dt) * (u_new - u) - v
        a = (4 / dt**2) * (u_new - u) - (4 / dt) * v - a
        u, v = u_new, v_new
        e[i] = u[top] - u[below]
    e[-1] = 2 * e[-2] - e[-3]  # the run's last rate is a backward difference
    rate = np.gradient(np.vstack([np.zeros_like(e[:1]), e]), dt, axis=0)[1:-1]  # from rest
    return fe.track.k_b * e[:-1] + fe.track.d_b * rate


def test_two_axles_are_their_single_axles_plus_what_the_contact_changes():
    fe = _track()
    rough = _rough(fe)
    x0, x1 = 6.0 + BOGIE, 15.0
    two = _run(fe, [0.0, BOGIE], x0, x1, irregularity=rough)
    lead = _run(fe, [0.0], x0, x1, irregularity=rough)
    trail = _run(fe, [0.0], x0 - BOGIE, x1 - BOGIE, irregularity=rough)
    defect = two.soil_force - lead.soil_force - trail.soil_force
    peak = np.abs(two.soil_force).max()
    # the bogie's axles interact through the track: on this rough rail the contact forces
    # change by up to 12 % of the wheel load and the soil forces by 10 % of their peak (measured)
    d_force = two.axle_contact_force - np.column_stack([lead.contact_force, trail.contact_force])
    assert np.abs(d_force).max() > 0.01 * two.static_wheel_load
    assert np.abs(defect).max() > 0.01 * peak
    # ... and that is all of it: the linear track driven by the change of the contact forces
    # gives the defect to the round-off of the two integrations (measured 1e-13 of the peak)
    explained = _linear_track_response(fe, two, d_force)
    assert np.abs(defect - explained).max() <= 1e-9 * peak


def test_axles_far_apart_superpose():
    fe = _track(n_sleepers=80)
    gap = 20.0
    x0, x1 = 6.0 + gap, fe.length - 6.0
    two = _run(fe, [0.0, gap], x0, x1)
    singles = [_run(fe, [0.0], x0 - s, x1 - s).soil_force for s in (0.0, gap)]
    # 20 m apart the track barely carries one wheel's motion to the other (measured 2.5e-4)
    assert np.abs(two.soil_force - sum(singles)).max() <= 2e-3 * np.abs(two.soil_force).max()


def test_soil_force_is_the_ballast_force_of_the_recorded_deflections():
    fe = _track()
    res = _run(fe, [0.0], 10.0, 14.0, irregularity=_rough(fe))
    t, k = fe.track, res.reference_sleeper
    e = res.sleeper_ref - res.foundation_ref  # recorded on their own, before any force
    rate = np.gradient(e, res.dt)
    f = res.soil_force[:, k]
    inner = slice(1, -1)  # the ends use the static state before the start and a backward step
    assert np.abs(f - t.k_b * e - t.d_b * rate)[inner].max() <= 1e-9 * np.abs(f).max()
    # the damping part matters: ~5 % of the force under this 64 Hz excitation
    assert np.abs(t.d_b * rate).max() > 0.01 * np.abs(f).max()


def test_axles_off_the_rail_are_refused():
    fe = _track()
    with pytest.raises(InputError, match="behind the lead axle"):
        _run(fe, [0.0, 9.0], 6.0, 12.0)
    with pytest.raises(InputError, match="one offset per axle"):
        integrate(fe, VehicleParameters(), SPEED, DT, 10.0, 12.0, axle_offsets=[0.0, 1.0])
    with pytest.raises(InputError, match="do not decrease"):
        _run(fe, [0.0, 3.0, 2.0], 10.0, 12.0)

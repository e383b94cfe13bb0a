"""Rail profiles anchored at the run's reference section, not at the track's first sleeper:
runs of the same pass over windows or tracks of other lengths see the same rail there."""

import numpy as np
import pytest

from clmfit.errors import InputError
from clmfit.run.rail_profiles import anchor_m, draw_rails, profile_for_run
from clmfit.run.track_spectra import track_spectrum


def _plan(**options):
    from clmfit.run.run_cases import comparison_cases
    from clmfit.run.runs import plan_runs
    from clmfit.run.settings import RunSettings
    from clmfit.track.parameters import TrackParameters
    from clmfit.track.soil_scaling import TABLE1_MANUAL

    tr = TrackParameters()
    return plan_runs(tr, comparison_cases(TABLE1_MANUAL, ["clm"], [], tr.k_b),
                     RunSettings(**options))


def test_a_shifted_origin_is_the_same_profile_translated():
    """Anchored at 7.3 m, the profile at 7.3 m + u is the profile anchored at 0 at u, to the
    bit on the common samples (the same cosines at the same distances from the origin), so it
    has the spectrum the spectral tests check at origin 0; and it covers the whole rail."""
    sp = track_spectrum("german-low")
    a = draw_rails(sp, 60.0, seed=4, coherence=0.5, band_m=(0.5, 50.0), dx=0.05)
    b = draw_rails(sp, 60.0, seed=4, coherence=0.5, band_m=(0.5, 50.0), dx=0.05, origin_m=7.3)
    assert b.x[0] <= 0.0 < b.x[1] and b.x[-2] < 60.0 <= b.x[-1]
    k = round(7.3 / 0.05)  # b's sample at the origin
    i0 = int(np.argmin(np.abs(b.x - 7.3)))
    n = a.x.size - k - 1
    assert np.array_equal(b.left[i0:i0 + n], a.left[:n])
    assert np.array_equal(b.right[i0:i0 + n], a.right[:n])
    with pytest.raises(InputError, match="origin_m"):
        draw_rails(sp, 60.0, origin_m=float("nan"))


@pytest.mark.parametrize("lengths", [(40.0, 100.0)])
def test_runs_over_windows_of_other_lengths_see_the_same_rail_around_the_receivers(lengths):
    """Two passes of one axle at 300 km/h over fra-5 with seed 3, soil-force windows of 40 m
    and 100 m (tracks of different lengths, the window's middle at other positions from the
    first sleeper): the mean profile, as the run interpolates it, at the same distances from
    the window's middle (±19 m, at points between the samples) agrees to round-off (1e-12 of
    its peak; the samples are the same numbers, only the interpolation's positions round)."""
    plans = [_plan(forces_length_m=L, speed_kmh=300.0) for L in lengths]
    assert plans[0].n_sleepers != plans[1].n_sleepers
    origins = [anchor_m(p, 0.6) for p in plans]
    assert origins[0] != origins[1]
    profiles = [profile_for_run("fra-5", p, 0.6, 3, 1.0) for p in plans]
    u = np.linspace(-19.0, 19.0, 2001) + 0.0013
    z = [prof(o + u) for prof, o in zip(profiles, origins, strict=True)]
    peak = np.abs(z[0]).max()
    assert peak > 1e-4  # millimetres of unevenness
    assert np.max(np.abs(z[1] - z[0])) < 1e-12 * peak
    # anchored at the track's first sleeper, as before, they differed
    first = [draw_rails(track_spectrum("fra-5"), (p.n_sleepers - 1) * 0.6, seed=3).mean
             for p in plans]
    assert not np.allclose(first[0][:100], np.interp(
        np.arange(100) * 0.01 + origins[0] - origins[1], np.arange(first[1].size) * 0.01,
        first[1]))


def test_the_anchor_is_the_window_middle_or_the_reference_sleeper():
    windowed = _plan(forces_length_m=40.0, speed_kmh=300.0)
    w = windowed.force_sleepers
    assert anchor_m(windowed, 0.6) == pytest.approx(0.6 * w[(len(w) - 1) // 2])
    plain = _plan(n_sleepers=31)
    assert anchor_m(plain, 0.6) == pytest.approx(0.6 * 15)


def test_wheels_and_joint_are_placed_at_the_anchor_too():
    """The same two windows' runs with wheel unevenness, a flat and a dipped joint: the wheel's
    surface where it touches the rail at the same distances from the window's middle agrees to
    round-off (its harmonics' phases are those at the anchor, not at the first sleeper), the
    joint sits at the anchor, and the flat meets the rail at the anchor and every
    circumference before it from the window's first sleeper on."""
    from clmfit.run.rail_profiles import run_band
    from clmfit.run.settings import RunSettings
    from clmfit.run.wheel_defects import excitation

    features = {"wheel_unevenness": 2e-5, "wheel_flat": (1e-3, 0.05), "dipped_joint":
                (2e-3, 0.01)}
    out = []
    for length in (40.0, 100.0):
        plan = _plan(forces_length_m=length, speed_kmh=300.0, **features)
        ex = excitation(None, RunSettings(forces_length_m=length, **features), plan, 0.6,
                        run_band(plan))
        out.append((plan, ex, anchor_m(plan, 0.6)))
    u = np.linspace(-15.0, 15.0, 3001) + 0.0013
    w = [ex.wheel_height(0, a + u) for _, ex, a in out]
    peak = np.abs(w[0]).max()
    assert peak > 1e-5
    assert np.max(np.abs(w[1] - w[0])) < 1e-9 * peak
    for plan, ex, a in out:
        assert ex.joint[2] == a
        first, circ = ex.flat[3], ex.circumference_m
        start = plan.force_sleepers[0] * 0.6
        assert start <= first < start + circ
        assert (a - first) / circ == pytest.approx(round((a - first) / circ), abs=1e-9)

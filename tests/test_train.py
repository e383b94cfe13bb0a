"""The train (its file and the shipped Thalys), the pass layout, and the soil forces of a run.

References: the Thalys's published formation and length (datasets/trains/thalys.json, notes);
statics (m_c from the axle load); the beam on elastic foundation for the static decay; sampled
sine tones for the decimation.
"""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from clmfit.errors import InputError
from clmfit.run.fe import assemble_track
from clmfit.run.pass_window import decay_distance, pass_layout, static_margin
from clmfit.run.run_cases import comparison_cases
from clmfit.run.soil_forces import RAILS, decimate, output_steps, soil_forces
from clmfit.run.train import Train, load_train
from clmfit.run.vehicle import GRAVITY, VehicleParameters
from clmfit.track.parameters import TrackParameters
from clmfit.track.soil_scaling import TABLE1_MANUAL

THALYS = "datasets/trains/thalys.json"


def test_the_shipped_thalys_has_its_published_formation_length_and_mass():
    t = load_train(THALYS)
    assert t.n_axles == 26  # 2 power cars x 4 + 9 Jacobs bogies x 2
    assert abs(t.length_m - 200.19) <= 0.011  # Universalis: 200.19 m
    assert abs(t.total_load_n / GRAVITY / 1e3 - 383.0) < 0.05  # Wikipedia: 383 t
    assert np.all(np.diff(t.offsets_m) > 0) and t.offsets_m[0] == 0
    # power cars 17 t per axle: the paper's own half-bogie (13.4 + 1.6 + 2 t)
    assert t.vehicles[0] == VehicleParameters()
    assert t.cars.count("power car") == 8
    # each axle's static load is its half-bogie's weight
    for v, q in zip(t.vehicles, t.axle_loads_n, strict=True):
        assert GRAVITY * (v.m_c + v.m_b + v.m_w) == pytest.approx(q, rel=1e-12)
    text = str(t)
    assert "26 axles" in text and "no car-body pitch" in text and "\n" not in repr(t)


def test_the_single_train_is_the_papers_half_bogie():
    t = Train.single()
    assert t.n_axles == 1 and t.span_m == 0 and t.vehicles == (VehicleParameters(),)
    assert t.total_load_n == pytest.approx(2 * VehicleParameters().static_wheel_load)


def _write(tmp_path, doc, name="t.json"):
    p = tmp_path / name
    p.write_text(json.dumps(doc))
    return str(p)


CAR = {"name": "car", "length_m": 10.0, "axles_m": [2.0, 8.0], "axle_load_kn": 100.0}


def test_axles_are_placed_car_after_car_and_a_shared_bogie_may_overhang(tmp_path):
    # the second car's first bogie is shared with the first car: centred on their joint
    path = _write(tmp_path, {"name": "two", "vehicles": [
        dict(CAR, axles_m=[2.0]),
        {"length_m": 10.0, "axles_m": [-1.0, 1.0, 9.0], "axle_load_kn": [90.0, 90.0, 80.0]}]})
    t = load_train(path)
    assert t.offsets_m == (0.0, 7.0, 9.0, 17.0) and t.lead_m == 2.0 and t.length_m == 20.0
    assert [q / 1e3 for q in t.axle_loads_n] == [100.0, 90.0, 90.0, 80.0]
    assert t.vehicles[3].m_c == pytest.approx(80e3 / GRAVITY - 1600 - 2000)


@pytest.mark.parametrize("axles", [[1.5, 9.0], [-0.5, 4.0], [6.5, 9.0]])
def test_an_axle_outside_its_car_and_not_on_a_shared_bogie_is_refused(tmp_path, axles):
    # [6.5, 9.0]: two axles, but their middle (7.75 m) is not the joint at 8 m
    path = _write(tmp_path, {"vehicles": [dict(CAR, length_m=8.0, axles_m=axles)]})
    with pytest.raises(InputError, match=r"outside the vehicle \(length_m 8\).*shared"):
        load_train(path)


@pytest.mark.parametrize("load_kn, shown", [(1e5, "100000 kN"), (10.0, "10 kN"),
                                            (401.0, "401 kN")])
def test_an_axle_load_outside_20_to_400_kn_is_refused_with_the_range(tmp_path, load_kn, shown):
    # 1e5 kN is a 10 000 t axle (a load given in kg for kN, say); 400 kN the heaviest
    # heavy-haul axles
    path = _write(tmp_path, {"vehicles": [dict(CAR, axle_load_kn=load_kn)]})
    with pytest.raises(InputError) as e:
        load_train(path)
    assert shown in str(e.value) and "20 to 400 kN" in str(e.value)


def test_axle_loads_at_the_ends_of_the_range_are_taken(tmp_path):
    path = _write(tmp_path, {"vehicles": [dict(CAR, axle_load_kn=[40.0, 400.0])]})
    assert [q / 1e3 for q in load_train(path).axle_loads_n] == [40.0, 400.0]


@pytest.mark.parametrize("doc, words", [
    ({"vehicles": [dict(CAR, axle_load_kn=30.0)]}, ["vehicles[0]: axle 1", "m_b + m_w"]),
    ({"vehicles": [dict(CAR, axles_m=[2.0, 12.0])]}, ["axle 2", "outside the vehicle"]),
    ({"vehicles": [dict(CAR, axles_m=[2.0, 9.0, 11.0])]}, ["axle 3", "outside the train"]),
    ({"vehicles": [dict(CAR, axles_m=[2.0, 9.0, 11.0]), dict(CAR, axles_m=[-1.0, 1.0])]},
     ["vehicles[1]: axle 1", "another axle"]),
    ({"vehicles": [dict(CAR, axle_load_kn=[1.0])]}, ["axle_load_kn", "1 loads for 2 axles"]),
    ({"vehicles": [dict(CAR, wheels=2)]}, ["vehicles[0]", "unknown key(s) wheels"]),
    ({"vehicles": [{"length_m": 3}]}, ["vehicles[0]", "missing key axles_m"]),
    ({"vehicles": []}, ["key vehicles"]),
    ({"vehicles": [CAR], "suspension": {"m_c": 1.0}}, ["suspension", "m_c follows"]),
    ({"vehicles": [dict(CAR, length_m="10")]}, ["vehicles[0].length_m", "'10'"]),
])
def test_a_bad_train_file_gets_one_line_naming_file_and_key(tmp_path, doc, words):
    path = _write(tmp_path, doc)
    with pytest.raises(InputError) as e:
        load_train(path)
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(path)
    for w in words:
        assert w in msg


def test_the_static_decay_of_a_winkler_track_is_that_of_a_beam_on_elastic_foundation():
    # beam on elastic foundation: deflection ~ exp(-beta x)(cos + sin), k the series pad and
    # ballast stiffness per length; it falls below 1e-4 of its peak between
    # (ln 1e4 - pi)/beta (an oscillation's zero) and ln(sqrt2 1e4)/beta (the envelope)
    tr = TrackParameters()
    k = tr.k_p * tr.k_b / (tr.k_p + tr.k_b) / tr.spacing
    beta = (k / (4 * tr.EI)) ** 0.25
    d = decay_distance(assemble_track(tr, "winkler", None, 201, 4)) - tr.spacing
    assert (math.log(1e4) - math.pi) / beta <= d <= math.log(math.sqrt(2) * 1e4) / beta
    assert decay_distance(assemble_track(tr, "winkler", None, 11, 4)) is None  # too short


def test_beyond_the_margin_the_clm_static_force_is_below_1e_4_of_its_peak_on_a_longer_track():
    from clmfit.run.pass_window import ballast_forces

    tr = TrackParameters()
    cases = comparison_cases(TABLE1_MANUAL, ["clm"], [], tr.k_b)
    m = static_margin(tr, cases, 4, 2000)
    fe = assemble_track(tr, "clm", TABLE1_MANUAL, 601, 2)  # independent: 3x longer, 2 el/bay
    x = fe.x_sleepers
    F = np.abs(ballast_forces(fe, fe.static_responses([x[300]], 1.0)[0]))
    assert F[np.abs(x - x[300]) >= m].max() < 1e-4 * F.max()
    assert F[np.abs(x - x[300]) >= m - 2 * tr.spacing].max() >= 1e-4 * F.max()  # tight


def test_the_pass_layout_covers_the_whole_pass_and_refuses_a_short_track():
    s, c, span, m, w = 0.6, 6.0, 195.03, 8.4, 120.0
    lay = pass_layout(s, c, span, m, w)
    x0, x1 = lay.window[0] * s, lay.window[-1] * s
    assert lay.x_start - span == pytest.approx(c)  # last axle `clearance` from the left end
    assert lay.x_start <= x0 - m  # the lead axle has not reached the window by m
    assert lay.x_end - span >= x1 + m  # the last axle has left it by m
    assert x1 - x0 >= w and lay.x_end == pytest.approx((lay.n_sleepers - 1) * s - c)
    with pytest.raises(InputError, match=f"expected at least {lay.needed} sleepers"):
        pass_layout(s, c, span, m, w, lay.needed - 1)


def _tone(f, dt, n, phase=0.3):
    return np.sin(2 * np.pi * f * np.arange(n) * dt + phase)


@pytest.mark.parametrize("q", [2, 10])
def test_decimation_keeps_a_100_hz_tone_and_suppresses_one_above_the_output_nyquist(q):
    dt = 1e-3 / q
    n = 2000 * q
    mid = slice(500, 1500)  # away from the record's ends (the filter's zero padding)
    y = decimate(_tone(100.0, dt, n), q)
    ref = _tone(100.0, 1e-3, 2000)
    assert y.shape == (2000,)
    assert np.abs(y[mid] - ref[mid]).max() < 1e-3  # amplitude and phase (zero phase)
    assert np.abs(decimate(_tone(650.0, dt, n), q)[mid]).max() < 1e-3  # above 500 Hz
    const = decimate(np.full(n, 3.0), q)
    assert np.allclose(const[mid], 3.0, rtol=1e-9)  # the static force passes exactly


def test_soil_forces_double_the_one_rail_force_on_the_tracks_grid():
    fe = assemble_track(TrackParameters(), "clm", TABLE1_MANUAL, 30, 2)
    dt, n = 2.5e-4, 4001
    t = np.arange(n) * dt
    one = np.outer(np.ones(n), np.arange(5, 9) * 100.0) + 50 * _tone(40.0, dt, n)[:, None]
    res = SimpleNamespace(soil_force=one, soil_force_sleepers=np.arange(5, 9), t=t, dt=dt,
                          speed=80.0, foundation="clm", x_wheel=10.0 + 80 * t)
    f = soil_forces(res, fe, 1e-3, "two cars")
    assert f.F_N.shape == (1001, 4) and f.dt_s == pytest.approx(1e-3)
    assert f.x0_m == pytest.approx(5 * 0.6) and f.spacing_m == 0.6
    mid = slice(200, 800)
    assert np.allclose(f.F_N[mid], RAILS * one[::4][mid], rtol=0, atol=1e-3 * 50)
    assert "lead axle at x = 10 m" in f.origin and f.metadata["train"] == "two cars"
    assert "both rails" in f.metadata["force"]
    with pytest.raises(InputError, match="whole multiple"):
        output_steps(dt, 1.1e-3)
    with pytest.raises(InputError, match="not contiguous"):
        soil_forces(SimpleNamespace(**{**res.__dict__, "soil_force_sleepers": [1, 3, 4, 5]}),
                    fe)


def _plan(**options):
    from clmfit.run.runs import plan_runs

    tr = TrackParameters()
    return plan_runs(tr, comparison_cases(TABLE1_MANUAL, ["clm"], [], tr.k_b), **options)


def test_a_thalys_plan_sizes_the_track_for_the_pass_and_shrinks_dt_to_the_output_step():
    thalys = load_train(THALYS)
    plan = _plan(train=thalys, forces_length_m=120.0)
    assert plan.n_sleepers == 901 and len(plan.force_sleepers) == 201
    assert plan.x_start - thalys.span_m == pytest.approx(6.0)  # last axle 6 m from the end
    assert plan.dt == pytest.approx(1e-4)
    odd = _plan(train=thalys, forces_length_m=120.0, dt=0.7e-4)
    q = round(1e-3 / odd.dt)
    assert q == 15 and q * odd.dt == pytest.approx(1e-3, rel=1e-12)
    assert "shrunk to 15 steps" in odd.dt_how
    assert _plan().n_sleepers == 100 and _plan().force_sleepers == ()  # the old default


def test_a_pass_whose_recorded_forces_exceed_the_memory_limit_is_refused_with_its_cost():
    with pytest.raises(InputError, match=r"GiB of memory; expected at most 2 GiB.*forces_length_m"):
        _plan(speed_kmh=30.0, forces_length_m=1000.0)


def test_the_edge_taper_fades_the_window_ends_and_keeps_its_middle():
    from clmfit.run.soil_forces import edge_taper

    w = edge_taper(121, 0.5, 15.0)  # 60 m window, 15 m fades
    x = 0.5 * np.arange(121)
    assert w[0] == 0 and w[-1] == 0 and np.all(w[(x >= 15) & (x <= 45)] == 1)
    assert w[np.argmin(np.abs(x - 7.5))] == pytest.approx(0.5)  # Hann: half way at half the fade
    assert np.allclose(w, w[::-1]) and np.all(np.diff(w[:31]) >= 0)
    assert np.all(edge_taper(5, 0.6, 0.0) == 1)

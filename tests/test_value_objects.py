"""The value objects of the public API check their own fields on construction, with the checks
(and the words) the file readers use: no NaN, no zero stiffness, no frequency out of range
gets in, and so none comes out as a NaN result with RuntimeWarnings."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

import clmfit
from clmfit.errors import InputError
from clmfit.run.vehicle import load_vehicle
from clmfit.track.parameters import load_track

TABLE1 = {"m_f": 1.8e4, "k_f": 3.6e7, "d_f": 6.7e5, "k_c": 1.2e7, "d_c": -4.0e4}


def _refused(build, field, match):
    with pytest.raises(InputError, match=match) as e:
        build()
    assert e.value.field == field, e.value
    assert "\n" not in str(e.value)


@pytest.mark.parametrize(("cls", "kw", "field", "match"), [
    (clmfit.TrackParameters, {"m_s": math.nan}, "m_s", "= nan, expected a positive"),
    (clmfit.TrackParameters, {"I_r": 0}, "I_r", "= 0.0, expected a positive"),
    (clmfit.TrackParameters, {"k_b": -6e7}, "k_b", "expected a positive"),
    (clmfit.TrackParameters, {"d_p": math.inf}, "d_p", "expected a number >= 0"),
    (clmfit.TrackParameters, {"m_s": "145"}, "m_s", "expected a number"),
    (clmfit.TrackParameters, {"rail_model": "beam"}, "rail_model", "expected one of"),
    (clmfit.VehicleParameters, {"m_w": -1.0}, "m_w", "= -1.0, expected a positive"),
    (clmfit.VehicleParameters, {"k_1": math.nan}, "k_1", "expected a positive"),
    (clmfit.VehicleParameters, {"d_1": None}, "d_1", "expected a number"),
])
def test_track_and_vehicle_refuse_a_bad_field(cls, kw, field, match):
    _refused(lambda: cls(**kw), field, f"^{cls.__name__}: {field}.*{match}")


def test_clm_parameters_refuse_what_is_not_a_finite_number():
    _refused(lambda: clmfit.CLMParameters(**{**TABLE1, "m_f": math.nan}), "m_f",
             "CLMParameters: m_f = nan, expected a finite number")
    _refused(lambda: clmfit.CLMParameters(**{**TABLE1, "k_c": "1e7"}), "k_c", "a number")
    _refused(lambda: clmfit.CLMParameters(**{**TABLE1, "d_f": True}), "d_f", "a number")
    # any sign stays allowed (check_stable tells), and numpy numbers are numbers
    p = clmfit.CLMParameters(np.float32(1.8e4), np.int64(36_000_000), 6.7e5, -1e6, -4e4)
    assert p.k_f == 3.6e7 and p.k_c == -1e6


def test_a_replaced_field_is_checked_too():
    with pytest.raises(InputError, match="m_s = nan"):
        dataclasses.replace(clmfit.TrackParameters(), m_s=math.nan)


def test_construction_and_file_say_the_same(tmp_path):
    """One check for both: the message differs only in what it starts with (file or class)."""
    track, vehicle = tmp_path / "track.json", tmp_path / "vehicle.json"
    track.write_text(json.dumps({"I_r": 0}))
    with pytest.raises(InputError) as from_file:
        load_track(track)
    with pytest.raises(InputError) as built:
        clmfit.TrackParameters(I_r=0)
    assert str(from_file.value) == f"{track}: " + str(built.value).split(": ", 1)[1]
    v = clmfit.VehicleParameters().as_dict()
    vehicle.write_text(json.dumps({**v, "m_c": -5.0}))
    with pytest.raises(InputError) as from_file:
        load_vehicle(vehicle)
    with pytest.raises(InputError) as built:
        clmfit.VehicleParameters(m_c=-5.0)
    assert str(from_file.value) == f"{vehicle}: " + str(built.value).split(": ", 1)[1]


def _transfer(**kw):
    f, x, y = np.array([1.0, 2.0]), np.array([0.0, 0.6]), np.array([4.0])
    args = {"freq_hz": f, "x_m": x, "y_m": y, "H": np.full((2, 1, 2), 1e-9 + 1e-10j),
            "spacing_m": 0.6, "rayleigh_speed_ms": 180.0}
    return clmfit.TransferFunctions(**{**args, **kw})


def test_transfer_functions_refuse_nan_out_of_range_and_wrong_shapes():
    assert _transfer().H.shape == (2, 1, 2)
    _refused(lambda: _transfer(H=np.full((2, 1, 2), np.nan + 0j)), "H", "H holds nan")
    _refused(lambda: _transfer(freq_hz=np.array([1.0, 1e9])), "freq_hz", "1e\\+09")
    _refused(lambda: _transfer(H=np.ones((2, 2))), "H", "expected \\(frequencies")
    _refused(lambda: _transfer(spacing_m=math.nan), "spacing_m", "expected a positive")
    _refused(lambda: _transfer(freq_hz=None), "freq_hz", "expected an array of real numbers")


def _forces(**kw):
    t = np.arange(0, 1, 0.01)
    args = {"t_s": t, "x0_m": 0.0, "spacing_m": 0.6, "F_N": np.ones((t.size, 3))}
    return clmfit.SoilForces(**{**args, **kw})


def test_soil_forces_refuse_nan_huge_and_wrong_shapes():
    assert _forces().F_N.shape == (100, 3)
    nan = np.ones((100, 3))
    nan[5, 1] = np.nan
    with pytest.raises(InputError, match="SoilForces: a force is not finite"):
        _forces(F_N=nan)
    _refused(lambda: _forces(F_N=np.full((100, 3), 1e12)), "F_N", "expected at most 1e\\+09 N")
    _refused(lambda: _forces(F_N=np.ones(100)), "F_N", "expected \\(times, foundations\\)")
    _refused(lambda: _forces(spacing_m="0.6"), "spacing_m", "expected a number")


def test_foundation_refuses_a_dict_or_a_wrong_kind():
    p = clmfit.CLMParameters(**TABLE1)
    assert clmfit.Foundation("clm", parameters=p).parameters is p
    _refused(lambda: clmfit.Foundation("clm", parameters=TABLE1), "parameters",
             "parameters = a dict: expected a CLMParameters")
    _refused(lambda: clmfit.Foundation(3), "kind", "expected one of")
    _refused(lambda: clmfit.Foundation("halfspace", spectra="s.csv"), "spectra",
             "expected a Spectra")


@pytest.mark.parametrize(("freq", "match"), [
    ([1e9], "1e\\+09 Hz, expected finite frequencies > 0 and at most 10000 Hz"),
    ([[1.0, 2.0], [3.0, 4.0]], "expected a non-empty 1-D array"),
    ([1.0, math.nan], "nan Hz"),
    ([], "expected a non-empty 1-D array"),
])
def test_track_receptance_refuses_frequencies_out_of_range(freq, match):
    """freq_hz = [1e9] returned NaN receptances with RuntimeWarnings."""
    track, winkler = clmfit.TrackParameters(), clmfit.Foundation("winkler")
    _refused(lambda: clmfit.track_receptance(track, winkler, freq), "freq_hz", match)


def test_soil_spectra_refuse_frequencies_out_of_range():
    profile = clmfit.SoilProfile.homogeneous(E=160e6, rho=1600, nu=0.3, beta=4e-4)
    _refused(lambda: clmfit.soil_spectra(profile, freq_hz=[10.0, 1e9]), "freq_hz",
             "1e\\+09 Hz, expected finite frequencies >= 0.001 and at most 100000 Hz")
    _refused(lambda: clmfit.soil_spectra(profile, freq_hz=[[10.0]]), "freq_hz", "1-D")

"""The public functions of ``clmfit`` refuse an argument of the wrong type with one
:class:`~clmfit.errors.InputError` naming the Python parameter (not a command-line option),
never an AttributeError, IndexError or TypeError from deep inside; a path where a file's
object is meant is read, and numpy numbers count as numbers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import clmfit

DATA = Path(__file__).resolve().parent.parent / "datasets"
CHAIN = DATA / "clm_chain_table1.csv"
TABLE1 = {"m_f": 1.8e4, "k_f": 3.6e7, "d_f": 6.7e5, "k_c": 1.2e7, "d_c": -4.0e4}


def _clm():
    return clmfit.CLMParameters(**TABLE1)


def _track():
    return clmfit.TrackParameters()


def _winkler():
    return clmfit.Foundation("winkler")


def _profile():
    return clmfit.SoilProfile.homogeneous(E=160e6, rho=1600, nu=0.3, beta=4e-4)


def _forces():
    t = np.arange(0, 1, 0.01)
    return clmfit.SoilForces(t, 0.0, 0.6, np.ones((t.size, 3)))


#: (call, parameter): each call passes one wrong argument, named by ``parameter``.
CASES = {
    "fit_clm-none": (lambda: clmfit.fit_clm(None), "spectra"),
    "fit_clm-dict": (lambda: clmfit.fit_clm({"freq_hz": [1, 2]}), "spectra"),
    "fit_clm-fmax-str": (lambda: clmfit.fit_clm(CHAIN, fmax_hz="100"), "fmax_hz"),
    "fit_lysmer-track": (lambda: clmfit.fit_lysmer(_track()), "spectra"),
    "fit_clm_extended-none": (lambda: clmfit.fit_clm_extended(None), "spectra"),
    "fit_clm_extended-float-k": (lambda: clmfit.fit_clm_extended(CHAIN, neighbours=1.5),
                                 "neighbours"),
    "calibration_study-int": (lambda: clmfit.calibration_study(3), "spectra"),
    "track_receptance-dict-track": (
        lambda: clmfit.track_receptance({"m_s": 145}, _winkler(), [1, 2]), "track"),
    "track_receptance-none-foundation": (
        lambda: clmfit.track_receptance(_track(), None, [1, 2]), "foundation"),
    "track_receptance-str-foundation": (
        lambda: clmfit.track_receptance(_track(), "winkler", [1, 2]), "foundation"),
    "track_receptance-2d": (
        lambda: clmfit.track_receptance(_track(), _winkler(), np.ones((2, 2))), "freq_hz"),
    "track_receptance-float-transfer": (
        lambda: clmfit.track_receptance(_track(), _winkler(), [1, 2], n_transfer=2.5),
        "n_transfer"),
    "track_receptance-bool-theta": (
        lambda: clmfit.track_receptance(_track(), _winkler(), [1, 2], n_theta=True), "n_theta"),
    "receptance_study-none-track": (
        lambda: clmfit.receptance_study(None, {"winkler": _winkler()}, [1, 2]), "track"),
    "receptance_study-dict": (
        lambda: clmfit.receptance_study(_track(), {"w": _winkler()}, [1, 2]), "foundations"),
    "receptance_study-3d": (
        lambda: clmfit.receptance_study(_track(), [_winkler()], np.ones((1, 2, 2))),
        "freq_hz"),
    "simulate-bool-speed": (lambda: clmfit.simulate(_clm(), speed_kmh=True), "speed_kmh"),
    "simulate-str-speed": (lambda: clmfit.simulate(_clm(), speed_kmh="300"), "speed_kmh"),
    "simulate-float-sleepers": (lambda: clmfit.simulate(_clm(), n_sleepers=60.5),
                                "n_sleepers"),
    "simulate-negative-speed": (lambda: clmfit.simulate(_clm(), speed_kmh=-3), "speed_kmh"),
    "simulate-numpy-bool-speed": (lambda: clmfit.simulate(speed_kmh=np.True_), "speed_kmh"),
    "simulate-few-sleepers": (lambda: clmfit.simulate(_clm(), n_sleepers=np.int64(2)),
                              "n_sleepers"),
    "simulate-zero-forces-dt": (lambda: clmfit.simulate(_clm(), forces_length_m=20,
                                                        forces_dt=0.0), "forces_dt"),
    "simulate-none-foundations": (lambda: clmfit.simulate(foundations=None), "foundations"),
    "simulate-dict-parameters": (lambda: clmfit.simulate(TABLE1), "parameters"),
    "simulate-dict-track": (lambda: clmfit.simulate(_clm(), track={"m_s": 145}), "track"),
    "simulate-dict-vehicle": (lambda: clmfit.simulate(_clm(), vehicle={}), "vehicle"),
    "simulate-int-train": (lambda: clmfit.simulate(_clm(), train=3), "train"),
    "soil_spectra-none": (lambda: clmfit.soil_spectra(None), "profile"),
    "soil_spectra-dict": (lambda: clmfit.soil_spectra({"E": 160e6}), "profile"),
    "soil_spectra-geometry": (lambda: clmfit.soil_spectra(_profile(), geometry=0.6),
                              "geometry"),
    "transfer_functions-none": (lambda: clmfit.transfer_functions(None, [4.0]), "profile"),
    "transfer_functions-2d": (
        lambda: clmfit.transfer_functions(_profile(), [4.0], freq_hz=[[1.0, 2.0]]), "freq_hz"),
    "ground_vibration-none-forces": (
        lambda: clmfit.ground_vibration(None, None), "forces"),
    "ground_vibration-none-transfer": (
        lambda: clmfit.ground_vibration(_forces(), None), "transfer"),
    "soil_forces-none": (lambda: clmfit.soil_forces(None, None), "result"),
    "save_calibration-dict": (lambda: clmfit.save_calibration(TABLE1, "x.json"), "result"),
    "load_spectra-none": (lambda: clmfit.load_spectra(None), "path"),
    "load_calibration-int": (lambda: clmfit.load_calibration(3), "path"),
    "load_transfer-none": (lambda: clmfit.load_transfer(None), "path"),
    "load_forces-none": (lambda: clmfit.load_forces(None), "path"),
    "load_train-list": (lambda: clmfit.load_train([1]), "path"),
    "load_vibration_summary-none": (lambda: clmfit.load_vibration_summary(None), "path"),
    "load_extended_calibration-none": (lambda: clmfit.load_extended_calibration(None), "path"),
    "predict-bool": (lambda: clmfit.predict(E=True, rho=1600, nu=0.3, beta=4e-4), "E"),
    "build_report-none": (lambda: clmfit.build_report(None), "results"),
    "write_report-none": (lambda: clmfit.write_report(None, "r"), "doc"),
    "report_study-dict-track": (lambda: clmfit.report_study({"m_s": 1}), "track"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_wrong_argument_is_an_input_error_naming_the_parameter(case, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    call, parameter = CASES[case]
    with pytest.raises(clmfit.InputError) as e:
        call()
    text = str(e.value)
    assert parameter in text, text
    assert "--" not in text, text
    assert "\n" not in text


def test_a_path_is_read_where_a_file_is_meant_and_numpy_numbers_are_numbers(tmp_path):
    r = clmfit.fit_clm(str(CHAIN), fmax_hz=np.float32(100))
    assert r.parameters.k_f == pytest.approx(clmfit.fit_clm(clmfit.load_spectra(CHAIN))
                                             .parameters.k_f, rel=1e-12)
    rec = clmfit.track_receptance(_track(), _winkler(), np.array([10.0, 20.0]),
                                  n_transfer=np.int64(2))
    assert rec.j.tolist() == [-2, -1, 0, 1, 2]
    track = tmp_path / "track.json"
    track.write_text('{"m_s": 150.0}')
    from_file = clmfit.track_receptance(str(track), _winkler(), [10.0], n_transfer=0)
    built = clmfit.track_receptance(clmfit.TrackParameters(m_s=150.0), _winkler(), [10.0],
                                    n_transfer=0)
    assert from_file.track.m_s == 150.0
    np.testing.assert_allclose(from_file.point["sleeper"], built.point["sleeper"], rtol=1e-12)

"""The scripts of docs/examples/ and the README's Python snippet run, and print the right numbers.

Every script in docs/examples/ (a glob: a new one is run too) runs as its own program
(tests/example_runner.py: in the pytest process, one script after the other) with a
temporary output folder; it must exit 0, warn of nothing and write every file it names
(``wrote PATH``). The numbers it prints are checked against a reference computed here
independently (the values a file was made from, a closed form, or the library called directly),
so an example that goes stale fails.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import TABLE1

import clmfit

ROOT = Path(__file__).resolve().parents[1]
#: The example scripts (``_output.py`` is their shared output-folder helper, not an example).
EXAMPLES = sorted(p for p in (ROOT / "docs" / "examples").glob("*.py")
                  if not p.name.startswith("_"))
#: Wall time of the example run as a program of its own [s] (a guard against a hang only).
TIMEOUT_S = 120
#: CPU time an example may take before the runner stops it [s] (the longest takes 7 s; CPU
#: time, not wall time: a loaded machine stretches the wall time, not the CPU time).
CPU_LIMIT_S = 120
#: Files each example must write (besides any other it names).
WRITES = {
    "calibrate_file": {"clm.json", "fit.png"},
    "soil_to_calibration": {"soil_clm.json"},
    "predict_parameters": set(),
    "track_receptance": {"receptance_clm.csv", "receptance_clm.png"},
    "vehicle_run": {"run.csv", "run.json", "run.png"},
    "report": {"report.html", "report.pdf"},
    "ground_vibration": {"vibration.csv", "vibration.png"},
    "train_vibration": {"forces.csv", "vibration.json", "vibration.png"},
    "rigid_footprint": {"sleeper_flexible.json", "sleeper_rigid.json"},
    "extended_clm": {"extended.json", "extended.png"},
    "extended_run": {"extended_run.json", "extended_run.png"},
    "dispersion": {"dispersion.csv", "dispersion.json", "dispersion.png"},
    "critical_speed": {"critical_speed.csv", "critical_speed.json", "critical_speed.png"},
    "chains_clm": {"chains_daf.png", "chains_stiffness.png"},
    "chains_time": {"chains_run.json", "chains_run.png"},
    "track_length": {"track_length.json"},
    "report_chains": {"report_chains.html", "report_chains.pdf"},
    "assessment": {"pass.csv", "assessment.json", "assessment.png"},
    "whole_vehicles": {"car.json", "car.png"},
    "layered_vibration": {"layered_vibration.json", "layered_vibration.png",
                          "layered_transfer.png"},
    "track_spectra": {"profile.csv", "rails.png"},
    "dynamic_vibration": {"vibration.json", "vibration.quasi-static.json",
                          "vibration.dynamic.json", "contributions.png"},
}
NUMBER = r"[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """name → ((exit code, standard output, standard error), output folder).

    Each script runs as its own program would (``tests/example_runner.py``, in this process,
    one after the other: the imports and the compiled kernels are this process's, loaded once,
    not once a script: a fresh ``__main__``, its own argv, folder, standard output and error,
    the warnings' filters of a fresh interpreter and its exit code), from a folder that is not
    the repository (they find datasets/ from their own path), on this worktree's code. That a
    script runs as a program of its own, from a user's folder, is
    :func:`test_an_example_without_a_folder_writes_into_a_new_temporary_one`'s.
    """
    import example_runner

    folders, triples = {}, []
    for script in EXAMPLES:
        out = tmp_path_factory.mktemp(script.stem) / "out"  # made by the script
        cwd = out.parent / "cwd"
        cwd.mkdir()
        folders[script.stem] = out
        triples.append((script, out, cwd))
    done = example_runner.run_scripts(triples, CPU_LIMIT_S)
    return {name: (result, folders[name]) for name, result in done.items()}


def _values(stdout: str) -> dict:
    """``name = number ...`` lines → {name: the first number} (SI as each script prints it)."""
    return {m[1]: float(m[2]) for m in re.finditer(rf"^(\w[\w ]*?) = ({NUMBER})", stdout, re.M)}


def test_every_example_is_known_and_short():
    assert {p.stem for p in EXAMPLES} >= set(WRITES)
    for p in EXAMPLES:
        assert len(p.read_text(encoding="utf-8").splitlines()) <= 35, p.name


@pytest.mark.parametrize("name", [p.stem for p in EXAMPLES])
def test_example_runs_and_writes_what_it_says(runs, name):
    (code, stdout, stderr), out = runs[name]
    assert code == 0, stderr
    assert "Warning" not in stderr and "warning" not in stderr, stderr
    named = {Path(line.removeprefix("wrote ")) for line in stdout.splitlines()
             if line.startswith("wrote ")}
    assert {p.name for p in named} >= WRITES.get(name, set())
    for p in named:
        path = p if p.is_absolute() else out / p
        assert path.parent.resolve() == out.resolve() and path.stat().st_size > 0, p
    if WRITES.get(name):
        assert f"output folder: {out}" in stdout.splitlines()
    assert list((out.parent / "cwd").iterdir()) == []  # nothing in the folder it ran from


def test_an_example_without_a_folder_writes_into_a_new_temporary_one(tmp_path):
    """Run from a user's folder with no argument, an example leaves that folder alone."""
    (tmp_path / "clm.json").write_text("a user's own file")
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg",
           "TMPDIR": str(tmp_path / "tmp")}
    (tmp_path / "tmp").mkdir()
    done = subprocess.run([sys.executable, str(ROOT / "docs/examples/calibrate_file.py")],
                          cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=TIMEOUT_S)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "clm.json").read_text() == "a user's own file"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["clm.json", "tmp"]
    out = Path(done.stdout.splitlines()[0].removeprefix("output folder: "))
    assert out.parent == tmp_path / "tmp" and out.name.startswith("clmfit-example-")
    assert {p.name for p in out.iterdir()} == {"clm.json", "fit.png"}


def test_calibrate_file_gives_back_table1(runs):
    """The file holds the exact spectra of a chain with the paper's Table 1 values."""
    stdout = runs["calibrate_file"][0][1]
    values = _values(stdout)
    for name, ref in TABLE1.as_dict().items():
        assert values[name] == pytest.approx(ref, rel=1e-3), name
    assert "reloaded the same parameters: True" in stdout


def test_soil_to_calibration_agrees_with_the_shipped_file(runs):
    """k_f of the 3 Hz grid against the calibration of datasets/table1_soil.csv (1 Hz grid).

    The same solver on the same soil gives the same spectra at the 34 shared frequencies
    (1, 4, …, 100 Hz), so the two fits differ only in the rows the least squares sees: a fit on
    a subset of the rows of a linear least-squares problem differs from the fit on all of them
    by an amount of variance var(subset) − var(all) = σ²_all (100/34 − 1) (linearised, rows of
    equal variance). The tolerance is twice that standard deviation, from the standard error of
    the file's own fit (0.49 MN/m): 1.4 MN/m (3.4 %); the difference is 0.44 MN/m.
    """
    values = _values(runs["soil_to_calibration"][0][1])
    ref = clmfit.fit_clm(clmfit.load_spectra(ROOT / "datasets" / "table1_soil.csv"))
    tol = 2 * ref.stderr["k_f"] * np.sqrt(100 / 34 - 1)
    assert tol < 0.04 * ref.parameters.k_f  # a tolerance that still means something
    assert abs(values["k_f"] - ref.parameters.k_f) < tol


def test_predict_parameters_is_not_stale(runs):
    """The network values are clmfit.predict's; the differences those from the calibration."""
    stdout = runs["predict_parameters"][0][1]
    network = clmfit.predict(E=160e6, rho=1600, nu=0.3, beta=4e-4)
    fitted = clmfit.fit_clm(clmfit.load_spectra(ROOT / "datasets" / "table1_soil.csv"))
    rows = {m[1]: m for m in re.finditer(
        rf"^(\w+) = ({NUMBER}), ({NUMBER}), (?:({NUMBER}) %|-)$", stdout, re.M)}
    assert set(rows) == set(network.as_dict())
    for name, row in rows.items():
        net, cal = network.as_dict()[name], getattr(fitted.parameters, name)
        assert float(row[2]) == pytest.approx(net, rel=1e-7, abs=1e-9)
        assert float(row[3]) == pytest.approx(cal, rel=1e-7, abs=1e-9)
        if cal:
            assert float(row[4]) == pytest.approx(100 * (net - cal) / abs(cal), abs=1e-3)
        else:
            assert row[4] is None


def test_track_receptance_static_limit_and_library_values(runs):
    """Winkler at 1 Hz against the static beam on the two-layer support (docs/design.md):
    α(0) = 1/(8 EI β³), β = (s/4EI)^{1/4}, s = (k_p k_b/(k_p + k_b))/L; within 2 % (the
    sleepers are discrete; 1 Hz is quasi-static). CLM and half-space as the library gives."""
    stdout = runs["track_receptance"][0][1]
    rows = {float(m[1]): [float(m[k]) for k in (2, 3, 4, 5)] for m in re.finditer(
        rf"^({NUMBER}) Hz: ({NUMBER}), ({NUMBER}), ({NUMBER}); ({NUMBER}) %$", stdout, re.M)}
    assert sorted(rows) == [1.0, 10.0, 50.0, 100.0]
    track = clmfit.TrackParameters()
    s = track.k_p * track.k_b / (track.k_p + track.k_b) / track.spacing
    beta = (s / (4 * track.EI)) ** 0.25
    assert rows[1.0][0] == pytest.approx(1 / (8 * track.EI * beta**3), rel=0.02)

    spectra = clmfit.load_spectra(ROOT / "datasets" / "table1_soil.csv")
    clm = clmfit.fit_clm(spectra).parameters
    freq = sorted(rows)
    a_clm = abs(clmfit.track_receptance(track, clmfit.Foundation("clm", parameters=clm),
                                        freq).point["sleeper"])
    a_hs = abs(clmfit.track_receptance(track, clmfit.Foundation("halfspace", spectra=spectra),
                                       freq).point["sleeper"])
    for k, f in enumerate(freq):
        assert rows[f][1] == pytest.approx(a_clm[k], rel=1e-5)
        assert rows[f][2] == pytest.approx(a_hs[k], rel=1e-5)
        assert rows[f][3] == pytest.approx(100 * (a_clm[k] / a_hs[k] - 1), abs=0.006)


def test_vehicle_run_peak_and_static_deflection(runs):
    """The printed peak is the JSON's; the static deflection (wheel over the reference sleeper)
    is the infinite track's quasi-static receptance under a sleeper times the wheel load.

    At 0.01 Hz the inertia and damping terms are < 1e-6 of the stiffness; the finite track
    (the reference sleeper 8.4 m or more from the rail ends, many decay lengths of the rail and
    the chain) leaves well under 0.2 %. A wheel between sleepers deflects more (the midspan
    receptance), so the static value also lies at the lower end of the band the two bound.
    """
    (_, stdout, _), out = runs["vehicle_run"]
    values = _values(stdout)
    summary = json.loads((out / "run.json").read_text(encoding="utf-8"))
    assert values["max rail deflection"] == pytest.approx(
        summary["max_rail_deflection_down_m"], rel=1e-7)
    assert values["static deflection"] == pytest.approx(
        summary["static_rail_deflection_down_m"], rel=1e-7)

    from clmfit.track.soil_scaling import TABLE1_MANUAL

    load = clmfit.VehicleParameters().static_wheel_load
    rec = clmfit.track_receptance(clmfit.TrackParameters(),
                                  clmfit.Foundation("clm", parameters=TABLE1_MANUAL), [0.01])
    lo, hi = (load * abs(rec.point[p][0]) for p in ("sleeper", "midspan"))
    assert values["static deflection"] == pytest.approx(lo, rel=2e-3)
    assert lo * (1 - 2e-3) < values["static deflection"] < hi
    assert values["max rail deflection"] > values["static deflection"]


def test_track_spectra_rms_filter_and_run(runs):
    """The printed RMS against scipy's quadrature of the spectra as the module's text writes
    them (FRA: k A_v Ω_c²/(Ω²(Ω²+Ω_c²)), k = 0.25, A_v = 0.2095 cm² rad/m, Ω_c = 0.8245 rad/m;
    ISO 3095: r² = (1 µm · 10^(L/20))² per band, summed); the filter against a numerical
    average of cos over the semi-elliptic patch; the run states its spectrum and coherence."""
    from scipy.integrate import quad

    from clmfit.run.track_spectra import ISO3095_DB

    (_, stdout, _), out = runs["track_spectra"]
    values = _values(stdout)
    kav, wc = 0.25 * 0.2095e-4, 0.8245
    ms = quad(lambda w: kav * wc**2 / (w**2 * (w**2 + wc**2)), 2 * np.pi / 50, 2 * np.pi)[0]
    assert values["fra5 rms from 1 to 50 m"] == pytest.approx(ms**0.5, rel=1e-5)
    iso = sum((1e-6 * 10 ** (level / 20)) ** 2 for level in ISO3095_DB)
    assert values["iso3095 rms over its bands"] == pytest.approx(iso**0.5, rel=1e-5)
    ka = 628.3185 * 0.006
    patch = quad(lambda u: np.sqrt(1 - u * u) * np.cos(ka * u), -1, 1)[0] / (np.pi / 2)
    assert values["contact filter at 1 cm on a 6 mm patch"] == pytest.approx(patch, abs=1e-6)
    assert "rail: fra-5 (coefficients not confirmed), seed 0, both rails with coherence 0.5" \
        in stdout
    assert values["contact force ratio"] > 1.0
    profile = np.loadtxt(out / "profile.csv", delimiter=",", comments="#", skiprows=2)
    assert profile.shape[1] == 2 and abs(profile[:, 1]).max() < 0.05


def test_dynamic_vibration_parts_are_the_smooth_pass_and_the_rest(runs):
    """The written quasi-static part is an independent smooth-rail chain's (simulate with
    irregularity="smooth" → ground_vibration here, PPV to 1e-9); the total's PPV at most the
    sum of the parts'; the default pass names german-low."""
    (_, stdout, _), out = runs["dynamic_vibration"]
    values = _values(stdout)
    assert "rail: german-low (coefficients not confirmed), seed 0" in stdout
    train = clmfit.load_train(ROOT / "datasets/trains/two_cars.json")
    smooth = clmfit.simulate(train=train, speed_kmh=300, forces_length_m=64.0,
                             elements_per_bay=2, irregularity="smooth")
    soil = clmfit.SoilProfile.homogeneous(E=160e6, rho=1600, nu=0.3, beta=4e-4)
    transfer = clmfit.transfer_functions(soil, [8.0, 16.0], 40.0, freq_hz=np.arange(1.0, 81.0))
    ref = clmfit.ground_vibration(smooth.soil_forces(), transfer).summary()
    qs = clmfit.load_vibration_summary(out / "vibration.quasi-static.json")
    assert qs.ppv_mms == pytest.approx(ref.ppv_mms, rel=1e-9)
    assert values["quasi static ppv at 16 m"] == pytest.approx(ref.ppv_mms[1], rel=1e-5)
    assert values["total ppv at 16 m"] <= values["quasi static ppv at 16 m"] + values[
        "dynamic ppv at 16 m"]


def test_report_holds_the_calibration(runs):
    """The HTML holds k_f [MN/m] of the calibration of the soil file, as the library fits it."""
    (_, stdout, _), out = runs["report"]
    html = (out / "report.html").read_text(encoding="utf-8")
    ref = clmfit.fit_clm(clmfit.load_spectra(ROOT / "datasets" / "table1_soil.csv"))
    assert f"{ref.parameters.k_f / 1e6:.5g}" in html
    assert _values(stdout)["k_f"] == pytest.approx(ref.parameters.k_f, rel=1e-7)
    assert (out / "report.pdf").read_bytes().startswith(b"%PDF")


def _passing_load_vibration(transfer, time_weighting="slow"):
    """The field at (30, 8) and (30, 16) m of the examples' 100 kN load at 300 km/h along 60 m
    of track (faded in and out over 15 m), as the examples build it, its band levels with the
    time weighting given."""
    x, t = transfer.spacing_m * np.arange(101), np.arange(0.0, 2.0, 0.005)
    load = 300 / 3.6 * t - 10.0
    ramp = 0.5 - 0.5 * np.cos(np.pi * np.clip(np.minimum(load, 60.0 - load) / 15.0, 0.0, 1.0))
    share = np.exp(-(((x[None, :] - load[:, None]) / transfer.spacing_m) ** 2)) / np.sqrt(np.pi)
    forces = clmfit.SoilForces(t, 0.0, transfer.spacing_m, 100e3 * ramp[:, None] * share)
    return clmfit.ground_vibration(forces, transfer, [(30.0, 8.0), (30.0, 16.0)],
                                   time_weighting=time_weighting)


def test_ground_vibration_is_not_stale_and_decays(runs):
    """The printed PPVs are those of the library for the same soil and load (the harmonic,
    pulse and half-space checks of the response itself are in test_vibration/test_transfer),
    and the farther receiver moves less."""
    import numpy as np

    (_, stdout, _), _ = runs["ground_vibration"]
    ppv = {float(m[1]): float(m[2]) for m in re.finditer(rf"^ppv at ({NUMBER}) m = ({NUMBER})",
                                                        stdout, re.M)}
    soil = clmfit.SoilProfile.homogeneous(E=160e6, rho=1600, nu=0.3, beta=4e-4)
    transfer = clmfit.transfer_functions(soil, [8.0, 16.0], x_max_m=40.0,
                                         freq_hz=np.arange(1.0, 51.0))
    ref = _passing_load_vibration(transfer)
    assert ppv == pytest.approx({8.0: ref.ppv_mms[0], 16.0: ref.ppv_mms[1]}, rel=1e-5)
    assert 0 < ppv[16.0] < ppv[8.0]
    # the step that holds a load 34 m away: its body waves lead by 34 (1/c_R - 1/c_P) = 0.09 s,
    # within half of the 1 Hz table's period
    assert "transfer step: df = 1 Hz holds the body waves of foundations up to 180 m away" \
        in stdout and "the farthest is 34 m: resolved" in stdout
    # PPV in 1-80 Hz and broadband, against the velocity filtered here: 2nd-order Butterworth
    # high-pass 1 Hz and low-pass 80 Hz, forward from rest (scipy directly), and max |v|
    from scipy import signal

    dt = ref.t_s[1] - ref.t_s[0]
    sos = np.vstack([signal.butter(2, 1.0, "highpass", fs=1 / dt, output="sos"),
                     signal.butter(2, 80.0, "lowpass", fs=1 / dt, output="sos")])
    band = 1e3 * np.max(np.abs(signal.sosfilt(sos, ref.velocity_ms[0])))
    m = re.search(rf"^ppv at 8 m = ({NUMBER}) mm/s in 1-80 Hz, broadband ({NUMBER}) mm/s",
                  stdout, re.M)
    assert float(m[1]) == pytest.approx(band, rel=1e-5)
    assert float(m[2]) == pytest.approx(1e3 * np.max(np.abs(ref.velocity_ms[0])), rel=1e-5)
    # the printed band levels are the library's, slow and fast; the load passes the receiver
    # in well under a second, so a 1 s memory reads less than a 0.125 s one
    fast = _passing_load_vibration(transfer, "fast")
    m = re.search(rf"^L_v ({NUMBER}) Hz: ({NUMBER}), ({NUMBER}) dB", stdout, re.M)
    b = int(np.argmin(np.abs(ref.band_hz - 20.0)))
    assert float(m[1]) == pytest.approx(ref.band_hz[b], rel=1e-3)
    slow_db, fast_db = float(m[2]), float(m[3])
    assert (slow_db, fast_db) == pytest.approx((ref.levels_db[0, b], fast.levels_db[0, b]),
                                               abs=1e-4)
    assert fast_db > slow_db


def test_layered_vibration_is_not_stale_and_lies_between_its_materials(runs):
    """The printed PPVs of the layered soil are the library's for the same soil and load, and
    at both distances they lie between those of the soft layer's material alone (more) and
    of the stiff half-space's alone (less)."""
    from clmfit.soil import read_profile

    (_, stdout, _), _ = runs["layered_vibration"]
    ppv = {(m[1], float(m[2])): float(m[3]) for m in re.finditer(
        rf"^([\w -]+): ppv at ({NUMBER}) m = ({NUMBER})", stdout, re.M)}
    soil = read_profile(ROOT / "datasets" / "soft_over_stiff_layers.csv")
    transfer = clmfit.transfer_functions(soil, [8.0, 16.0], x_max_m=40.0,
                                         freq_hz=np.arange(1.0, 51.0))
    ref = _passing_load_vibration(transfer)
    for k, y in enumerate((8.0, 16.0)):
        assert ppv[("layered", y)] == pytest.approx(ref.ppv_mms[k], rel=1e-5)
        assert ppv[("half-space alone", y)] < ppv[("layered", y)] < ppv[("layer alone", y)]


def test_rigid_footprint_is_stiffer_and_not_stale(runs):
    """The printed compliances and k_f are the library's for the same soil and footprints; the
    rigid sleeper is stiffer than the flexible mean by a few percent: the exact ratio is 1.081
    for a disc and 1.09 for a square (docs/soil.md), measured 1.059 for this long rectangle."""
    import numpy as np

    from clmfit.soil.foundations import FoundationRow

    (_, stdout, _), _ = runs["rigid_footprint"]
    printed = {m[1]: (float(m[2]), float(m[3])) for m in re.finditer(
        rf"^(\w+): \|X_0\| at 2 Hz = ({NUMBER}) m/N, k_f = ({NUMBER}) N/m", stdout, re.M)}
    soil = clmfit.SoilProfile.homogeneous(E=160e6, rho=1600, nu=0.3, beta=4e-4)
    freq = np.arange(2.0, 62.0, 4.0)
    for model in ("flexible", "rigid"):
        row = FoundationRow(patch_x_m=0.25, patch_y_m=2.6, rails=2, foundation=model,
                          footprint="sleeper")
        spectra = clmfit.soil_spectra(soil, geometry=row, freq_hz=freq)
        ref = (abs(spectra.X[0, spectra.n]), clmfit.fit_clm(spectra, 2.0, 58.0).parameters.k_f)
        assert printed[model] == pytest.approx(ref, rel=1e-5)
    ratio = printed["flexible"][0] / printed["rigid"][0]
    assert 1.02 < ratio < 1.12 and printed["rigid"][1] > printed["flexible"][1]


def test_train_vibration_carries_the_trains_weight_and_is_not_stale(runs):
    """Statics: with the train centred on the window, the summed soil forces are its weight on
    both rails (440 kN) but for the dynamic part (measured 0.2 %; 1 % allowed). The printed
    PPVs are those of the library on the forces the script wrote (round-off of the CSV), and
    the farther receiver moves less."""
    import numpy as np

    (_, stdout, _), out = runs["train_vibration"]
    m = re.search(rf"summed soil force ({NUMBER}) kN at t = ({NUMBER}) s \(train ({NUMBER})"
                  r" kN\)", stdout)
    assert float(m[3]) == 440.0 and abs(float(m[1]) / 440.0 - 1) < 0.01
    assert "4 axles, 16 m long" in stdout and "no car-body pitch" in stdout
    ppv = {float(g[1]): float(g[2]) for g in re.finditer(rf"^ppv at ({NUMBER}) m = ({NUMBER})",
                                                         stdout, re.M)}
    soil = clmfit.SoilProfile.homogeneous(E=160e6, rho=1600, nu=0.3, beta=4e-4)
    transfer = clmfit.transfer_functions(soil, [8.0, 16.0], x_max_m=40.0,
                                         freq_hz=np.arange(1.0, 51.0))
    ref = clmfit.ground_vibration(clmfit.load_forces(out / "forces.csv"), transfer)
    assert ppv == pytest.approx({8.0: ref.ppv_mms[0], 16.0: ref.ppv_mms[1]}, rel=1e-5)
    assert 0 < ppv[16.0] < ppv[8.0]
    summary = clmfit.load_vibration_summary(out / "vibration.json")
    assert summary.ppv_mms.tolist() == pytest.approx(ref.ppv_mms.tolist(), rel=1e-5)
def test_extended_clm_follows_the_halfspace_track(runs):
    """The half-space |α| the script prints is the library's on the soil's own X_j (an
    independent computation: no fit involved), and the extended chain's is within the 3 % the
    tolerance allows at any frequency; the size printed is the one the file holds."""
    stdout = runs["extended_clm"][0][1]
    rows = {float(m[1]): (float(m[2]), float(m[3])) for m in re.finditer(
        rf"^({NUMBER}) Hz: ({NUMBER}), ({NUMBER}); {NUMBER} %$", stdout, re.M)}
    spectra = clmfit.load_spectra(ROOT / "datasets" / "layered_soft_over_stiff.csv")
    f = sorted(rows)
    soil = clmfit.track_receptance(clmfit.TrackParameters(),
                                   clmfit.Foundation("halfspace", spectra=spectra), f)
    for k, fk in enumerate(f):
        ext, ref = rows[fk]
        assert ref == pytest.approx(abs(soil.point["sleeper"][k]), rel=1e-6)
        assert abs(ext / ref - 1) <= 0.03
    saved = json.loads((runs["extended_clm"][1] / "extended.json").read_text())
    values = _values(stdout)
    assert values["neighbours"] == saved["fit"]["neighbours"]
    assert values["neighbours"] == len(saved["parameters"]["terms"]) - 1
    assert values["order"] == saved["fit"]["order"]


def test_extended_run_static_deflections_are_the_floquet_ones(runs):
    """Each chain's printed static deflection (the wheel over the reference sleeper) is the
    wheel load times the infinite track's receptance at 0.01 Hz on that chain, fitted here
    again (the fits are deterministic): within 2e-3 for the 23 m finite track (measured 1e-7
    for the extended chain); the printed peaks are the JSON's."""
    (_, stdout, _), out = runs["extended_run"]
    values = _values(stdout)
    saved = json.loads((out / "extended_run.json").read_text(encoding="utf-8"))["cases"]
    spectra = clmfit.load_spectra(ROOT / "datasets" / "table1_soil.csv")
    found = {"clm": clmfit.Foundation("clm", parameters=clmfit.fit_clm(spectra).parameters),
             "clm extended": clmfit.Foundation(
                 "clm-extended", extended=clmfit.fit_clm_extended(spectra).model)}
    load = clmfit.VehicleParameters().static_wheel_load
    for (name, foundation), case in zip(found.items(), saved, strict=True):
        rec = clmfit.track_receptance(clmfit.TrackParameters(), foundation, [0.01],
                                      positions=("sleeper",))
        static = load * abs(rec.point["sleeper"][0])
        assert values[f"{name} static deflection"] == pytest.approx(static, rel=2e-3)
        assert values[f"{name} max rail deflection"] == pytest.approx(
            case["max_rail_deflection_down_m"], rel=1e-7)
    assert "K = " in saved[1]["soil_note"]


def test_dispersion_rayleigh_speed_and_the_top_layers_limit(runs):
    """The half-space's speed against the Rayleigh equation solved here (Viktorov's
    approximation is not enough: the cubic in (c/c_s)^2); the layered soil's slowest
    fundamental phase velocity, at 100 Hz, tends to the top layer's Rayleigh speed."""
    from scipy.optimize import brentq

    stdout = runs["dispersion"][0][1]
    values = _values(stdout)

    def c_r(E, rho, nu):
        a = (1 - 2 * nu) / (2 * (1 - nu))
        x = brentq(lambda x: x**3 - 8 * x**2 + (24 - 16 * a) * x - 16 * (1 - a), 1e-6,
                   1 - 1e-12, xtol=1e-15)
        return np.sqrt(x * E / (2 * (1 + nu)) / rho)

    assert values["rayleigh speed"] == pytest.approx(c_r(20e6, 1800, 0.35), rel=1e-6)
    assert values["min phase velocity"] == pytest.approx(c_r(50e6, 1800, 0.35), rel=1e-3)
    assert "mode 1: from 18 Hz" in stdout and "reloaded the same curves: True" in stdout


def test_whole_vehicles_weigh_their_masses_and_bounce_as_the_closed_form(runs):
    """The ICE car of the example: its weight is g times its file's masses; its body bounce on
    held wheelsets is the lower frequency of the 2-DOF body and in-phase bogies (symmetric
    car: exact); on a smooth rail every contact force stays within 2 % of the static wheel load
    (what is left is the deflection bowl's inertia and the sleeper passing, measured 0.7 %)."""
    (_, stdout, _), out = runs["whole_vehicles"]
    values = _values(stdout)
    doc = json.loads((ROOT / "clmfit" / "data" / "trains" / "ice.json").read_text())
    body, bogie = doc["bodies"]["car"], doc["bogies"]["ice"]
    weight = 9.81 * (body["m_c"] + 2 * (bogie["m_b"] + 2 * bogie["m_w"]))
    assert values["car weight"] == pytest.approx(weight, rel=1e-7)
    import scipy.linalg

    k1, k2 = bogie["k_1"], bogie["k_2"]
    w2 = scipy.linalg.eigvalsh(np.array([[2 * k2, -2 * k2], [-2 * k2, 2 * k2 + 4 * k1]]),
                               np.diag([body["m_c"], 2 * bogie["m_b"]]))
    assert values["body bounce"] == pytest.approx(np.sqrt(w2[0]) / (2 * np.pi), rel=1e-7)
    static = weight / 8
    assert values["max contact force"] == pytest.approx(static, rel=0.02)
    summary = json.loads((out / "car.json").read_text(encoding="utf-8"))
    assert summary["train"]["vehicle_model"]["kind"] == "whole vehicles"
    assert "whole vehicles: 10 car bodies, 13 bogies, 26 wheelsets, articulated" in stdout


def test_readme_python_snippet_runs(tmp_path, monkeypatch):
    """The README's first python block runs as written, in a fresh folder beside datasets/."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    snippet = re.search(r"^```python\n(.*?)^```", text, re.S | re.M)[1]
    (tmp_path / "datasets").symlink_to(ROOT / "datasets")
    monkeypatch.chdir(tmp_path)
    scope = {}
    exec(compile(snippet, "README.md", "exec"), scope)
    assert scope["r2"].parameters == scope["r"].parameters
    assert (tmp_path / "clm.json").is_file()
    assert scope["p"].k_f == pytest.approx(scope["r"].parameters.k_f, rel=0.02)
    assert scope["rec"].freq_hz.tolist() == [1, 10, 50]
    assert scope["df"].freq_hz.tolist() == [1, 10, 50] * 2  # sleeper, midspan
    np.testing.assert_array_equal(scope["df"].receptance_re_m_per_n[:3],
                                  scope["rec"].point["sleeper"].real)
    assert scope["run"].results[0].max_rail_deflection > 0
    assert scope["d"].modes == 3


def test_api_page_lists_every_public_name_and_existing_examples():
    """docs/api.md: one line for every name of ``clmfit.__all__``; every example it links
    exists, and every example is linked."""
    text = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
    listed = set(re.findall(r"`(\w+)", text))
    assert set(clmfit.__all__) <= listed, set(clmfit.__all__) - listed
    linked = set(re.findall(r"\(examples/(\w+)\.py\)", text))
    assert linked == {p.stem for p in EXAMPLES}
    index = (ROOT / "docs" / "examples" / "README.md").read_text(encoding="utf-8")
    assert set(re.findall(r"\((\w+)\.py\)", index)) == {p.stem for p in EXAMPLES}


def test_critical_speed_at_the_rayleigh_speed_where_the_clm_sees_nothing(runs):
    """The half-space's peak just below the Rayleigh speed of the soil (the Rayleigh cubic
    solved here), about twice the quasi-static deflection; the five-parameter CLM's DAF there
    hardly above 1 (the issue's finding); the JSON holds what the script printed."""
    from scipy.optimize import brentq

    stdout, folder = runs["critical_speed"][0][1], runs["critical_speed"][1]
    values = _values(stdout)
    a = (1 - 2 * 0.35) / (2 * (1 - 0.35))
    x = brentq(lambda x: x**3 - 8 * x**2 + (24 - 16 * a) * x - 16 * (1 - a), 1e-6, 1 - 1e-12,
               xtol=1e-15)
    c_r = np.sqrt(x * 20e6 / (2 * 1.35) / 1800)
    assert 0.995 * c_r <= values["critical speed"] <= c_r * (1 + 1e-5)
    assert 1.8 < values["peak daf"] < 2.5
    assert values["clm daf at the critical speed"] < 1.1
    doc = json.loads((folder / "critical_speed.json").read_text())
    assert doc["critical_speed_m_s"] == pytest.approx(values["critical speed"], abs=1e-4)
    assert doc["static_deflection_m"]["halfspace"] == pytest.approx(
        values["static deflection"], rel=1e-6)


def test_the_chains_model_finds_the_critical_speed_its_file_records(runs):
    """The chains model: passive on the script's grid (Im P ≥ 0: a network of non-negative
    dashpots), its critical speed within 5 % of the half-space's (the issue's target), its peak
    DAF the one its file recorded when it was fitted (another speed grid, the same refined
    peak), and the half-space's peak at the Rayleigh speed (the cubic solved here)."""
    from scipy.optimize import brentq

    values = _values(runs["chains_clm"][0][1])
    assert values["min Im P over abs P"] >= 0.0
    a = (1 - 2 * 0.35) / (2 * (1 - 0.35))
    x = brentq(lambda x: x**3 - 8 * x**2 + (24 - 16 * a) * x - 16 * (1 - a), 1e-6, 1 - 1e-12,
               xtol=1e-15)
    c_r = np.sqrt(x * 20e6 / (2 * 1.35) / 1800) * 3.6
    assert 0.995 * c_r <= values["halfspace critical speed"] <= c_r * (1 + 1e-4)
    assert abs(values["chains critical speed"] / values["halfspace critical speed"] - 1) < 0.05
    doc = json.loads((ROOT / "datasets" / "chains_soft.json").read_text())
    recorded = doc["provenance"]["targets"]["peak_daf"]["clm-chains"]
    assert values["chains peak daf"] == pytest.approx(recorded, rel=2e-3)


def test_the_reports_critical_speed_section_draws_the_chains_model(runs):
    """The section's chains model peaks where and as high as its file recorded when it was
    fitted (another speed grid, the same refined peak); the half-space's peak at the Rayleigh
    speed (the cubic solved here); the report says both."""
    from scipy.optimize import brentq

    (_, stdout, _), out = runs["report_chains"]
    values = _values(stdout)
    targets = json.loads((ROOT / "datasets" / "chains_soft.json").read_text())["provenance"][
        "targets"]
    assert values["chains critical speed"] == pytest.approx(
        targets["critical_speed_kmh"]["clm-chains"], rel=2e-3)
    assert values["chains peak daf"] == pytest.approx(targets["peak_daf"]["clm-chains"],
                                                      rel=2e-3)
    a = (1 - 2 * 0.35) / (2 * (1 - 0.35))
    x = brentq(lambda x: x**3 - 8 * x**2 + (24 - 16 * a) * x - 16 * (1 - a), 1e-6, 1 - 1e-12,
               xtol=1e-15)
    c_r = np.sqrt(x * 20e6 / (2 * 1.35) / 1800) * 3.6
    assert 0.995 * c_r <= values["halfspace critical speed"] <= c_r * (1 + 1e-4)
    html = (out / "report_chains.html").read_text(encoding="utf-8")
    assert "internal mass chains" in html and "clm-chains" in html
    assert f"{values['chains peak daf']:.3f} at " in html
    assert (out / "report_chains.pdf").read_bytes().startswith(b"%PDF")


def test_assessment_of_a_tone_burst_against_closed_forms(runs):
    """A 4 s, 16 Hz burst of 0.3 mm/s: each standard's number by hand from the weighting's gain
    at 16 Hz (its analogue definition) and the closed forms of the time constants and VDV."""
    import math

    from clmfit.assessment.weightings import WEIGHTINGS

    values = _values(runs["assessment"][0][1])
    amp, f, T = 0.3e-3, 16.0, 4.0
    g = {k: abs(WEIGHTINGS[k].response(f)) for k in ("KB", "Wv")}
    ripple = 1 / math.sqrt(1 + (4 * math.pi * f * 0.125) ** 2)  # KB_F(t), τ = 0.125 s
    assert values["KB_Fmax"] == pytest.approx(
        1e3 * amp * g["KB"] / math.sqrt(2) * math.sqrt(1 + ripple), rel=8e-3)
    wb = abs(WEIGHTINGS["Wb"].response(f, "velocity"))  # Wb of the acceleration iωv
    assert values["VDV_pass"] == pytest.approx(amp * wb * (3 * T / 8) ** 0.25, rel=1e-2)
    slow = amp / math.sqrt(2) * math.sqrt(1 - math.exp(-T))  # τ = 1 s after 4 s
    assert values["L_v"] == pytest.approx(20 * math.log10(slow / 25.4e-9), abs=0.05)
    wm = abs(WEIGHTINGS["Wm"].response(f, "velocity"))
    assert values["a_w"] == pytest.approx(amp * wm / math.sqrt(2) * math.sqrt(T / 40), rel=1e-2)
    assert values["v_w_max"] == pytest.approx(1e3 * slow * g["Wv"], rel=1e-2)
    assert values["all met"] == 0  # FTA night 40 events: 78 VdB > 75 VdB


def test_track_length_warns_on_the_short_track_naming_a_longer_one(runs):
    """The reference: the steady-state moving load on the same chains model under the infinite
    track at 200 km/h, computed here (DAF 1.265 over the run's static deflection). The
    100-sleeper run is more than 2 % below it (measured 1.116) and warned of, in the printout
    and the JSON; the sleepers named are more than the 450 the measured table needs (at
    200.8 km/h: 400 are 2.2 % low, 450 1.9 %)."""
    from clmfit.track.moving_load import deflection

    (_, stdout, _), out = runs["track_length"]
    values = _values(stdout)
    saved = json.loads((out / "track_length.json").read_text(encoding="utf-8"))
    found = clmfit.Foundation("clm-chains",
                              chains=clmfit.load_chains(ROOT / "datasets" / "chains_soft.json"))
    steady = np.abs(deflection(clmfit.TrackParameters(), found, 200 / 3.6)["under"]).max()
    steady *= saved["static_wheel_load_n"] / saved["static_rail_deflection_down_m"]
    assert values["run daf"] == pytest.approx(saved["dynamic_amplification"], rel=1e-6)
    assert values["run daf"] < 0.98 * steady
    assert values["needed sleepers"] >= 450
    assert len(saved["warnings"]) == 1 and saved["warnings"][0] in stdout
    assert f"DAF {values['run daf']:.3f} against {steady:.3f}" in stdout


def test_chains_time_is_its_moving_load_but_for_the_finite_track(runs):
    """The run on the chains model against the steady-state moving load on the infinite track
    of the same model (the reference): the static deflection within 1 % and the DAF at 100 km/h
    within 1.5 % (measured -0.78 % and +0.08 %; the shipped model's chain 0 reaches 959 m
    along the track, which the 60 m track's end elements carry: with free ends the previous
    release's model's static deflection was +55 %); the printed values are the JSON's."""
    (_, stdout, _), out = runs["chains_time"]
    values = _values(stdout)
    saved = json.loads((out / "chains_run.json").read_text(encoding="utf-8"))
    assert values["run max rail deflection"] == pytest.approx(
        saved["max_rail_deflection_down_m"], rel=1e-7)
    static = values["moving load static deflection"]
    assert abs(values["run static deflection"] / static - 1) < 0.01
    assert abs(values["run daf"] / values["moving load daf"] - 1) < 0.015
    assert saved["foundation"] == "clm-chains"

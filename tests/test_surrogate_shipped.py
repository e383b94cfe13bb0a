"""The weights shipped in clmfit/data: what they claim, checked against the routes they replace.

References: the soil solver + calibration (``clmfit soil`` then ``clmfit calibrate``) for the
paper's Table 1 soil, and the held-out dataset ``datasets/heldout.csv`` (64 soils drawn by a
scrambled Sobol sequence with another seed than the training Latin hypercube).
"""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from clmfit.cli import main
from clmfit.model import PARAMETER_NAMES
from clmfit.soil import DEFAULT_FREQ_HZ, FoundationGeometry
from clmfit.surrogate.dataset_table import read_dataset
from clmfit.surrogate.training import error_summary
from clmfit.surrogate.weights import load_weights

HELDOUT = Path(__file__).resolve().parents[1] / "datasets" / "heldout.csv"
#: The parameters that meet the acceptance bounds (median < 2 %, 95th percentile < 5 %). m_f does
#: not: it is zero for most stiff soils (held at m_f >= 0), exactly so in the prediction, and on
#: the soils where it is positive its bounds below are the measured ones, not the target.
RELATIVE = ("k_f", "d_f", "k_c", "d_c")


def test_shipped_weights_stand_for_clmfit_soil_defaults():
    model = load_weights()
    s = model.info["settings"]
    assert model.info["stand_in"] is False and s["model"] == "clmfit.soil.foundation_spectra"
    assert s["geometry"] == dataclasses.asdict(FoundationGeometry())
    assert s["freq_hz"] == [float(f) for f in DEFAULT_FREQ_HZ]
    assert s["fmin_hz"] is None and s["fmax_hz"] == 100.0 and s["weighting"] == "relative"
    net = model.info["training"]["networks"]["m_f"]
    assert net["target"] == "m_f_unc" and net["clip_at_zero"] is True
    assert model.clip_at_zero == (True, False, False, False, False)


def test_shipped_weights_on_the_held_out_soils():
    model = load_weights()
    test = read_dataset(HELDOUT)
    assert test.sha256 == model.info["heldout"]["sha256"]  # the set the docs' figures come from
    training = read_dataset(HELDOUT.parent / "training.csv").soils
    assert not np.isin(test.soils, training).any()  # never seen in training
    e = error_summary(model.predict(test.soils), test.parameters)
    for name in RELATIVE:
        assert e[name]["median"] < 0.02 and e[name]["p95"] < 0.05, (name, e[name])
    m = e["m_f"]
    # m_f network trained on the released fit's m_f_unc, prediction max(0, network): every soil
    # whose fit holds m_f at 0 (to the solver's tolerance) is predicted exactly 0
    assert model.clip_at_zero[0] and m["near_zero"] > 0
    assert m["near_zero_predicted_zero"] == m["near_zero"]
    pred = model.predict(test.soils)[:, 0]
    np.testing.assert_array_equal(pred == 0, test.m_f_unc < 0)
    # on the soils with m_f > 0 (measured 5.3 %, 21.8 %; the 2 % / 5 % are NOT met)
    assert m["median"] < 0.06 and m["p95"] < 0.25, m
    assert m["p95_abs"] < 1.5  # [kg], of a range 0-45 kg (measured 1.16 kg)


def test_predicted_impedances_match_the_direct_calibration_on_held_out_soils():
    """What the parameters are for: P1, P2 of the network's parameters against those of the
    direct calibration, relative RMS over 1-100 Hz. The m_f errors above are a few kg; here they
    show up at their true weight (measured median 0.25 %, 95th percentile 1.2 % / 2.0 %)."""
    from clmfit.model import CLMParameters, p1, p2

    model = load_weights()
    test = read_dataset(HELDOUT)
    w = 2 * np.pi * np.asarray(DEFAULT_FREQ_HZ)
    errors = []
    for a, b in zip(model.predict(test.soils), test.parameters[:, :5], strict=True):
        net, direct = CLMParameters.from_array(a), CLMParameters.from_array(b)
        errors.append([np.sqrt(np.mean(np.abs(f(net, w) / f(direct, w) - 1) ** 2))
                       for f in (p1, p2)])
    errors = np.array(errors)
    assert np.all(np.median(errors, axis=0) < 0.01)
    assert np.all(np.percentile(errors, 95, axis=0) < 0.03)


def test_two_routes_answer_the_same_question(tmp_path, capsys):
    soil = ["--E", "160e6", "--rho", "1600", "--nu", "0.30", "--beta", "4e-4"]
    assert main(["soil", *soil, "-o", str(tmp_path / "s.csv")]) == 0
    assert main(["calibrate", str(tmp_path / "s.csv"), "--json", str(tmp_path / "c.json")]) == 0
    assert main(["predict", *soil, "--json", str(tmp_path / "p.json")]) == 0
    capsys.readouterr()
    direct = json.loads((tmp_path / "c.json").read_text())["parameters"]
    net = json.loads((tmp_path / "p.json").read_text())["parameters"]
    for name in RELATIVE:  # within the held-out 95th percentile bound
        assert net[name] == pytest.approx(direct[name], rel=0.05), name
    # the fit holds m_f at 0 for this soil; the clipped network gives exactly 0 too
    assert net["m_f"] == 0.0 and abs(direct["m_f"]) < 1e-3
    assert set(net) == set(PARAMETER_NAMES)


def test_table1_command_prints_and_saves_the_comparison(tmp_path, capsys):
    out = tmp_path / "table1.md"
    assert main(["predict", "--table1", str(out)]) == 0
    text = capsys.readouterr().out
    assert "trained on: clmfit.soil.foundation_spectra" in text and "Relative difference" in text
    md = out.read_text()
    assert "| Networks (clmfit predict) |" in md and "| 146.78 |" in md


def test_held_out_mass_is_the_positive_part_of_the_released_fit():
    """Theory (strictly convex least squares): m_f = max(0, m_f_unc) for every soil. The soil
    solver's data check it up to the interior-point tolerance of rows the polish did not
    exactify (largest measured 2.4e-4 kg, of a range 0-26 kg)."""
    test = read_dataset(HELDOUT)
    m, unc = test.parameters[:, 0], test.m_f_unc
    assert (unc < 0).any() and (unc > 0).any()
    np.testing.assert_allclose(m, np.maximum(unc, 0), rtol=1e-9, atol=1e-3)

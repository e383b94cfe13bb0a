"""``predict`` says when the direct CLM fit of a soil would be poor.

Reference: the direct fits of the 64 held-out soils of ``datasets/heldout.csv`` (the project's
solver and fit on soils the networks never saw): their misfits are compared with the estimate
from the training soils' misfits that the shipped weights keep.
"""

import json

import numpy as np
import pytest

from clmfit.calibration import MISFIT_WARNING
from clmfit.cli import main
from clmfit.errors import ClmfitWarning, InputError
from clmfit.surrogate.dataset_table import read_dataset
from clmfit.surrogate.fit_quality import MARGIN, expected_misfit, poor_fit_line
from clmfit.surrogate.prediction import predict
from clmfit.surrogate.weights import load_weights, surrogate_from_dict, surrogate_to_dict

HELDOUT = "datasets/heldout.csv"


@pytest.fixture(scope="module")
def heldout():
    from pathlib import Path

    return read_dataset(Path(__file__).resolve().parents[1] / HELDOUT)


def test_the_estimate_follows_the_held_out_soils_direct_fits(heldout):
    table = load_weights().fit_quality
    assert table is not None and table[0].shape == (600, 4)  # the shipped training soils
    est = expected_misfit(table, heldout.soils)
    err = np.abs(est - heldout.misfit)
    # median error of a few tenths of a percentage point; the largest P1 error sets MARGIN
    assert np.median(err, axis=0).max() < 0.01
    assert err[:, 0].max() <= MARGIN
    assert np.corrcoef(est[:, 0], heldout.misfit[:, 0])[0, 1] > 0.95


def test_every_held_out_soil_with_a_poor_direct_fit_is_warned_of(heldout):
    poor = np.flatnonzero(heldout.misfit.max(axis=1) > MISFIT_WARNING)
    assert poor.size >= 3  # the held-out set holds such soils (soft, lightly damped)
    line = poor_fit_line(load_weights(), heldout.soils)
    assert f" of {heldout.soils.shape[0]} soils (rows " in line
    # one by one: each poor soil is warned of, and the Table 1 soil (a fair fit) is not
    model = load_weights()
    for r in poor:
        assert poor_fit_line(model, heldout.soils[r:r + 1]) is not None, heldout.soils[r]
    assert poor_fit_line(model, [[160e6, 1600, 0.30, 4e-4]]) is None


def test_predict_warns_writes_it_into_the_json_and_simulate_repeats_it(tmp_path, capsys):
    soft = ["--E", "25e6", "--rho", "1500", "--nu", "0.25", "--beta", "1.5e-4"]
    out = tmp_path / "p.json"
    assert main(["predict", *soft, "--json", str(out)]) == 0
    err = capsys.readouterr().err
    assert "a direct CLM fit of this soil would be poor" in err
    doc = json.loads(out.read_text())
    assert any("would be poor" in w for w in doc["warnings"])
    assert doc["provenance"]["soil"]["E_pa"] == 25e6
    assert doc["provenance"]["inputs"][0]["file"] == "clmfit/data/weights.json"
    assert main(["simulate", "--params", str(out), "--sleepers", "30", "-q"]) == 0
    assert f"{out}: a direct CLM fit of this soil would be poor" in capsys.readouterr().err
    with pytest.warns(ClmfitWarning, match="would be poor"):
        predict(25e6, 1500, 0.25, 1.5e-4)


def test_weights_without_the_table_predict_without_a_word_and_a_bad_table_is_refused():
    d = surrogate_to_dict(load_weights())
    d["info"].pop("fit_quality")
    assert poor_fit_line(surrogate_from_dict(d), [[25e6, 1500, 0.25, 1.5e-4]]) is None
    d["info"]["fit_quality"] = {"soils": [[1, 2, 3, 4]], "rel_rms": [[0.1, -0.2]]}
    with pytest.raises(InputError, match=r"^w.json: info.fit_quality: expected"):
        surrogate_from_dict(d, "w.json")


def test_train_keeps_the_datasets_misfits_in_the_weights(tmp_path):
    from surrogate_standin import standin_parameters

    from clmfit.model import PARAMETER_NAMES
    from clmfit.surrogate.sampling import SoilRanges, sample_soils

    soils = sample_soils(40, SoilRanges(), seed=3)
    P = np.array([standin_parameters(*s).as_array() for s in soils])
    misfit = np.column_stack([np.linspace(0.1, 0.4, 40), np.full(40, 0.05)])
    cols = ["E_pa", "rho_kgm3", "nu", "beta_s", *PARAMETER_NAMES, "rel_rms_p1", "rel_rms_p2"]
    data = tmp_path / "d.csv"
    data.write_text("\n".join([",".join(cols), *(",".join(repr(float(v)) for v in r)
                                                 for r in np.column_stack([soils, P, misfit]))])
                    + "\n")
    weights = tmp_path / "w.json"
    assert main(["train", str(data), "-o", str(weights), "--hidden", "3", "--max-iter", "30",
                 "--restarts", "1", "--patience", "30", "-q"]) == 0
    soils_back, misfit_back = load_weights(weights).fit_quality
    np.testing.assert_allclose(misfit_back, misfit, rtol=1e-3)
    np.testing.assert_allclose(soils_back, soils, rtol=1e-3)

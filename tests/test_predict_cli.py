"""``clmfit predict`` on bad soils, soils CSVs, the held-out dataset and its outputs.

Soils are checked as ``clmfit soil`` checks them (clmfit.soil.properties), before any work, in
one line naming the option or the file, line and column. Uses the shipped weights.
"""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from clmfit.cli import main
from clmfit.errors import InputError
from clmfit.io.calibration_json import load_calibration
from clmfit.model import PARAMETER_NAMES
from clmfit.surrogate import load_weights, validate_soils
from clmfit.surrogate.dataset_table import RESULT_COLUMNS

HELDOUT = Path(__file__).resolve().parents[1] / "datasets" / "heldout.csv"
SOIL = {"--E": "160e6", "--rho": "1600", "--nu": "0.3", "--beta": "4e-4"}


def soil_argv(**change):
    opts = {**SOIL, **{f"--{k}": v for k, v in change.items()}}
    return [x for kv in opts.items() for x in kv]


def one_error(capsys):
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("change, message", [
    ({"nu": "0.6"}, "--nu = 0.6: expected [0, 0.495]"),
    ({"nu": "0.5"}, "--nu = 0.5: expected [0, 0.495]"),
    ({"beta": "0"}, "--beta = 0 s: expected (0, 0.01]"),
    ({"beta": "0.4"}, "--beta = 0.4 s: expected"),
    ({"E": "160"}, "--E = 160 Pa: expected [100000, 1e+11] [Pa]"),
    ({"E": "160"}, "did you mean 1.6e+08 (the value in MPa)?"),
    ({"E": "-160e6"}, "--E = -1.6e+08 Pa: expected"),
    ({"rho": "1.6"}, "--rho = 1.6 kg/m^3: expected"),
    ({"rho": "nan"}, "--rho = nan: expected a finite number"),
])
def test_a_bad_soil_option_is_named_with_its_value(tmp_path, capsys, change, message):
    out = tmp_path / "p.json"
    assert main(["predict", *soil_argv(**change), "--json", str(out)]) == 2
    assert message in one_error(capsys)
    assert not out.exists()


def test_nu_zero_is_accepted_with_warnings_as_by_the_soil_command(capsys):
    assert main(["predict", *soil_argv(nu="0")]) == 0
    err = capsys.readouterr().err
    assert "warning: --nu = 0 is outside the typical range of soils" in err
    assert "warning: 1 soil(s) outside the training range in nu; the networks extrapolate" in err
    assert "RuntimeWarning" not in err


def test_the_library_refuses_what_the_soil_command_refuses():
    with pytest.raises(InputError, match="beta = 0 s"):
        validate_soils([160e6, 1600, 0.3, 0.0])
    with pytest.raises(InputError, match="soil 2: E = 160 Pa.*did you mean"):
        load_weights().predict([[160e6, 1600, 0.3, 4e-4], [160, 1600, 0.3, 4e-4]])
    assert validate_soils([160e6, 1600, 0.0, 4e-4]).shape == (1, 4)


@pytest.mark.parametrize("row, message", [
    ("True,1600,0.3,4e-4", "line 4: column E_pa: 'True' is not a number"),
    ("1e8,true,0.3,4e-4", "line 4: column rho_kgm3: 'true' is not a number"),
    ("1e8,,0.3,4e-4", "line 4: column rho_kgm3: empty cell, expected a number"),
    ("1e8,1600,nan,4e-4", "line 4: column nu: nu = nan: expected a finite number"),
    ("1e8,1600,0.3,inf", "line 4: column beta_s: beta = inf: expected a finite number"),
    ("160,1600,0.3,4e-4", "line 4: column E_pa: E = 160 Pa: expected"),
    ("1e8,1600,0.3,0", "line 4: column beta_s: beta = 0 s"),
    ("1e8,1600,0.3", "line 4: 3 fields, expected 4"),
])
def test_a_bad_soils_csv_names_file_line_and_column(tmp_path, capsys, row, message):
    soils = tmp_path / "soils.csv"
    soils.write_text(f"# soils\nE_pa,rho_kgm3,nu,beta_s\n1e8,1600,0.3,4e-4\n{row}\n")
    out = tmp_path / "p.csv"
    assert main(["predict", "--csv", str(soils), "-o", str(out)]) == 2
    assert f"{soils}: {message}" in one_error(capsys)
    assert not out.exists()


@pytest.mark.parametrize("text, message", [
    ("", "empty file"),
    ("E_pa,rho_kgm3,nu\n1e8,1600,0.3\n", "line 1: missing column(s) beta_s"),
    ("E_pa,rho_kgm3,nu,beta_s,nu\n1e8,1600,0.3,4e-4,0.3\n", "column nu appears twice"),
    ("E_pa,rho_kgm3,nu,beta_s\n", "no soils after the header"),
])
def test_a_soils_csv_without_soils_is_refused(tmp_path, capsys, text, message):
    soils = tmp_path / "soils.csv"
    soils.write_text(text)
    assert main(["predict", "--csv", str(soils)]) == 2
    assert message in one_error(capsys)


def test_typical_range_warnings_come_once_per_column(tmp_path, capsys):
    soils = tmp_path / "soils.csv"
    soils.write_text("E_pa,rho_kgm3,nu,beta_s\n" + "1e8,1600,0.05,4e-4\n" * 3)
    assert main(["predict", "--csv", str(soils), "-o", str(tmp_path / "p.csv")]) == 0
    err = capsys.readouterr().err
    warned = [ln for ln in err.splitlines() if "typical range" in ln]
    assert len(warned) == 1 and "line 2: column nu: nu = 0.05" in warned[0]
    assert "(and 2 more row(s))" in warned[0]


def test_the_heldout_dataset_keeps_its_direct_fit_apart(tmp_path, capsys):
    out = tmp_path / "p.csv"
    assert main(["predict", "--csv", str(HELDOUT), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    # the held-out soils whose direct fit is poor are named (tests/test_fit_quality.py)
    assert "soils (rows " in err and "be poor" in err
    assert out.read_text().startswith("# provenance: {")
    rows = list(csv.DictReader(ln for ln in out.read_text(encoding="utf-8").splitlines()
                               if not ln.startswith("#")))
    held = HELDOUT.read_text(encoding="utf-8").splitlines()
    inputs = list(csv.DictReader(ln for ln in held if not ln.startswith("#")))
    assert len(rows) == len(inputs) == 64
    cols = list(rows[0])
    # every direct-fit column renamed, each predicted parameter once, at the end
    assert cols[-5:] == list(PARAMETER_NAMES)
    for c in RESULT_COLUMNS:
        assert f"direct_{c}" in cols and (c not in cols[:-5])
    assert rows[5]["direct_k_f"] == inputs[5]["k_f"] and rows[5]["index"] == inputs[5]["index"]
    soils = np.array([[float(r[c]) for c in ("E_pa", "rho_kgm3", "nu", "beta_s")]
                      for r in inputs])
    pred = np.array([[float(r[c]) for c in PARAMETER_NAMES] for r in rows])
    np.testing.assert_allclose(pred, load_weights().predict(soils), rtol=1e-12, atol=0)


def test_predict_json_is_a_calibration_json_with_format_and_version(tmp_path, capsys):
    path = tmp_path / "p.json"
    assert main(["predict", *soil_argv(), "--json", str(path)]) == 0
    assert "k_f" in capsys.readouterr().out
    doc = json.loads(path.read_text())
    assert doc["format"] == "clmfit-calibration" and doc["version"] == 1
    loaded = load_calibration(path)
    params, model = loaded.parameters, loaded.model
    assert model == "clm" and params.k_f == doc["parameters"]["k_f"]
    # "-": the JSON alone on standard output, the summary on stderr
    assert main(["predict", *soil_argv(), "--json", "-"]) == 0
    out = capsys.readouterr()
    assert json.loads(out.out)["parameters"] == doc["parameters"] and "k_f" in out.err


def test_csv_to_standard_output(tmp_path, capsys):
    soils = tmp_path / "soils.csv"
    soils.write_text("name,E_pa,rho_kgm3,nu,beta_s\na,160e6,1600,0.3,4e-4\n")
    assert main(["predict", "--csv", str(soils), "-o", "-"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("# provenance: ") and "soils.csv" in out[0]
    assert out[1] == "name,E_pa,rho_kgm3,nu,beta_s,m_f,k_f,d_f,k_c,d_c" and len(out) == 3
    assert not (tmp_path / "-").exists()


@pytest.mark.parametrize("argv, message", [
    (["--csv", "{soils}", "-o", "{tmp}"], "-o {tmp}: is a folder"),
    (["--csv", "{soils}", "-o", "{tmp}/no/p.csv"], "folder {tmp}/no does not exist"),
    (["--csv", "{soils}", "-o", "{soils}"], "-o {soils}: is an input file"),
    (["--E", "160e6", "--rho", "1600", "--nu", "0.3", "--beta", "4e-4", "--json", "{tmp}"],
     "--json {tmp}: is a folder"),
    (["--E", "160e6", "--rho", "1600", "--nu", "0.3", "--beta", "4e-4", "-o", "{tmp}/p.csv"],
     "-o is for --csv"),
    (["--table1", "--E", "160e6"], "missing --rho --nu --beta"),
    (["--table1", "{tmp}"], "--table1 {tmp}: is a folder"),
    (["--E", "1e8", "--csv", "{soils}"], "give either --csv or --E"),
])
def test_outputs_and_combinations_are_checked_first(tmp_path, capsys, argv, message):
    soils = tmp_path / "soils.csv"
    soils.write_text("E_pa,rho_kgm3,nu,beta_s\n160e6,1600,0.3,4e-4\n")
    fill = {"tmp": str(tmp_path), "soils": str(soils)}
    assert main(["predict", *[a.format(**fill) for a in argv]]) == 2
    assert message.format(**fill) in one_error(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["soils.csv"]

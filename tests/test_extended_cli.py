"""``clmfit calibrate --extended`` and ``clmfit receptance --foundation clm-extended`` end to end.

References: the library called directly (:func:`clmfit.fit_clm_extended`,
:func:`clmfit.track_receptance`), the half-space track for the acceptance.
"""

import ast
import json
import re
from pathlib import Path

import numpy as np
import pytest

import clmfit
from clmfit.cli import main
from clmfit.cli._fields import OPTIONS
from clmfit.extended import FIELDS
from clmfit.track.foundations import Foundation

ROOT = Path(__file__).resolve().parents[1]
TABLE1 = ROOT / "datasets" / "table1_soil.csv"
CHAIN = ROOT / "datasets" / "clm_chain_table1.csv"


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    """The extended calibration JSON of the Table 1 soil written by the CLI, and its table."""
    import contextlib
    import io

    out = tmp_path_factory.mktemp("ext") / "x.json"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["calibrate", str(TABLE1), "--extended", "-o", str(out)])
    assert code == 0
    return out, buf.getvalue()


def test_calibrate_extended_writes_the_json_the_library_gives(calibrated):
    path, text = calibrated
    doc = json.loads(path.read_text())
    assert doc["model"] == "clm-extended" and doc["fit"]["model"] == "clm-extended"
    ref = clmfit.fit_clm_extended(clmfit.load_spectra(TABLE1))
    np.testing.assert_allclose([t["k"] for t in doc["parameters"]["terms"]],
                               ref.model.coefficients[:, 0], rtol=1e-8)
    fit = doc["fit"]
    assert fit["neighbours"] == ref.best.K and fit["order"] == ref.best.order
    assert fit["track_receptance_rel_rms"] <= 0.01 and fit["passivity_margin"] >= -1e-9
    assert fit["weighting"].startswith("relative impedance error")
    assert len(doc["candidates"]) == len(ref.candidates) and fit["met"]
    kinds = {e["element"] for e in doc["realisation"]}
    assert {"mass", "spring", "dashpot"} <= kinds
    assert any("foundation j+1" in e["joins"] for e in doc["realisation"])
    assert "curves" not in doc  # the CLI's file holds the calibration, not the data
    assert "<- chosen" in text and "sizes tried" in text


def test_receptance_on_the_extended_file_is_the_librarys(calibrated, tmp_path):
    path, _ = calibrated
    csv = tmp_path / "r.csv"
    assert main(["receptance", "--params", str(path), "--foundation", "clm-extended",
                 "--fmin", "5", "--fmax", "50", "--df", "15", "-o", str(csv), "-q"]) == 0
    rows = [line.split(",") for line in csv.read_text().splitlines()[1:]]
    got = {(float(r[0]), r[2]): complex(float(r[3]), float(r[4]))
           for r in rows if r[1] == "clm-extended"}
    model = clmfit.load_extended_calibration(path).model
    f = [5.0, 20.0, 35.0, 50.0]
    ref = clmfit.track_receptance(clmfit.TrackParameters(),
                                  Foundation("clm-extended", extended=model), f)
    for k, fk in enumerate(f):
        for pos in ("sleeper", "midspan"):
            assert got[(fk, pos)] == pytest.approx(ref.point[pos][k], rel=1e-8)


def test_receptance_compares_the_extended_chain_with_the_halfspace(tmp_path, capsys):
    summary = tmp_path / "s.json"
    assert main(["receptance", "--soil", str(TABLE1), "--foundation",
                 "clm,clm-extended,halfspace", "--fmax", "100", "--df", "3",
                 "--summary", str(summary)]) == 0
    out = capsys.readouterr().out
    assert "extended CLM fitted on" in out
    rows = json.loads(summary.read_text())["rows"]
    ext = [r for r in rows if r["foundation"] == "clm-extended" and r["band_hz"][1] == 100.0]
    assert len(ext) == 2 and all(r["rms_rel"] <= 0.01 and r["max_rel"] <= 0.03 for r in ext)
    clm = [r for r in rows if r["foundation"] == "clm" and r["band_hz"][1] == 100.0]
    assert all(r["rms_rel"] > 0.03 for r in clm)  # today's CLM: 3.7 % (issue 14's table)


@pytest.mark.parametrize(("argv", "option"), [
    (["calibrate", str(CHAIN), "--neighbours", "2"], "--neighbours"),
    (["calibrate", str(CHAIN), "--extended", "--bound", "k_c=0:"], "--bound"),
    (["calibrate", str(CHAIN), "--extended", "--neighbours", "99"], "--neighbours"),
    (["calibrate", str(CHAIN), "--extended", "--tolerance", "1.5"], "--tolerance"),
    (["calibrate", str(CHAIN), "--extended", "--order", "40"], "--order"),
    (["receptance", "--foundation", "clm-extended"], "--foundation clm-extended"),
])
def test_bad_extended_input_is_one_line_and_exit_2(argv, option, tmp_path, capsys):
    out = tmp_path / "never.json"
    assert main([*argv, "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and option in err[0], err
    assert not out.exists()


def test_a_tampered_extended_file_is_refused(calibrated, tmp_path, capsys):
    doc = json.loads(calibrated[0].read_text())
    doc["parameters"]["poles"][0]["re"] = abs(doc["parameters"]["poles"][0]["re"])  # unstable
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    assert main(["receptance", "--params", str(bad), "--foundation", "clm-extended"]) == 2
    assert "Re < 0" in capsys.readouterr().err


def test_report_refuses_an_extended_file_as_its_clm_set(calibrated, tmp_path, capsys):
    """``clmfit report --params`` takes a five-parameter calibration: an extended one is
    refused in one line naming the file and where it does go, and nothing is written."""
    prefix = tmp_path / "never"
    assert main(["report", "--params", str(calibrated[0]), "-o", str(prefix)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(calibrated[0]) in err[0], err
    assert "not a five-parameter one" in err[0] and "--foundation clm-extended" in err[0]
    assert not list(tmp_path.iterdir())


def test_every_field_the_extended_package_raises_names_an_option():
    raised = set()
    for path in (ROOT / "clmfit" / "extended").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.keyword) and node.arg == "field":
                raised.add(node.value.value)
            elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                  and node.func.id in ("check_number", "check_integer") and len(node.args) > 1
                  and isinstance(node.args[1], ast.Constant)):
                raised.add(node.args[1].value)  # the checks raise with field=name
    assert raised == set(FIELDS) and raised <= set(OPTIONS)
    assert all(re.fullmatch(r"--[a-z-]+", OPTIONS[f]) for f in FIELDS)


@pytest.mark.parametrize("change", [
    lambda d: d.update(parameters=[]),
    lambda d: d["parameters"].update(terms=[{"k": 1.0}]),
    lambda d: d["parameters"].update(m_f="heavy"),
    lambda d: d.update(candidates=[{"K": 1, "nonsense": 2}]),
    lambda d: d.update(curves={"freq_hz": [1.0], "theta": [0.0],
                               "data": {"re": [[1.0, 2.0]], "im": [[0.0, 0.0]]}}),
    lambda d: d.update(version=7),
    lambda d: d["parameters"]["terms"][0].update(k=float("nan")),
])
def test_malformed_extended_files_are_one_line_and_exit_2(calibrated, change, tmp_path, capsys):
    assert "bad.json" in _refused_when_changed(calibrated, change, tmp_path, capsys)


def _refused_when_changed(calibrated, change, tmp_path, capsys) -> str:
    """The one error line of receptance on the calibration file changed by ``change``."""
    doc = json.loads(calibrated[0].read_text())
    change(doc)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    assert main(["receptance", "--params", str(bad), "--foundation", "clm-extended"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_calibrate_extended_on_another_track(tmp_path, capsys):
    # a softer ballast: the size is chosen for that track, which the file records; its
    # receptance on the chain meets the tolerance against the half-space under that track
    track_json = tmp_path / "track.json"
    track_json.write_text(json.dumps({"k_b": 30e6}))
    out = tmp_path / "x.json"
    assert main(["calibrate", str(TABLE1), "--extended", "--track", str(track_json),
                 "-o", str(out), "-q"]) == 0
    doc = json.loads(out.read_text())
    assert doc["fit"]["track"]["k_b"] == 30e6 and doc["fit"]["met"]
    track = clmfit.TrackParameters(k_b=30e6)
    sp = clmfit.load_spectra(TABLE1)
    f = np.arange(1.0, 101.0, 3.0)
    model = clmfit.load_extended_calibration(out).model
    ext = clmfit.track_receptance(track, Foundation("clm-extended", extended=model), f,
                                  n_transfer=0)
    hs = clmfit.track_receptance(track, Foundation("halfspace", spectra=sp), f, n_transfer=0)
    e = np.abs(np.abs(ext.point["sleeper"]) / np.abs(hs.point["sleeper"]) - 1)
    assert np.sqrt(np.mean(e**2)) <= 0.01 and e.max() <= 0.03


def _string(value):
    return repr(value) if isinstance(value, float) else str(value)


@pytest.mark.parametrize("change, words", [
    (lambda d: d.update(comment="mine"), "unknown key(s) comment"),
    (lambda d: d.update(version=True), "version True"),
    (lambda d: d.update(version="1"), "version '1'"),
    (lambda d: d["parameters"].update(m_f=_string(d["parameters"]["m_f"])), "parameters: m_f: '"),
    (lambda d: d["parameters"]["terms"][0].update(k=_string(d["parameters"]["terms"][0]["k"])),
     "parameters: terms[0].k: '"),
    (lambda d: d["parameters"]["terms"][0].update(spring=1.0),
     "terms[0]: unknown key(s) spring"),
    (lambda d: d["parameters"]["poles"][0].update(re=_string(d["parameters"]["poles"][0]["re"])),
     "parameters: poles[0].re: '"),
    (lambda d: d["parameters"].update(K=2), "parameters: unknown key(s) K"),
    (lambda d: d["fit"].update(tolerance="0.01"), "fit.tolerance: '0.01'"),
    (lambda d: d["fit"].update(bandwidth=3), "fit: unknown key(s) bandwidth"),
    (lambda d: d["fit"].update(met="yes"), "fit.met: 'yes'"),
    (lambda d: d.update(chosen=True), "chosen: True"),
])
def test_an_extended_file_is_read_as_strictly_as_a_train_file(calibrated, change, words,
                                                               tmp_path, capsys):
    # each was read as if it were right: string numbers converted, true taken for version 1,
    # unknown keys ignored
    err = _refused_when_changed(calibrated, change, tmp_path, capsys)
    assert f"{tmp_path / 'bad.json'}: " in err and words in err, err

"""``clmfit simulate --foundation clm-extended --params x.json`` end to end.

References: the library run on the same chain and track (:func:`clmfit.studies.simulate`), and
the calibration file's own model (K, order).
"""

import json
from pathlib import Path

import numpy as np
import pytest

import clmfit
from clmfit.cli import main
from clmfit.studies import simulate

ROOT = Path(__file__).resolve().parents[1]
TABLE1 = ROOT / "datasets" / "table1_soil.csv"
RUN = ["--sleepers", "30", "--speed", "300"]


@pytest.fixture(scope="module")
def extended_json(tmp_path_factory):
    """The extended calibration of the Table 1 soil, saved as ``clmfit calibrate --extended``
    writes it."""
    path = tmp_path_factory.mktemp("xsim") / "x.json"
    clmfit.fit_clm_extended(clmfit.load_spectra(TABLE1)).save(path)
    return path


def test_simulate_on_the_extended_chain_names_it_and_gives_the_library_run(
        extended_json, tmp_path, capsys):
    out = tmp_path / "run.json"
    code = main(["simulate", "--foundation", "clm-extended", "--params", str(extended_json),
                 *RUN, "--json", str(out)])
    assert code == 0
    model = clmfit.load_extended_calibration(extended_json).model
    printed = capsys.readouterr().out
    assert f"extended CLM, K = {model.K} neighbours, order {model.order}" in printed
    doc = json.loads(out.read_text())
    assert doc["foundation"] == "clm-extended"
    assert doc["soil"]["poles"] and len(doc["soil"]["terms"]) == model.K + 1
    assert f"K = {model.K}" in doc["soil_note"]
    ref = simulate(foundations="clm-extended", extended=model, n_sleepers=30).results[0]
    assert doc["max_rail_deflection_down_m"] == pytest.approx(ref.max_rail_deflection,
                                                              rel=1e-12)


def test_compare_clm_and_extended(extended_json, tmp_path, capsys):
    fig = tmp_path / "f11.png"
    code = main(["simulate", "--compare", "clm,clm-extended", "--params", str(extended_json),
                 *RUN, "--plot", str(fig), "--json", str(tmp_path / "c.json")])
    assert code == 0 and fig.stat().st_size > 0
    doc = json.loads((tmp_path / "c.json").read_text())
    assert [c["foundation"] for c in doc["cases"]] == ["clm", "clm-extended"]
    # the two models of the same soil differ by the few per cent of the CLM's own error
    d = [c["max_rail_deflection_down_m"] for c in doc["cases"]]
    assert abs(d[1] / d[0] - 1) < 0.05 and not np.isclose(d[0], d[1], rtol=1e-6)


@pytest.mark.parametrize("extra, message", [
    ([], "needs an extended calibration"),
    (["--params", "{x}", "--params", "{x}"], "a second extended calibration"),
    (["--params", "{x}", "--soil-ratio", "0.3"], "not scaled to other soils"),
])
def test_bad_extended_runs_are_one_line_and_exit_2(extended_json, tmp_path, capsys, extra,
                                                   message):
    args = [a.format(x=extended_json) for a in extra]
    out = tmp_path / "never.json"
    code = main(["simulate", "--foundation", "clm-extended", *args, *RUN, "--json", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and not out.exists()
    assert len(err) == 1 and message in err[0]


def test_a_foundation_mode_too_high_to_step_names_the_coefficient_that_makes_it(
        extended_json, tmp_path, capsys):
    # k_0 = 1e300 N/m: the refusal blamed "a foundation mass m_f near 0" (m_f is 14 kg)
    doc = json.loads(extended_json.read_text())
    doc["parameters"]["terms"][0]["k"] = 1e300
    stiff = tmp_path / "stiff.json"
    stiff.write_text(json.dumps(doc, indent=1))
    out = tmp_path / "run.csv"
    assert main(["simulate", "--foundation", "clm-extended", "--params", str(stiff), *RUN,
                 "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and not out.exists()
    assert "terms[0].k = 1e+300 N/m" in err and "m_f near 0" not in err
    assert f"m_f = {doc['parameters']['m_f']:.4g} kg" in err


@pytest.mark.parametrize("pole", [{"re": -1e-300, "im": 1e-300}, {"re": -1e300, "im": 0.0}])
def test_a_pole_beyond_what_the_element_terms_can_hold_is_one_line_no_numpy_warning(
        extended_json, tmp_path, capsys, pole):
    # |a|² of 1e-300 underflows: five RuntimeWarning lines ("divide by zero"), then the
    # stepping's refusal
    doc = json.loads(extended_json.read_text())
    doc["parameters"]["poles"][0] = pole
    if pole["im"] == 0.0:  # a real pole has one term per P_k, a pair two
        for t in doc["parameters"]["terms"]:
            t["maxwell[0]"] = t.pop("pair[0]'") + t.pop("pair[0]''")
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc, indent=1))
    assert main(["simulate", "--foundation", "clm-extended", "--params", str(bad), *RUN,
                 "-o", str(tmp_path / "run.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "RuntimeWarning" not in err[0], err
    assert "poles[0]" in err[0] and "expected |a| from 1e-06 to 1e+09 rad/s" in err[0]

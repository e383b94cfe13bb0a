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


def _wide_chain(K):
    """The Table 1 CLM as an extended chain, with K − 1 weak further couplings."""
    from clmfit.extended.model import ExtendedCLM

    base = ExtendedCLM.from_clm(clmfit.CLMParameters(146.8, 36.24e6, 73.56e3, 12.43e6, 8.25e3))
    rows = [base.coefficients] + [base.coefficients[1:2] * 1e-3] * (K - 1)
    return ExtendedCLM(base.m_f, base.poles, np.vstack(rows))


@pytest.mark.parametrize(("K", "n", "words"), [
    (1000, 400, "K = 1000 coupling orders, expected at most 50"),
    (60, 400, "K = 60 coupling orders, expected at most 50"),
    (30, 25, "K = 30 coupling orders, expected at most 24"),
])
def test_a_chain_of_too_many_coupling_orders_is_refused_with_its_step_cost(K, n, words):
    """K = 1000 on 400 sleepers once ran with no estimate (a step grows with K × sleepers)."""
    with pytest.raises(clmfit.InputError, match=words) as err:
        simulate(foundations="clm-extended", extended=_wide_chain(K), n_sleepers=n)
    assert "µs at this K" in str(err.value)


def test_a_run_estimated_beyond_an_hour_is_refused_before_it_starts():
    """K = 50 on 2000 sleepers at 30 km/h: ~15 ms a step, hours in all: refused with the
    estimate."""
    with pytest.raises(clmfit.InputError, match=r"about [\d.]+ h .*expected at most 1 h"):
        simulate(foundations="clm-extended", extended=_wide_chain(50), n_sleepers=2000,
                 speed_kmh=30)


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

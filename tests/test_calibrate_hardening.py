"""Bad input to ``calibrate``/``convert`` and their readers: one line, exit 2, nothing written.

Also: a poor fit says so, and a calibration JSON is read strictly.
"""

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import TABLE1

from clmfit.cli import main
from clmfit.io import write_spectra
from clmfit.model import infinite_chain_compliance
from clmfit.spectra import Spectra

ROOT = Path(__file__).resolve().parents[1]
LAYERED = ROOT / "datasets" / "layered_soft_over_stiff.csv"
CHAIN = ROOT / "datasets" / "clm_chain_table1.csv"
EXAMPLES = ROOT / "datasets" / "abaqus"
TABLE_COLUMNS = "freq=Freq,node=NodeID,mag=w_abs,phase=w_phase_deg"


FREQ = np.arange(2.0, 42.0, 2.0)


def _spectra(freq=FREQ, n=3, scale=1.0):
    j = np.arange(-n, n + 1)
    X = scale * infinite_chain_compliance(TABLE1, 2 * np.pi * freq, j)
    return Spectra(freq, j, X, 0.6, source="chain")


@pytest.fixture
def small(tmp_path):
    path = tmp_path / "s.csv"
    write_spectra(path, _spectra(), one_sided=True)
    return path


def _refused(argv, capsys, *needles, outputs=()):
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1, err
    for needle in needles:
        assert needle in err, err
    for out in outputs:
        assert not Path(out).exists()
    return err


def _edit(src: Path, dst: Path, fn) -> Path:
    dst.write_text(fn(src.read_text()))
    return dst


# --- item 4: the calibration JSON ------------------------------------------------------------

def _calibration(tmp_path, capsys, name="p.json", lysmer=False):
    out = tmp_path / name
    argv = ["calibrate", str(CHAIN), "-o", str(out)]
    if lysmer:
        argv += ["--lysmer-json", str(tmp_path / "lysmer.json")]
    assert main(argv) == 0
    capsys.readouterr()
    return out


@pytest.mark.parametrize(("change", "needle"), [
    (lambda p: p.pop("k_c"), "missing key(s) k_c"),
    (lambda p: p.pop("d_c"), "missing key(s) d_c"),
    (lambda p: p.update(k_f="36e6"), "k_f = '36e6', expected a number"),
    (lambda p: p.update(m_f=True), "m_f = True, expected a number"),
    (lambda p: p.update(d_f=None), "d_f = None, expected a number"),
])
def test_calibration_json_needs_every_parameter_as_a_number(tmp_path, capsys, change, needle):
    path = _calibration(tmp_path, capsys)
    doc = json.loads(path.read_text())
    change(doc["parameters"])
    path.write_text(json.dumps(doc))
    _refused(["receptance", "--params", path], capsys, str(path), needle)


def test_calibration_json_refuses_an_infinite_value(tmp_path, capsys):
    path = _calibration(tmp_path, capsys)
    text = path.read_text()
    k_c = json.loads(text)["parameters"]["k_c"]
    path.write_text(text.replace(repr(k_c), "1e999", 1))
    _refused(["receptance", "--params", path], capsys, str(path), "k_c", "finite")


def test_calibration_json_model_is_checked_when_asked(tmp_path, capsys):
    from clmfit.errors import InputError
    from clmfit.io.calibration_json import load_calibration

    clm = _calibration(tmp_path, capsys, lysmer=True)
    lysmer = tmp_path / "lysmer.json"
    assert load_calibration(clm).model == "clm" and load_calibration(lysmer).model == "lysmer"
    assert load_calibration(clm, model="clm").parameters.k_c != 0
    loaded = load_calibration(lysmer, model="lysmer")
    params, model = loaded.parameters, loaded.model
    assert model == "lysmer" and params.k_c == 0 and params.d_c == 0
    with pytest.raises(InputError, match=r"p\.json: a CLM calibration .*expected a Lysmer"):
        load_calibration(clm, model="lysmer")
    with pytest.raises(InputError, match=r"lysmer\.json: a Lysmer calibration .*expected a CLM"):
        load_calibration(lysmer, model="clm")
    doc = json.loads(lysmer.read_text())
    del doc["parameters"]["k_c"], doc["parameters"]["d_c"]
    lysmer.write_text(json.dumps(doc))
    assert load_calibration(lysmer, model="lysmer").parameters.k_c == 0  # not needed by Lysmer
    doc["parameters"]["k_c"] = 1e6
    lysmer.write_text(json.dumps(doc))
    with pytest.raises(InputError, match="k_c = 1e.06 in a Lysmer calibration"):
        load_calibration(lysmer)


# --- item 5: a poor fit says so --------------------------------------------------------------

def test_poor_fit_warns_once_lists_the_warning_and_labels_the_stderr(tmp_path, capsys):
    out = tmp_path / "layered.json"
    assert main(["calibrate", str(LAYERED), "-o", str(out)]) == 0
    captured = capsys.readouterr()
    warnings = [line for line in captured.err.splitlines() if "warning" in line]
    assert len(warnings) == 1, captured.err
    assert "poor fit" in warnings[0] and "P1" in warnings[0] and "25 %" in warnings[0]
    assert "P2" not in warnings[0]  # 24.8 %: fair, not poor
    assert "conditional on the model" in captured.out
    doc = json.loads(out.read_text())
    assert len(doc["warnings"]) == 1 and "poor fit" in doc["warnings"][0]
    assert doc["fit"]["misfit_warning_above"] == 0.25 and doc["fit"]["verdict"] == "poor"
    assert doc["fit"]["rel_rms_p1"] > 0.2  # the shipped layered soil misfits by ~28 %


def test_good_fit_has_no_warning(tmp_path, capsys):
    out = tmp_path / "chain.json"
    assert main(["calibrate", str(CHAIN), "-o", str(out), "--lysmer"]) == 0
    captured = capsys.readouterr()
    assert "warning:" not in captured.err  # the exact chain fits to 1e-10
    assert "conditional" not in captured.out.split("Lysmer analogue")[0]
    doc = json.loads(out.read_text())
    assert doc["warnings"] == [] and doc["fit"]["verdict"] == "good"


def test_fair_fit_states_its_verdict_without_a_warning(capsys):
    """The Table 1 soil over 1–100 Hz misfits P1 by ~18 %: fair, printed, not warned."""
    assert main(["calibrate", str(ROOT / "datasets" / "table1_soil.csv")]) == 0
    captured = capsys.readouterr()
    assert "warning" not in captured.err
    assert "fair (good up to 10 %, poor above 25 %)" in captured.out


# --- item 8: non-finite impedance, one line --------------------------------------------------

def _long(rows, header="# clmfit-spectra: 1\n"):
    return header + "freq_hz,x_m,uz_re,uz_im\n" + "".join(
        f"{f},{x},{re:.12e},{im:.12e}\n" for f, x, re, im in rows)


def _rows(spectra, edit=lambda f, x, z: z):
    out = []
    for a, f in enumerate(spectra.freq_hz):
        for b, x in enumerate(spectra.x_m):
            if x >= 0:
                z = edit(f, x, spectra.X[a, b])
                out.append((f, x, z.real, z.imag))
    return out


@pytest.mark.parametrize(("case", "needle"), [
    ("zero_at_x0", "loaded foundation (x = 0) does not move at 10 Hz"),
    ("all_zero", "loaded foundation (x = 0) does not move at 2 Hz"),
    ("zero_sum", "at 10 Hz P1 = F / the sum of X_j is not a finite impedance"),
    ("tiny_force", "is not a finite number (uz / force overflows"),
    ("huge_frequency", "frequency 1e+300 Hz, above the 100000 Hz"),
    ("far_receiver", "receiver x = 6e+09 m is 1e+10 pitches"),
])
def test_non_finite_impedance_is_one_line(tmp_path, capsys, case, needle):
    s = _spectra()
    header = "# clmfit-spectra: 1\n"
    if case == "zero_at_x0":
        rows = _rows(s, lambda f, x, z: 0j if (f == 10 and x == 0) else z)
    elif case == "all_zero":
        rows = _rows(s, lambda f, x, z: 0j)
    elif case == "zero_sum":  # X_0 + 2 X_1 = 0 at 10 Hz, the others 0: sum X_j = 0
        rows = _rows(s, lambda f, x, z: (1e-9 if x == 0 else -5e-10 if x < 0.7 else 0) + 0j
                     if f == 10 else z)
    elif case == "tiny_force":
        header += "# force_N: 1e-320\n"
        rows = _rows(s)
    elif case == "huge_frequency":
        rows = _rows(s) + [(1e300, x, 1e-9, -1e-10) for x in s.x_m if x >= 0]
    else:
        rows = _rows(s) + [(f, 6e9, 0.0, 0.0) for f in s.freq_hz]
    path = tmp_path / "bad.csv"
    path.write_text(_long(rows, header))
    out = tmp_path / "out.json"
    _refused(["calibrate", path, "-o", out], capsys, str(path), needle, outputs=[out])


def test_fe_path_tiny_force_and_convert_all_zero_are_refused(tmp_path, capsys):
    rpt, nodes = EXAMPLES / "ssd-u3.rpt", EXAMPLES / "nodes.csv"
    out = tmp_path / "o.csv"
    _refused(["calibrate", rpt, "--nodes", nodes, "--force", "1e-320"], capsys,
             "not a finite number")
    _refused(["convert", rpt, "--nodes", nodes, "--force", "1e-320", "-o", out], capsys,
             "not a finite number", outputs=[out])
    zero = tmp_path / "zero.txt"
    zero.write_text("".join(f"{f} {x} 0 0\n" for f in (1, 2, 3) for x in (0, 0.6)))
    _refused(["convert", zero, "--columns", "freq=1,x=2,re=3,im=4", "-o", out], capsys,
             "does not move at 1 Hz", outputs=[out])


# --- item 8: truncated files -----------------------------------------------------------------

def test_spectra_csv_cut_inside_its_last_number(tmp_path, capsys):
    for cut in (3, 8, 12):
        path = _edit(CHAIN, tmp_path / f"cut{cut}.csv", lambda t, cut=cut: t[:-cut])
        _refused(["calibrate", path], capsys, str(path), "cut short")


def test_generic_table_cut_in_half(tmp_path, capsys):
    table = EXAMPLES / "table.csv"
    argv = ["--nodes", EXAMPLES / "nodes.csv", "--columns", TABLE_COLUMNS]
    text = table.read_text()
    mid = _edit(table, tmp_path / "mid.csv", lambda t: t[: len(t) // 2])
    _refused(["calibrate", mid, *argv], capsys, str(mid), "cut short")
    lines = text.splitlines(keepends=True)
    whole = _edit(table, tmp_path / "lines.csv", lambda t: "".join(lines[: len(lines) // 2]))
    _refused(["calibrate", whole, *argv], capsys, str(whole), "no data for node",
             "of the node table")


def test_abaqus_report_cut(tmp_path, capsys):
    rpt, nodes = EXAMPLES / "ssd-u3.rpt", EXAMPLES / "nodes.csv"
    text = rpt.read_text().rstrip()
    inside = tmp_path / "inside.rpt"
    inside.write_text(text[: text.rindex("E-")])  # the last number without its exponent
    _refused(["calibrate", inside, "--nodes", nodes], capsys, str(inside), "cut short")
    tables = tmp_path / "tables.rpt"
    tables.write_text(text[: text.index("\n\n            X", 2000)] + "\n")
    _refused(["calibrate", tables, "--nodes", nodes], capsys, str(tables), "no data for node")


def test_whole_file_without_final_newline_is_read(tmp_path, capsys):
    path = _edit(CHAIN, tmp_path / "nonl.csv", lambda t: t.rstrip("\n"))
    assert main(["calibrate", str(path)]) == 0
    assert "146.8" in capsys.readouterr().out


# --- item 8: meaningless input ---------------------------------------------------------------

def test_sign_flipped_spectra_refused_by_calibrate_warned_by_convert(tmp_path, capsys):
    path = tmp_path / "flipped.csv"
    write_spectra(path, _spectra(scale=-1.0), one_sided=True)
    _refused(["calibrate", path], capsys, str(path), "moves against the force",
             "sign-flipped")
    table = tmp_path / "flipped.txt"
    s = _spectra(scale=-1.0)
    table.write_text("".join(f"{f} {x:.6f} {z.real:.15e} {z.imag:.15e}\n" for f, x, z in
                             ((f, x, s.X[a, b]) for a, f in enumerate(s.freq_hz)
                              for b, x in enumerate(s.x_m) if x >= 0)))
    out = tmp_path / "o.csv"
    assert main(["convert", str(table), "--columns", "freq=1,x=2,re=3,im=4", "-o",
                 str(out)]) == 0
    err = capsys.readouterr().err
    assert err.count("warning") == 1 and "moves against the force" in err and out.exists()


def test_only_the_loaded_foundation(tmp_path, capsys):
    path = tmp_path / "x0.csv"
    path.write_text(_long([(f, 0, 1e-9, -1e-10 * f) for f in (1, 2, 3, 4)],
                          "# clmfit-spectra: 1\n# spacing_m: 0.6\n"))
    _refused(["calibrate", path], capsys, str(path), "only the loaded foundation",
             "k_c, d_c is not determined")


def test_bound_twice_is_refused(small, capsys):
    _refused(["calibrate", small, "--bound", "k_c=0:1e8", "--bound", "k_c=:5e7"], capsys,
             "--bound", "k_c is already bounded")


@pytest.mark.parametrize(("n", "needle"), [("100000", "expected 1 to 1000"),
                                           ("0", "expected 1 to 1000"),
                                           ("7", "holds 3 foundations on each side")])
def test_n_is_bounded(small, capsys, n, needle):
    _refused(["calibrate", small, "--n", n], capsys, "--n", needle)


def test_frequency_count_is_bounded(small, capsys, monkeypatch):
    import clmfit.io.spectra_records as spectra_records

    monkeypatch.setattr(spectra_records, "MAX_FREQUENCIES", 10)
    _refused(["calibrate", small], capsys, str(small), "20 frequencies, more than the 10")


# --- item 8: outputs checked first -----------------------------------------------------------

def test_outputs_checked_before_any_work(tmp_path, small, capsys):
    out = tmp_path / "j.json"
    _refused(["calibrate", small, "-o", out, "--plot", tmp_path / "f.xyz"], capsys,
             "--plot", "unknown file type", outputs=[out])
    _refused(["calibrate", small, "-o", tmp_path], capsys, "is a folder")
    _refused(["calibrate", small, "-o", small], capsys, "is an input file")
    _refused(["calibrate", small, "-o", out, "--report", tmp_path / "no" / "r"], capsys,
             "does not exist", outputs=[out])


def test_deprecated_json_alias_still_checked_and_written(tmp_path, small, capsys):
    assert main(["calibrate", str(small), "--json", str(tmp_path)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and "--json is deprecated" in err[0] and "is a folder" in err[1]
    out = tmp_path / "j.json"
    assert main(["calibrate", str(small), "--json", str(out), "--fmin", "4", "--fmax",
                 "30"]) == 0
    err = capsys.readouterr().err
    assert err.count("is deprecated") == 3 and "--fit-fmin" in err and "--output" in err
    fit = json.loads(out.read_text())["fit"]
    assert fit["fmin_hz"] == 4 and fit["fmax_hz"] == 30


def test_output_to_stdout_keeps_the_table_on_stderr(small, capsys):
    assert main(["calibrate", str(small), "-o", "-"]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["parameters"]["k_f"] == pytest.approx(TABLE1.k_f, rel=0.05)  # n = 3 only
    assert "CLM calibration" in captured.err


def test_convert_checks_its_output_and_spacing(tmp_path, capsys):
    rpt, nodes = EXAMPLES / "ssd-u3.rpt", EXAMPLES / "nodes.csv"
    out = tmp_path / "o.csv"
    _refused(["convert", rpt, "--nodes", nodes, "--spacing", "-0.6", "-o", out], capsys,
             "--spacing = -0.6 m", "from 0.1 to 5 m", outputs=[out])
    own = tmp_path / "s.csv"
    own.write_text((EXAMPLES / "table.csv").read_text())
    before = own.read_text()
    _refused(["convert", own, "--nodes", nodes, "--columns", TABLE_COLUMNS, "-o", own], capsys,
             "is an input file")
    assert own.read_text() == before
    _refused(["convert", rpt, "--nodes", nodes, "-o", nodes], capsys, "is an input file")
    _refused(["convert", rpt, "--nodes", nodes, "-o", tmp_path], capsys, "is a folder")


@pytest.mark.parametrize("argv, words", [
    (["--fit-fmin", "200"], "--fit-fmin 200 must be below --fit-fmax 100"),
    (["--fit-fmax", "nan"], "--fit-fmax nan: expected a frequency >= 0"),
    (["--fit-fmin", "-5"], "--fit-fmin -5: expected a frequency >= 0"),
])
def test_band_options_are_named_when_refused(argv, words, tmp_path, capsys):
    for cmd in (["calibrate", str(CHAIN)], ["report", "--soil", str(CHAIN), "--no-simulation",
                                            "--no-receptance", "--no-networks", "-o",
                                            str(tmp_path / "r")]):
        assert main([*cmd, *argv]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and words in err, err
    assert not list(tmp_path.iterdir())


def test_a_figure_to_standard_output_is_refused(capsys):
    """The figure would land in the printed table's stream: refused, as in every command."""
    assert main(["calibrate", str(CHAIN), "--plot", "-"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--plot -: a figure cannot be written to standard output" in err

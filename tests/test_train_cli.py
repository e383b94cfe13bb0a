"""``clmfit train`` and ``clmfit sensitivity`` on bad input: one line, exit 2, nothing written.

The datasets are made here: the stand-in laws of :mod:`surrogate_standin` on a few dozen soils,
written as a plain CSV with the columns ``clmfit train`` reads (no sweep, no solver).
"""

import json
import sys

import numpy as np
import pytest
from surrogate_standin import standin_parameters

from clmfit import progress
from clmfit.cli import main
from clmfit.model import PARAMETER_NAMES
from clmfit.surrogate.mlp import Network
from clmfit.surrogate.predictor import PAPER_INPUT_SCALES, Surrogate
from clmfit.surrogate.sampling import SoilRanges, sample_soils
from clmfit.surrogate.weights import save_weights

COLUMNS = ("E_pa", "rho_kgm3", "nu", "beta_s", *PARAMETER_NAMES, "m_f_unc")
TINY = ["--hidden", "3", "--max-iter", "30", "--restarts", "1", "--patience", "30"]


def write_dataset(path, n=40, seed=3, rows=None):
    """A dataset CSV of ``n`` stand-in soils (m_f_unc = m_f - 150 kg, of both signs)."""
    if rows is None:
        soils = sample_soils(n, SoilRanges(), seed=seed)
        P = np.array([standin_parameters(*s).as_array() for s in soils])
        unc = P[:, 0] - 150.0
        P[:, 0] = np.maximum(unc, 0.0)
        rows = np.column_stack([soils, P, unc])
    lines = [",".join(COLUMNS)] + [",".join(repr(float(v)) for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    return write_dataset(tmp_path_factory.mktemp("train") / "data.csv")


def one_line_error(capsys, code, *words):
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, err
    return err


def test_train_on_tiny_data_reports_without_nan_and_names_the_file_once(data, tmp_path,
                                                                        capsys):
    out = tmp_path / "w.json"
    assert main(["train", str(data), "-o", str(out), *TINY, "--sensitivity"]) == 0
    cap = capsys.readouterr()
    assert "nan" not in cap.out.lower() and "nan" not in cap.err.lower()
    assert cap.err.count(f"wrote {out}") == 1 and "Warning" not in cap.err
    w = json.loads(out.read_text())
    assert w["info"]["training"]["networks"]["m_f"]["target"] == "m_f_unc"


def test_train_shows_a_progress_bar_on_a_terminal_and_not_with_no_progress(data, tmp_path,
                                                                           capsys, monkeypatch):
    init = progress.Progress.__init__
    monkeypatch.setattr(progress.Progress, "__init__",
                        lambda self, *a, **k: init(self, *a, **{**k, "delay": 0.0}))
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    assert main(["train", str(data), "-o", str(tmp_path / "a.json"), *TINY]) == 0
    err = capsys.readouterr().err
    assert "\rtraining [" in err and "150/150" in err  # 5 networks x 1 restart x 30
    assert main(["train", str(data), "-o", str(tmp_path / "b.json"), *TINY,
                 "--no-progress"]) == 0
    assert "\r" not in capsys.readouterr().err


def test_training_progress_adds_up_to_every_iteration_of_every_run(data):
    from clmfit.surrogate.dataset_table import read_dataset
    from clmfit.surrogate.training import train_surrogate

    d = read_dataset(data)
    steps = []
    train_surrogate(d.soils, d.parameters, m_f_unc=d.m_f_unc, hidden=3, max_iter=25,
                    patience=5, restarts=2, progress=steps.append)
    assert sum(steps) == 5 * 2 * 25 and min(steps) >= 0


@pytest.mark.parametrize("args, words", [
    (["--max-iter", "-5"], ["--max-iter -5", "integer from 1"]),
    (["--hidden", "0"], ["--hidden 0", "integer from 1 to 1000"]),
    (["--restarts", "0"], ["--restarts 0"]),
    (["--patience", "0"], ["--patience 0"]),
    (["--val-fraction", "1.5"], ["--val-fraction 1.5", "between 0 and 1"]),
    (["--val-fraction", "nan"], ["--val-fraction nan"]),
    (["--seed", "-1"], ["--seed -1", ">= 0"]),
    (["--max-iter", "1000000", "--restarts", "100"], ["estimated at most", "h of training"]),
    (["--sensitivity-plot", "{tmp}/f.xyz"], ["--sensitivity-plot", "'.xyz'"]),
    (["--sensitivity-plot", "{tmp}/nodir/f.png"], ["--sensitivity-plot", "does not exist"]),
    (["--export-matrices", "{tmp}/EXISTING"], ["--export-matrices", "is a file"]),
    (["--export-matrices", "{tmp}/nodir/m"], ["--export-matrices", "does not exist"]),
])
def test_bad_train_options_are_refused_before_any_work(data, tmp_path, capsys, args, words):
    (tmp_path / "EXISTING").write_text("keep me\n")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in args]
    code = main(["train", str(data), "-o", str(tmp_path / "w.json"), *TINY, *argv])
    one_line_error(capsys, code, *words)
    assert not (tmp_path / "w.json").exists() and not (tmp_path / "m").exists()
    assert (tmp_path / "EXISTING").read_text() == "keep me\n"


def test_train_refuses_to_overwrite_its_dataset_or_write_to_stdout(data, capsys):
    before = data.read_text()
    one_line_error(capsys, main(["train", str(data), "-o", str(data), *TINY]), "input file")
    one_line_error(capsys, main(["train", str(data), "-o", "-", *TINY]), "-o -")
    assert data.read_text() == before


def test_too_few_soils_are_refused_with_the_documented_minimum(tmp_path, capsys):
    from clmfit.surrogate.training import MIN_SOILS

    small = write_dataset(tmp_path / "six.csv", n=6)
    code = main(["train", str(small), "-o", str(tmp_path / "w.json"), *TINY])
    err = one_line_error(capsys, code, "6 distinct soil(s)", f"at least {MIN_SOILS}")
    assert "nan" not in err and not (tmp_path / "w.json").exists()


def test_identical_rows_and_a_constant_target_are_refused_without_nan(data, tmp_path, capsys):
    rows = np.loadtxt(data, delimiter=",", skiprows=1)
    same = write_dataset(tmp_path / "same.csv", rows=np.repeat(rows[:1], 30, axis=0))
    code = main(["train", str(same), "-o", str(tmp_path / "w.json"), *TINY])
    one_line_error(capsys, code, "1 distinct soil(s) (30 rows)")
    flat = rows.copy()
    flat[:, COLUMNS.index("k_c")] = 1e6
    const = write_dataset(tmp_path / "const.csv", rows=flat)
    code = main(["train", str(const), "-o", str(tmp_path / "w.json"), *TINY])
    one_line_error(capsys, code, "k_c is 1e+06 for all")
    assert not (tmp_path / "w.json").exists()


def test_a_dataset_cut_inside_its_last_row_is_reported(data, tmp_path, capsys):
    text = data.read_text()
    cut = tmp_path / "cut.csv"
    cut.write_text(text[: text.rindex("\n", 0, len(text) - 1) + 30])  # last row: 30 chars
    code = main(["train", str(cut), "-o", str(tmp_path / "w.json"), *TINY])
    one_line_error(capsys, code, str(cut), "line 41")
    assert not (tmp_path / "w.json").exists()


def constant_weights(path):
    """Weights whose k_f network is constant (zero output weights) and m_f clipped to 0."""
    rng = np.random.default_rng(0)
    nets = [Network(rng.normal(size=(5, 4)), np.r_[rng.normal(size=4), 0.0]) for _ in range(5)]
    nets[1] = Network(nets[1].W1, np.r_[np.zeros(4), 0.3])
    model = Surrogate(nets, PAPER_INPUT_SCALES, [-1e3, 0, 0, 0, 0],
                      [260, 120e6, 350e3, 60e6, -50e3],
                      [[20e6, 400e6], [1400, 2600], [0.2, 0.45], [1e-4, 1.3e-3]], {},
                      clip_at_zero=(True, False, False, False, False))
    save_weights(path, model)
    return path


def test_sensitivity_of_a_constant_network_prints_no_nan(tmp_path, capsys):
    w = constant_weights(tmp_path / "w.json")
    png = tmp_path / "f.png"
    assert main(["sensitivity", "--weights", str(w), "--samples", "200",
                 "--sensitivity-plot", str(png)]) == 0  # --plot's equal spelling
    cap = capsys.readouterr()
    assert "nan" not in cap.out.lower() and "Warning" not in cap.err
    rows = {ln.split()[0]: ln for ln in cap.out.splitlines()[2:]}
    assert "constant over the sample" in rows["m_f"] and "constant" in rows["k_f"]
    assert "constant" not in rows["d_f"]
    assert png.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("args, words", [
    (["--plot", "{tmp}/nodir/f.png"], ["--sensitivity-plot", "does not exist"]),
    (["--plot", "{tmp}/f.xyz"], ["'.xyz'"]),
    (["--sensitivity-plot", "-"], ["standard output"]),
    (["--seed", "-3"], ["--seed -3", ">= 0"]),
    (["--samples", "1000000000000"], ["--samples 1000000000000", "at most 200000", "GiB"]),
])
def test_sensitivity_bad_input_is_refused_before_the_table(tmp_path, capsys, args, words):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in args]
    code = main(["sensitivity", "--samples", "100", *argv])
    cap = capsys.readouterr()
    assert cap.out == ""  # nothing printed before the refusal
    assert code == 2 and cap.err.count("\n") == 1 and all(w in cap.err for w in words), cap.err
    assert list(tmp_path.iterdir()) == []

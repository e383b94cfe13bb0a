"""The networks: gradients, training, weights file, predictor, sensitivity, export, CLI.

References: central finite differences for every analytic derivative; a known smooth function
for training; an independent evaluation of Eqs. (5)-(9) from the exported CSV matrices for the
vectorised predictor.
"""

import csv
import functools
import json
import re

import numpy as np
import pytest
from surrogate_standin import SETTINGS, standin_spectra

from clmfit.cli import main
from clmfit.errors import InputError
from clmfit.model import PARAMETER_NAMES
from clmfit.surrogate.dataset import sweep
from clmfit.surrogate.export import export_matrices
from clmfit.surrogate.mlp import (
    Network,
    forward,
    initial_weights,
    input_gradient,
    loss_and_gradient,
    sigmoid,
    train_network,
)
from clmfit.surrogate.predictor import PAPER_INPUT_SCALES, Surrogate
from clmfit.surrogate.sensitivity import INPUT_NAMES, sensitivity_at
from clmfit.surrogate.sweep import calibrate_soil
from clmfit.surrogate.training import choose_output_scales
from clmfit.surrogate.weights import load_weights, save_weights, surrogate_to_dict

SOILS = np.array([[160e6, 1600, 0.30, 4e-4], [40e6, 2400, 0.42, 1.1e-3],
                  [350e6, 1450, 0.22, 2e-4]])


def random_surrogate(seed=0, hidden=(6, 7, 8, 9, 10)):
    rng = np.random.default_rng(seed)
    nets = [initial_weights(4, h, rng) for h in hidden]
    nets = [Network(n.W1 * 3, n.W2 * 3) for n in nets]  # away from the linear regime
    return Surrogate(nets, PAPER_INPUT_SCALES, [0, 0, 0, 0, 1e3],
                     [260, 120e6, 350e3, 60e6, -50e3],
                     [[20e6, 400e6], [1400, 2600], [0.2, 0.45], [1e-4, 1.3e-3]],
                     {"settings": SETTINGS.as_dict(), "stand_in": True})


def test_loss_gradient_matches_finite_differences():
    rng = np.random.default_rng(1)
    H = 7
    x = rng.uniform(0, 1, (30, 4))
    t = rng.uniform(0.1, 0.9, 30)
    w = rng.uniform(0.5, 2, 30)
    theta = initial_weights(4, H, rng).flat() * 2
    _, g = loss_and_gradient(theta, x, t, w, H)
    h = 1e-6
    fd = np.array([(loss_and_gradient(theta + h * e, x, t, w, H)[0]
                    - loss_and_gradient(theta - h * e, x, t, w, H)[0]) / (2 * h)
                   for e in np.eye(theta.size)])
    # central differences: truncation O(h^2 L''') ~ 1e-12, round-off ~ eps L / h ~ 1e-11
    np.testing.assert_allclose(g, fd, rtol=0, atol=1e-8 * np.abs(g).max())


def test_input_gradient_and_predictor_gradient_match_finite_differences():
    model = random_surrogate()
    net = model.networks[2]
    x = SOILS / np.array(PAPER_INPUT_SCALES)
    _, dy = input_gradient(net, x)
    h = 1e-6
    fd = np.stack([(forward(net, x + h * e) - forward(net, x - h * e)) / (2 * h)
                   for e in np.eye(4)], axis=1)
    np.testing.assert_allclose(dy, fd, rtol=1e-6, atol=1e-9)
    values, grads = model.gradient(SOILS)
    np.testing.assert_allclose(values, model.predict(SOILS), rtol=1e-12)
    for k in range(4):
        step = 1e-6 * SOILS[:, k]
        up, down = SOILS.copy(), SOILS.copy()
        up[:, k] += step
        down[:, k] -= step
        fd = (model.predict(up) - model.predict(down)) / (2 * step[:, None])
        np.testing.assert_allclose(grads[:, :, k], fd, rtol=1e-5,
                                   atol=1e-7 * np.abs(grads[:, :, k]).max())


def test_training_learns_a_small_known_function():
    # t = 0.15 + 0.5 x0 x1 + 0.2 sin(3 x2) x3: smooth, inside (0, 1) on the unit cube
    def f(x):
        return 0.15 + 0.5 * x[:, 0] * x[:, 1] + 0.2 * np.sin(3 * x[:, 2]) * x[:, 3]

    rng = np.random.default_rng(0)
    xt, xv, xtest = (rng.uniform(0, 1, (n, 4)) for n in (200, 60, 200))
    spread = np.std(f(xtest))  # rms error of the best constant prediction, 0.12
    # Bounds with a wide margin over what the optimisers reach under the SkylakeX, Haswell,
    # Sandybridge and Nehalem OpenBLAS kernels (the L-BFGS trajectory differs between them):
    # loss ratio 6.7e-4..7.3e-4 (L-BFGS), 3.7e-3 (Adam); rms / spread 0.040..0.043, 0.072.
    for opt, iters, drop, tol in (("lbfgs", 600, 1e-2, 0.1), ("adam", 800, 3e-2, 0.2)):
        res = train_network(xt, f(xt), xv, f(xv), hidden=10, seed=0, optimizer=opt,
                            max_iter=iters, restarts=1, learning_rate=0.02)
        start = res.history[0][0]
        assert res.train_loss < drop * start, opt  # the loss falls by 2 decades or more
        rms = np.sqrt(np.mean((res.network(xtest) - f(xtest)) ** 2))
        # on unseen points the error is a small fraction of the function's spread, and of
        # the order of the model's own training error (no overfitting of 200 smooth samples:
        # measured 1.5-1.7x for L-BFGS, 1.2x for Adam)
        assert rms < tol * spread, (opt, rms)
        assert rms < 4 * np.sqrt(res.train_loss), (opt, rms, res.train_loss)
        assert res.val_loss == min(v for _, v in res.history)  # early stopping kept the best


def test_predictor_matches_a_hand_evaluation_of_the_exported_matrices(tmp_path):
    model = random_surrogate()
    export_matrices(model, tmp_path)
    x = np.column_stack([SOILS / np.array(PAPER_INPUT_SCALES), np.ones(len(SOILS))])
    for k, name in enumerate(PARAMETER_NAMES):
        with open(tmp_path / f"W1_{name}.csv", encoding="utf-8") as fh:
            W1 = np.array([[float(v) for v in r[1:]] for r in list(csv.reader(fh))[1:]])
        with open(tmp_path / f"W2_{name}.csv", encoding="utf-8") as fh:
            W2 = np.array([float(r[1]) for r in list(csv.reader(fh))[1:]])
        hidden = 1 / (1 + np.exp(-(x @ W1)))
        y = 1 / (1 + np.exp(-(np.column_stack([hidden, np.ones(len(x))]) @ W2)))
        expect = model.output_offsets[k] + model.output_scales[k] * y
        np.testing.assert_allclose(model.predict(SOILS)[:, k], expect, rtol=1e-12)
    md = (tmp_path / "matrices.md").read_text()
    assert md.count("| 1 (bias) |") == 5


def test_predict_is_vectorised_over_many_soils():
    model = random_surrogate()
    rng = np.random.default_rng(2)
    soils = np.column_stack([rng.uniform(20e6, 400e6, 20000), rng.uniform(1400, 2600, 20000),
                             rng.uniform(0.2, 0.45, 20000), rng.uniform(1e-4, 1.3e-3, 20000)])
    full = model.predict(soils)
    rows = np.array([model.predict(soils[i]) for i in (0, 8191, 8192, 19999)])[:, 0]
    np.testing.assert_allclose(full[[0, 8191, 8192, 19999]], rows, rtol=1e-13)
    assert np.allclose(sigmoid(np.array([-800.0, 0.0, 800.0])), [0, 0.5, 1])


def test_weights_round_trip_gives_identical_predictions(tmp_path):
    model = random_surrogate()
    path = tmp_path / "w.json"
    save_weights(path, model)
    back = load_weights(path)
    assert np.array_equal(back.predict(SOILS), model.predict(SOILS))
    assert np.array_equal(back.training_range, model.training_range)
    assert back.info["settings"]["geometry"] == SETTINGS.geometry


@pytest.mark.parametrize("change, message", [
    (lambda d: d.update(version=99), "version 99"),
    (lambda d: d.update(format="other"), "not a clmfit weights file"),
    (lambda d: d["networks"]["k_f"].update(W2=[1.0, 2.0]), "network k_f.*W2.*shape"),
    (lambda d: d["networks"]["m_f"].update(W1=[[1.0, 2.0]] * 3), "network m_f: W1 has shape"),
    (lambda d: d["networks"].pop("d_c"), "one network for each"),
    (lambda d: d["training_range"].update(nu=[0.2]), "training_range.*nu"),
    (lambda d: d["training_range"].update(nu=[0.45, 0.2]), r"training_range.nu is \[0.45"),
    (lambda d: d["info"]["settings"].update(fmax_hz="100 Hz"),
     "info.settings.fmax_hz is \"100 Hz\", expected a frequency"),
    (lambda d: d["info"]["settings"].update(fmin_hz=200.0), "fmin_hz 200 is not below"),
    (lambda d: d["info"]["settings"].update(freq_hz=None), "info.settings.freq_hz is null"),
    (lambda d: d["info"]["settings"].update(freq_hz="1-100"), "info.settings.freq_hz is"),
    (lambda d: d["info"]["settings"].update(freq_hz=[1.0, True]), "info.settings.freq_hz"),
    (lambda d: d["info"]["settings"].update(geometry=None), "info.settings.geometry is null"),
    (lambda d: d["info"]["settings"].update(geometry=[0.6, 20]), "info.settings.geometry is"),
    (lambda d: d["info"]["settings"]["geometry"].update(spacing_m="0.6"),
     "info.settings.geometry.spacing_m is \"0.6\""),
    (lambda d: d["info"]["settings"].update(model="clmfit.soil.foundation_spectra",
                                            geometry={"spacing_m": 0.6, "width_m": 2.0}),
     "geometry.width_m: not a dimension"),
    (lambda d: d["info"]["settings"].update(weighting=3), "info.settings.weighting is 3"),
    (lambda d: d["info"]["settings"].update(fmax=100.0), "unknown field.*fmax"),
    (lambda d: d["info"]["settings"].pop("freq_hz"), "missing field.*freq_hz"),
    (lambda d: d["info"].update(settings="default"), "info.settings is \"default\""),
    (lambda d: d["info"].update(stand_in="yes"), "info.stand_in is 'yes'"),
    (lambda d: d["networks"]["d_f"].update(output_scale="350e3"), "d_f.*numbers only"),
    (lambda d: d["networks"]["d_f"]["W1"][0].__setitem__(0, True), "d_f.*W1.*numbers only"),
    (lambda d: d["networks"]["d_f"]["W1"][0].pop(), "d_f.*W1.*rectangular"),
    (lambda d: d["networks"]["k_c"]["W2"].__setitem__(0, 1e999), "k_c.*W2.*non-finite"),
    (lambda d: d["info"].update(deep=functools.reduce(lambda a, _: [a], range(40), [])),
     "nested more than"),
])
def test_bad_weights_files_are_one_line_errors(tmp_path, capsys, change, message):
    d = surrogate_to_dict(random_surrogate())
    change(d)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(d).replace("Infinity", "1e999"))
    with pytest.raises(InputError, match=message):
        load_weights(path)
    code = main(["predict", "--weights", str(path), "--E", "1e8", "--rho", "1800",
                 "--nu", "0.3", "--beta", "5e-4"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and str(path) in err[0]


def test_a_folder_as_weights_file_is_one_line(tmp_path, capsys):
    code = main(["predict", "--weights", str(tmp_path), "--E", "1e8", "--rho", "1800",
                 "--nu", "0.3", "--beta", "5e-4"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "is a folder" in err


def test_output_scales_follow_the_paper_unless_the_data_need_others():
    Y = np.array([[150, 36e6, 73e3, 12e6, -8e3], [200, 90e6, 200e3, 40e6, -30e3]])
    off, sc, why = choose_output_scales(Y)
    assert np.array_equal(sc, [260, 120e6, 350e3, 60e6, -50e3]) and not off.any()
    Y2 = Y.copy()
    Y2[1, 0] = 400.0      # beyond the paper's 260 kg
    Y2[0, 4] = 2e3        # d_c of both signs
    off, sc, why = choose_output_scales(Y2)
    assert sc[0] == 500.0 and "beyond" in why[0]  # 400 / 0.8
    t = (Y2[:, 4] - off[4]) / sc[4]
    assert np.all((t > 0) & (t < 1)) and "both signs" in why[4]


def test_sensitivities_match_finite_differences():
    # definitions: S = d ln|p| / d ln s (elasticity), R = (dp/ds)·Δs/Δp (over the range)
    model = random_surrogate(3)
    res = sensitivity_at(model, SOILS)
    h = 1e-5
    S = np.zeros((len(SOILS), 5, 4))
    G = np.zeros((len(SOILS), 5, 4))
    for k in range(4):
        up, down = SOILS.copy(), SOILS.copy()
        up[:, k] *= np.exp(h)
        down[:, k] *= np.exp(-h)
        pu, pd = model.predict(up), model.predict(down)
        S[:, :, k] = (np.log(np.abs(pu)) - np.log(np.abs(pd))) / (2 * h)
        G[:, :, k] = (pu - pd) / (up[:, k] - down[:, k])[:, None]
    np.testing.assert_allclose(res.elasticity, S.mean(axis=0), rtol=1e-5, atol=1e-8)
    width = model.training_range[:, 1] - model.training_range[:, 0]
    spread = np.ptp(model.predict(SOILS), axis=0)
    R = (G * width / spread[:, None]).mean(axis=0)
    np.testing.assert_allclose(res.over_range, R, rtol=1e-5, atol=1e-8)
    np.testing.assert_allclose(res.share.sum(axis=1), 1.0, rtol=1e-12)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A small stand-in dataset and networks trained on it through the CLI."""
    d = tmp_path_factory.mktemp("train")
    data = d / "train.csv"
    sweep(data, 80, settings=SETTINGS, workers=1, seed=11,
          compute=functools.partial(calibrate_soil, spectra_fn=standin_spectra))
    weights = d / "w.json"
    code = main(["train", str(data), "-o", str(weights), "--hidden", "10", "--max-iter", "400",
                 "--restarts", "1", "--export-matrices", str(d / "mat"),
                 "--sensitivity-plot", str(d / "fig9.png")])
    assert code == 0
    return d, data, weights


def test_train_command_writes_weights_matrices_and_figure(trained, capsys):
    d, _, weights = trained
    w = json.loads(weights.read_text())
    assert w["format"] == "clmfit-surrogate-weights" and w["info"]["stand_in"] is True
    assert w["info"]["training"]["seed"] == 0
    assert len(w["info"]["dataset"]["sha256"]) == 64
    assert set(w["info"]["validation"]) == set(PARAMETER_NAMES)
    # the stand-in laws are smooth: even a short training is within a few percent (medians
    # measured 0.16-0.69 % under four OpenBLAS kernels, so 3 % holds on any of them)
    assert all(v["median"] < 0.03 for v in w["info"]["validation"].values())
    assert (d / "fig9.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(list((d / "mat").glob("W*_*.csv"))) == 10


def test_predict_one_soil_csv_and_json(trained, tmp_path, capsys):
    weights = trained[2]
    model = load_weights(weights)
    code = main(["predict", "--weights", str(weights), "--E", "160e6", "--rho", "1600",
                 "--nu", "0.3", "--beta", "4e-4", "--json", str(tmp_path / "p.json")])
    out = capsys.readouterr()
    assert code == 0 and "k_f" in out.out and "MN/m" in out.out and "spacing_m=0.6" in out.out
    p = json.loads((tmp_path / "p.json").read_text())["parameters"]
    expect = model.predict([[160e6, 1600, 0.3, 4e-4]])[0]
    assert [p[k] for k in PARAMETER_NAMES] == pytest.approx(expect, rel=1e-12)

    soils = tmp_path / "soils.csv"
    soils.write_text("name,E_pa,rho_kgm3,nu,beta_s\na,160e6,1600,0.3,4e-4\nb,5e8,1800,0.3,4e-4\n")
    code = main(["predict", "--weights", str(weights), "--csv", str(soils),
                 "-o", str(tmp_path / "params.csv")])
    err = capsys.readouterr().err
    assert code == 0 and "1 soil(s) outside the training range in E_pa" in err
    lines = (tmp_path / "params.csv").read_text(encoding="utf-8").splitlines()
    assert lines[0].startswith("# provenance: ")  # then the table
    rows = list(csv.DictReader(lines[1:]))
    assert [r["name"] for r in rows] == ["a", "b"]
    assert float(rows[0]["k_f"]) == pytest.approx(expect[1], rel=1e-9)


@pytest.mark.parametrize("argv, message", [
    (["--E=-1e8", "--rho", "1600", "--nu", "0.3", "--beta", "4e-4"], "--E = -1e+08 Pa: expected"),
    (["--E", "1e8", "--rho", "1600", "--nu", "0.5", "--beta", "4e-4"],
     "--nu = 0.5: expected [0, 0.495]"),
    (["--E", "1e8", "--rho", "1600", "--nu", "0.3"], "missing --beta"),
])
def test_non_physical_or_incomplete_soils_exit_2(trained, capsys, argv, message):
    code = main(["predict", "--weights", str(trained[2]), *argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and message in err[0]


def test_predict_csv_with_missing_column_exits_2(trained, tmp_path, capsys):
    bad = tmp_path / "s.csv"
    bad.write_text("E_pa,rho_kgm3,nu\n1e8,1600,0.3\n")
    assert main(["predict", "--weights", str(trained[2]), "--csv", str(bad)]) == 2
    assert "missing column(s) beta_s" in capsys.readouterr().err


def test_table1_comparison_layout_and_differences(trained):
    from surrogate_standin import standin_parameters

    from clmfit.surrogate.compare import TABLE1_SOIL, compare, comparison_table

    model = load_weights(trained[2])
    cmp = compare(model, spectra_fn=standin_spectra)  # settings: those recorded in the weights
    # the direct route calibrates exact chain spectra: it returns the stand-in's parameters
    truth = standin_parameters(*TABLE1_SOIL).as_array()
    np.testing.assert_allclose(cmp.direct.as_array(), truth, rtol=1e-9)
    net = model.predict([TABLE1_SOIL])[0]
    np.testing.assert_allclose(cmp.network.as_array(), net, rtol=1e-12)
    rel = np.array(list(cmp.relative_difference.values()))
    np.testing.assert_allclose(rel, (net - truth) / np.abs(truth), rtol=1e-6, atol=1e-12)
    text = comparison_table(cmp)
    assert "146.78" in text and "-8.62" in text and "Relative difference" in text
    md = comparison_table(cmp, markdown=True)
    assert md.count("\n| ") == 6  # header + 5 rows (direct, networks, difference, 2 of paper)


def test_sensitivity_command_prints_and_plots(trained, tmp_path, capsys):
    png = tmp_path / "fig9.png"
    code = main(["sensitivity", "--weights", str(trained[2]), "--samples", "300",
                 "--plot", str(png)])
    out = capsys.readouterr().out
    assert code == 0 and png.read_bytes()[:4] == b"\x89PNG"
    rows = [ln.split() for ln in out.splitlines() if ln.strip().split(" ")[0] in PARAMETER_NAMES]
    assert [r[0] for r in rows] == list(PARAMETER_NAMES)
    # stand-in laws: k_f = c·E/(1 − ν²) exactly, so the elasticity of k_f to E is 1 (the short
    # training gives 0.988-0.999 under four OpenBLAS kernels)
    assert float(rows[1][4]) == pytest.approx(1.0, abs=0.1)
    # every column has a heading, over its numbers: R, its share and the elasticity S
    lines = out.splitlines()
    head = next(i for i, ln in enumerate(lines) if ln.split() == list(INPUT_NAMES))
    assert lines[head + 1].split() == ["R", "share", "S"] * 4
    row = lines[head + 3]  # k_f
    for word in ("R", "share", "S"):  # each heading ends where its numbers end
        end = [m.end() for m in re.finditer(rf"\b{word}\b", lines[head + 1])]
        assert all(row[e - 1] in "0123456789%]" for e in end), (word, row)


@pytest.mark.parametrize(
    ("args", "expected"),
    [(["--samples", "0"], "--samples 0: expected an integer from 1 to"),
     (["--weights", "{bad}"], "not a clmfit weights file"),
     (["--samples", "50", "--plot", "{tmp}/no/such/fig9.png"], "does not exist")],
)
def test_sensitivity_command_bad_input(tmp_path, capsys, args, expected):
    bad = tmp_path / "w.json"
    bad.write_text('{"format": "something else"}')
    argv = [a.replace("{bad}", str(bad)).replace("{tmp}", str(tmp_path)) for a in args]
    assert main(["sensitivity", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and expected in err and "Traceback" not in err


def test_error_summary_percentiles_and_zero_references():
    from clmfit.surrogate.training import error_summary

    ref = np.ones((101, 5))
    pred = ref * (1 + np.linspace(0, 0.1, 101))[:, None]  # errors 0, 0.001, ..., 0.1
    ref[0, 0] = 0.0  # m_f held at its constraint for one soil
    ref[1, 0] = 1e-4  # ... and at it up to the solver's tolerance for another
    s = error_summary(pred, ref)
    assert s["k_f"]["median"] == pytest.approx(0.05) and s["k_f"]["p95"] == pytest.approx(0.095)
    assert s["m_f"]["n"] == 99 and s["m_f"]["near_zero"] == 2
    assert s["m_f"]["max_abs_error_near_zero"] == pytest.approx(max(1.0 - 0.0, 1.001 - 1e-4))
    r2 = np.array([[1.0] * 5, [3.0] * 5])
    s2 = error_summary(r2 + np.array([[0.1], [-0.1]]), r2)  # rms error 0.1 over a range of 2
    assert s2["d_c"]["rms_over_range"] == pytest.approx(0.05)


def test_constraint_check_of_predictions():
    from clmfit.surrogate.predictor import violates_constraints

    ok = [150, 36e6, 73e3, 12e6, -8e3]
    assert not violates_constraints([ok]).any()
    bad = np.array([ok] * 3, float)
    bad[0, 3] = -9.1e6   # k_f + 4 k_c < 0
    bad[1, 4] = -18.3e3  # d_f + 4 d_c < 0
    bad[2, 0] = -1.0     # m_f < 0
    assert violates_constraints(bad).all()


def test_predict_csv_with_a_non_physical_soil_exits_2(trained, tmp_path, capsys):
    bad = tmp_path / "s.csv"
    bad.write_text("E_pa,rho_kgm3,nu,beta_s\n1e8,1600,0.3,4e-4\n1e8,-5,0.3,4e-4\n")
    assert main(["predict", "--weights", str(trained[2]), "--csv", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{bad}: line 3: column rho_kgm3: rho = -5 kg/m^3: expected" in err[0]


def clipped_surrogate():
    """random_surrogate with m_f = max(0, -150 + 260 y): negative for part of the soils."""
    m = random_surrogate(4)
    return Surrogate(m.networks, m.input_scales, [-150, 0, 0, 0, 1e3], m.output_scales,
                     m.training_range, m.info, clip_at_zero=(True, False, False, False, False))


def test_clipped_output_its_gradient_and_weights_file(tmp_path):
    model = clipped_surrogate()
    rng = np.random.default_rng(5)
    soils = np.column_stack([rng.uniform(20e6, 400e6, 200), rng.uniform(1400, 2600, 200),
                             rng.uniform(0.2, 0.45, 200), rng.uniform(1e-4, 1.3e-3, 200)])
    raw, clipped = model.predict(soils, clip=False), model.predict(soils)
    neg = raw[:, 0] < 0
    assert 10 < neg.sum() < 190  # both sides of the kink are sampled
    np.testing.assert_array_equal(clipped[:, 0], np.maximum(raw[:, 0], 0))
    np.testing.assert_array_equal(clipped[:, 1:], raw[:, 1:])
    values, grads = model.gradient(soils)
    np.testing.assert_allclose(values, clipped, rtol=1e-12)  # another evaluation order
    assert np.all(values[neg, 0] == 0)
    assert not grads[neg, 0].any() and np.all(np.abs(grads[~neg, 0]).sum(axis=1) > 0)
    # central differences of the clipped prediction, away from the kink (|raw| > 1 kg)
    far = np.abs(raw[:, 0]) > 1.0
    for k in range(4):
        step = 1e-7 * soils[:, k]
        up, down = soils.copy(), soils.copy()
        up[:, k] += step
        down[:, k] -= step
        fd = (model.predict(up)[:, 0] - model.predict(down)[:, 0]) / (2 * step)
        np.testing.assert_allclose(grads[far, 0, k], fd[far], rtol=1e-5,
                                   atol=1e-7 * np.abs(grads[:, 0, k]).max())
    path = tmp_path / "w.json"
    save_weights(path, model)
    d = json.loads(path.read_text())
    assert d["version"] == 2 and d["networks"]["m_f"]["clip_at_zero"] is True
    assert "max(0, m_f_unc)" in d["networks"]["m_f"]["why"]
    assert d["networks"]["k_f"]["clip_at_zero"] is False
    assert np.array_equal(load_weights(path).predict(soils), clipped)
    # a version 1 file (no clip_at_zero) is read as unclipped
    d["version"] = 1
    for nd in d["networks"].values():
        nd.pop("clip_at_zero")
    path.write_text(json.dumps(d))
    assert np.array_equal(load_weights(path).predict(soils), raw)
    export_matrices(model, tmp_path / "mat")
    md = (tmp_path / "mat" / "matrices.md").read_text()
    assert md.count("(SI), then max(0, .)") == 1
    assert "## m_f: offset -150, scale 260 (SI), then" in md


def test_mass_network_trained_on_the_released_fit_predicts_zeros_exactly():
    """Synthetic data with the structure of the fit: m_f = max(0, m_f_unc), m_f_unc smooth.

    m_f_unc = 60 - 100 (E / 160 MPa) kg (-190..+47.5 kg over the range) crosses zero at
    E = 96 MPa. What is claimed, independently of the optimiser's floating-point trajectory
    (which differs between BLAS kernels): the network's target is m_f_unc (its recorded
    training loss is that of m_f_unc), the clip is exact (prediction = max(0, raw output)), and
    on unseen soils the raw output is within a bound of m_f_unc, so that the prediction is 0
    wherever m_f_unc is below minus that bound and positive wherever it is above it.
    """
    from surrogate_standin import standin_parameters

    from clmfit.surrogate.sampling import SoilRanges, sample_soils
    from clmfit.surrogate.training import split_indices, train_surrogate

    soils = sample_soils(150, SoilRanges(), seed=7)
    P = np.array([standin_parameters(*s).as_array() for s in soils])
    unc = 60 - 100 * soils[:, 0] / 160e6
    P[:, 0] = np.maximum(unc, 0)
    # H = 3 and 1000 iterations: converged on this easy target (held-out rms 0.08-0.09 kg,
    # max 0.34-0.37 kg under the SkylakeX, Haswell, Sandybridge and Nehalem kernels)
    model = train_surrogate(soils, P, m_f_unc=unc, hidden=3, max_iter=1000, restarts=1)
    assert model.clip_at_zero == (True, False, False, False, False)
    assert model.output_offsets[0] < unc.min()  # the offset covers the negative values
    net = model.info["training"]["networks"]["m_f"]
    assert net["target"] == "m_f_unc" and net["clip_at_zero"] is True
    # the recorded training loss is that of m_f_unc (to rounding), not of the clipped m_f
    train, _ = split_indices(len(soils), 0.2, 0)
    raw_train = model.predict(soils[train], clip=False)[:, 0]
    rms_train = np.sqrt(net["train_loss"]) * abs(model.output_scales[0])
    assert np.sqrt(np.mean((raw_train - unc[train]) ** 2)) == pytest.approx(rms_train, rel=1e-9)
    assert np.sqrt(np.mean((raw_train - P[train, 0]) ** 2)) > 10 * rms_train

    test = sample_soils(100, SoilRanges(), seed=8)
    unc_t = 60 - 100 * test[:, 0] / 160e6
    raw, pred = model.predict(test, clip=False)[:, 0], model.predict(test)[:, 0]
    np.testing.assert_array_equal(pred, np.maximum(raw, 0.0))  # the clip is exact
    assert np.all(pred[raw < 0] == 0) and (raw < 0).sum() > 10 and (raw > 0).sum() > 10
    # accuracy: 2 % of m_f_unc's range (4.8 kg, ~13x the largest error measured), and the
    # held-out rms within 3x the model's own recorded training rms (measured 1.0-1.5x)
    bound = 0.02 * np.ptp(unc)
    err = raw - unc_t
    assert np.abs(err).max() < bound
    assert np.sqrt(np.mean(err**2)) < 3 * rms_train
    assert np.all(pred[unc_t < -bound] == 0) and np.all(pred[unc_t > bound] > 0)
    np.testing.assert_allclose(pred[unc_t > bound], unc_t[unc_t > bound], rtol=0, atol=bound)

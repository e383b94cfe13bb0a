"""Extended CLM files at the edges: a chain with no couplings, poles beyond a soil's range, a
spectra cell no soil has, a chain that is passive but unstable on the finite track.

References: the Lysmer foundation of the same m_f, k_f, d_f (the K = 0 chain without poles is
that foundation, element for element).
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest

import clmfit
from clmfit.cli import main
from clmfit.extended.finite import banded, below
from clmfit.extended.fit_core import CHECK_BAND_RAD_S
from clmfit.extended.model import ExtendedCLM
from clmfit.extended.passivity import passivity_violation
from clmfit.run.fe import assemble_track

ROOT = Path(__file__).resolve().parents[1]
TABLE1 = ROOT / "datasets" / "table1_soil.csv"
RUN = ["--sleepers", "24", "--speed", "300", "-q"]
#: The paper's Table 1 m_f [kg], k_f [N/m], d_f [N s/m]: the default lysmer foundation.
TABLE1_LYSMER = {"m_f": 146.78, "k": 36.24e6, "d": 73.56e3}


def _write(path: Path, m_f: float, poles: list, terms: list) -> Path:
    path.write_text(json.dumps({"model": "clm-extended",
                                "parameters": {"m_f": m_f, "poles": poles, "terms": terms}}))
    return path


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_a_k0_chain_runs_as_the_lysmer_foundation(tmp_path):
    # K = 0 (an extended Lysmer): each foundation on its own spring and dashpot to ground
    x = _write(tmp_path / "k0.json", TABLE1_LYSMER["m_f"], [],
               [{"k": TABLE1_LYSMER["k"], "d": TABLE1_LYSMER["d"]}])
    assert main(["simulate", "--foundation", "clm-extended", "--params", str(x), *RUN,
                 "--json", str(tmp_path / "x.json")]) == 0
    assert main(["simulate", "--foundation", "lysmer", *RUN,
                 "--json", str(tmp_path / "l.json")]) == 0
    ext, ref = (json.loads((tmp_path / n).read_text()) for n in ("x.json", "l.json"))
    # the same matrices stepped by the same scheme: equal to round-off (measured 2e-14)
    for key in ("max_rail_deflection_down_m", "max_contact_force_n"):
        assert ext[key] == pytest.approx(ref[key], rel=1e-10)


def test_a_chain_without_dashpots_or_poles_runs(tmp_path):
    # no C entries from the chain at all (it was an internal error assembling them)
    x = _write(tmp_path / "lossless.json", TABLE1_LYSMER["m_f"], [],
               [{"k": TABLE1_LYSMER["k"], "d": 0.0}, {"k": 1e6, "d": 0.0}])
    assert main(["simulate", "--foundation", "clm-extended", "--params", str(x), *RUN]) == 0


@pytest.mark.parametrize("pole", [{"re": -1e300, "im": 0.0}, {"re": -1e-300, "im": 0.0},
                                  {"re": -1.0, "im": 1e300}])
@pytest.mark.parametrize("command", ["simulate", "receptance"])
def test_poles_far_beyond_a_soils_range_are_one_line_and_exit_2(pole, command, tmp_path,
                                                                 capsys):
    names = ["maxwell[0]"] if pole["im"] == 0 else ["pair[0]'", "pair[0]''"]
    x = _write(tmp_path / "poles.json", TABLE1_LYSMER["m_f"], [pole],
               [{"k": TABLE1_LYSMER["k"], "d": TABLE1_LYSMER["d"], **dict.fromkeys(names, 1e6)}])
    out = tmp_path / "never.csv"
    extra = RUN if command == "simulate" else []
    assert main([command, "--foundation", "clm-extended", "--params", str(x), *extra,
                 "-o", str(out)]) == 2
    line = _one_line_error(capsys)
    assert "poles.json" in line and "expected |a| from 1e-06 to 1e+09 rad/s" in line
    assert not out.exists()


def test_calibrate_extended_refuses_a_spectra_cell_of_1e300(tmp_path, capsys):
    lines = TABLE1.read_text().splitlines()
    i = next(n for n, line in enumerate(lines) if line.startswith("10,0,"))
    cells = lines[i].split(",")
    cells[2] = "1e300"  # uz_re of the loaded sleeper at 10 Hz
    lines[i] = ",".join(cells)
    bad = tmp_path / "huge.csv"
    bad.write_text("\n".join(lines) + "\n")
    out = tmp_path / "never.json"
    assert main(["calibrate", str(bad), "--extended", "-o", str(out)]) == 2
    line = _one_line_error(capsys)
    assert "huge.csv" in line and "at 10 Hz" in line and "a soil can have" in line
    assert not out.exists()


#: A K = 3 chain whose Floquet symbol Σ_k g_k(θ) y_k has its minimum 0 (times 1e9, with 0.5 %
#: of S added to y_0: passive as an infinite chain) but whose matrix on a finite track with free
#: ends has an eigenvalue of −7 % of S, a mode at the ends: as stiffnesses [N/m], it ran to a
#: contact force of 3.7e41 N with exit 0.
END_MODE = np.array([0.3107015, -0.84433044, 1.26965251, 0.79492587])


def _end_mode_chain(which: str) -> ExtendedCLM:
    s = abs(END_MODE[0]) + 4 * np.abs(END_MODE[1:]).sum()
    y = (END_MODE + np.array([0.005 * s, 0, 0, 0])) * 1e9
    c = np.zeros((4, 2))
    if which == "stiffness":
        c[:, 0], c[0, 1] = y, TABLE1_LYSMER["d"]
    else:  # the same pattern as dashpots [N s/m], on the Table 1 spring
        c[:, 1], c[0, 0] = y * 1e-4, TABLE1_LYSMER["k"]
    return ExtendedCLM(TABLE1_LYSMER["m_f"], np.zeros(0, dtype=complex), c)


@pytest.mark.parametrize("which, matrix", [("stiffness", "static stiffness"),
                                           ("damping", "damping lim Im P_n/omega")])
def test_a_chain_passive_in_theta_but_not_on_the_finite_track_is_refused(which, matrix,
                                                                          tmp_path, capsys):
    model = _end_mode_chain(which)
    assert passivity_violation(model, CHECK_BAND_RAD_S) is None
    # the finite track's own matrices: on the foundation dofs, K is k_b I plus the chain's
    # static matrix (C: d_b I plus its dashpots), which has a negative eigenvalue
    fe = assemble_track(clmfit.TrackParameters(), "clm-extended", model, n_sleepers=24)
    f = fe.foundation_dof
    mat, ballast = (fe.K, fe.track.k_b) if which == "stiffness" else (fe.C, fe.track.d_b)
    chain = mat[np.ix_(f, f)].toarray() - ballast * np.eye(f.size)
    col = 0 if which == "stiffness" else 1
    assert np.linalg.eigvalsh(chain).min() < -0.05 * np.abs(model.coefficients[:, col]).sum()
    x = tmp_path / "ends.json"
    x.write_text(json.dumps({"model": "clm-extended", "parameters": model.as_dict()}))
    out = tmp_path / "never.json"
    code = main(["simulate", "--foundation", "clm-extended", "--params", str(x), *RUN,
                 "--json", str(out)])
    assert code == 2 and not out.exists()
    line = _one_line_error(capsys)
    assert "ends.json" in line and "not on 24 sleepers with free ends" in line
    assert matrix in line
    # the mode is at the ends (it is doubly degenerate: one at each end)
    j = int(re.search(r"mode largest at sleeper (\d+) of 24", line).group(1))
    assert min(j - 1, 24 - j) <= 3


@pytest.mark.parametrize("n", [3, 8, 24, 77])
def test_the_finite_chain_matrix_and_its_decision_are_exact(n):
    # banded() is the foundation block of the assembled track (static: k_b I + P_n(0)), and
    # below() decides λ_min < floor as a dense eigenvalue solver does
    rng = np.random.default_rng(n)
    c = np.zeros((5, 2))
    c[:, 0] = rng.uniform(1e6, 1e7, size=5)
    model = ExtendedCLM(100.0, np.zeros(0, dtype=complex), c)
    fe = assemble_track(clmfit.TrackParameters(), "clm-extended", model, n_sleepers=n)
    f = fe.foundation_dof
    A = _dense(banded(c[:, 0], n))
    assert np.allclose(fe.K[np.ix_(f, f)].toarray() - fe.track.k_b * np.eye(n), A,
                       rtol=1e-12, atol=1e-12 * c.max())
    Y = rng.normal(size=(40, 5))
    lam = np.array([np.linalg.eigvalsh(_dense(banded(y, n))).min() for y in Y])
    for floor in (lam - 1e-6 * np.abs(lam), lam + 1e-6 * np.abs(lam), np.zeros(40)):
        assert np.array_equal(below(Y, n, floor), lam < floor)


def _dense(ab) -> np.ndarray:
    """The symmetric matrix of lower banded storage ab."""
    n = ab.shape[1]
    A = np.diag(ab[0])
    for k in range(1, ab.shape[0]):
        A += np.diag(ab[k, :n - k], -k) + np.diag(ab[k, :n - k], k)
    return A


def test_a_run_that_blows_up_anyway_is_refused_not_written(tmp_path, capsys, monkeypatch):
    # the finite-track check switched off, the end-mode chain runs to a contact force of
    # ~1e41 N (the fuzzing's case): the results are refused in one line, nothing written
    import clmfit.run.runs as runs

    monkeypatch.setattr(runs, "check_extended_tracks", lambda cases, n: None)
    x = tmp_path / "ends.json"
    x.write_text(json.dumps({"model": "clm-extended",
                             "parameters": _end_mode_chain("stiffness").as_dict()}))
    out, csv = tmp_path / "never.json", tmp_path / "never.csv"
    code = main(["simulate", "--foundation", "clm-extended", "--params", str(x), *RUN,
                 "--json", str(out), "-o", str(csv)])
    line = _one_line_error(capsys)
    assert code == 2 and not out.exists() and not csv.exists()
    assert "clm-extended" in line and "static load" in line and "beyond the 20 x" in line


def test_an_ordinary_run_is_well_within_the_plausible_bounds(tmp_path):
    # the paper's CLM track at 300 km/h: contact force 1.01 x static, deflection 1.03 x
    from clmfit.run.plausibility import DEFLECTION_FACTOR, FORCE_FACTOR

    assert main(["simulate", *RUN, "--json", str(tmp_path / "r.json")]) == 0
    doc = json.loads((tmp_path / "r.json").read_text())
    assert doc["contact_force_ratio"] < FORCE_FACTOR / 10
    assert doc["dynamic_amplification"] < DEFLECTION_FACTOR / 10

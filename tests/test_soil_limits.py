"""``clmfit soil``: unit slips, unbounded sizes and degenerate results are refused up front.

Every case goes through ``clmfit.cli.main``; the refused ones must give exit code 2, one line on
stderr naming the culprit, and no output file. The accepted ones use a few frequencies and
receivers so the file stays fast.
"""

import numpy as np
import pytest

import clmfit.cli.soil as cli_soil
import clmfit.soil.solver as solver
from clmfit.cli import main
from clmfit.errors import SolverError
from clmfit.io import read_spectra
from clmfit.soil import FoundationGeometry, SoilProfile, foundation_spectra
from clmfit.soil.cost import MAX_SECONDS, estimate_cost

SOIL = ["--E", "160e6", "--rho", "1600", "--nu", "0.3", "--beta", "4e-4"]
FAST = ["--n", "2", "--fmin", "10", "--fmax", "30", "--df", "10"]
HEADER = "thickness_m,E_pa,rho_kgm3,nu,beta_s\n"


def refused(tmp_path, capsys, argv, *words):
    out = tmp_path / "s.csv"
    code = main(["soil", *argv, "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and "error" in err, err
    for word in words:
        assert word in err, (word, err)
    assert not out.exists()
    assert not list(tmp_path.glob("*.tmp*"))
    return err


@pytest.mark.parametrize(("argv", "words"), [
    (["--E", "160", "--rho", "1600", "--nu", "0.3", "--beta", "4e-4"],
     ("--E = 160 Pa", "did you mean 1.6e+08")),
    (["--E", "160e6", "--rho", "1.6", "--nu", "0.3", "--beta", "4e-4"],
     ("--rho = 1.6", "did you mean 1600")),
    (["--E", "160e6", "--rho", "1600", "--nu", "0.3", "--beta", "0.4"],
     ("--beta = 0.4", "did you mean 0.0004")),
    (["--E", "160e6", "--rho", "1600", "--nu", "0.3", "--xi", "3"], ("--xi = 3",)),
    (["--E", "160e6", "--rho", "1600", "--nu", "0.5", "--beta", "4e-4"], ("--nu = 0.5",)),
    (["--E", "nan", "--rho", "1600", "--nu", "0.3", "--beta", "4e-4"], ("--E", "finite")),
])
def test_unit_slips_are_refused_before_any_work_naming_the_option(tmp_path, capsys, argv,
                                                                    words):
    err = refused(tmp_path, capsys, [*argv, *FAST], *words)
    assert "soil:" not in err.split("error:")[1]  # no "soil: E_pa" left from a rewrite


def test_a_profile_row_is_checked_naming_file_line_and_column(tmp_path, capsys):
    prof = tmp_path / "layers.csv"
    prof.write_text(f"# soft over stiff\n{HEADER}2.0,60e6,1800,0.35,4e-4\n,160,1900,0.3,4e-4\n")
    refused(tmp_path, capsys, ["--profile", str(prof), *FAST],
            "layers.csv: line 4: E_pa = 160 Pa", "did you mean 1.6e+08")


def test_a_hysteretic_profile_checks_xi_not_beta(tmp_path, capsys):
    prof = tmp_path / "layers.csv"
    prof.write_text("thickness_m,E_pa,rho_kgm3,nu,xi\n,160e6,1900,0.3,0\n")
    refused(tmp_path, capsys, ["--profile", str(prof), *FAST], "line 2: xi = 0", "damping > 0")


def test_too_many_layers_are_refused_naming_the_file(tmp_path, capsys):
    prof = tmp_path / "layers.csv"
    prof.write_text(HEADER + "0.5,60e6,1800,0.35,4e-4\n" * 60 + ",160e6,1900,0.3,4e-4\n")
    refused(tmp_path, capsys, ["--profile", str(prof), *FAST], "layers.csv", "at most 50")


@pytest.mark.parametrize(("argv", "words"), [
    (["--n", "100000"], ("--n = 100000", "1 to 1000")),
    (["--n", "1000000000000"], ("--n",)),
    (["--spacing", "1e-12", "--patch-x", "1e-13"], ("--spacing = 1e-12 m",)),
    (["--spacing", "3e8"], ("--spacing = 3e+08 m", "0.1 to 5 m")),
    (["--patch-x", "1e6"], ("--patch-x = 1e+06 m",)),
    (["--patch-y", "inf"], ("--patch-y",)),
    (["--df", "1e-12"], ("--df 1e-12", "9e+12 frequencies", "at most 10000")),
    (["--df", "1e-320"], ("--df 9.99989e-321", "inf frequencies")),
    (["--df", "0.0009"], ("--df 0.0009", "10001 frequencies", "at most 10000")),
    (["--fmax", "1e300"], ("--fmax 1e+300",)),
    (["--fmin", "1e-300", "--fmax", "1e-300"], ("--fmin 1e-300",)),
])
def test_sizes_beyond_their_documented_limit_are_refused(tmp_path, capsys, argv, words):
    refused(tmp_path, capsys, [*SOIL, "--n", "2", "--fmin", "1", "--fmax", "10", *argv], *words)


@pytest.mark.parametrize("argv", [
    ["--n", "1000", "--spacing", "5", "--patch-y", "40"],  # a 10 km row of foundations
    ["--E", "5e6", "--rho", "2800", "--nu", "0.3", "--beta", "4e-4", "--fmax", "6000"],
])
def test_a_valid_input_far_too_costly_is_refused_with_the_estimate(tmp_path, capsys, argv):
    # Later options win, so the soil of SOIL can be replaced.
    err = refused(tmp_path, capsys, [*SOIL, *argv], "would take ~", "GiB", "the limits are")
    assert "set by the shear wavelength" in err


def test_a_1_mm_top_layer_is_refused_with_the_estimate_naming_the_layer(tmp_path, capsys):
    prof = tmp_path / "layers.csv"
    prof.write_text(f"{HEADER}0.001,60e6,1800,0.35,4e-4\n,160e6,1900,0.3,4e-4\n")
    refused(tmp_path, capsys, ["--profile", str(prof)], "would take ~", "0.001 m top layer")


def test_a_vanishing_top_layer_is_refused_with_an_unbounded_estimate(tmp_path, capsys):
    prof = tmp_path / "layers.csv"
    prof.write_text(f"{HEADER}1e-300,60e6,1800,0.35,4e-4\n,160e6,1900,0.3,4e-4\n")
    refused(tmp_path, capsys, ["--profile", str(prof)], "would take an unbounded time")


def test_the_cost_model_puts_the_default_run_well_inside_the_limit():
    default = estimate_cost(SoilProfile.homogeneous(160e6, 1600, 0.3, 4e-4),
                            FoundationGeometry(), np.arange(1.0, 101.0))
    assert 0.01 < default.seconds < MAX_SECONDS / 100
    assert default.memory_bytes < 2**30


def test_a_long_run_prints_its_estimate_first_unless_quiet(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(cli_soil, "NOTICE_SECONDS", 0.0)
    out = tmp_path / "s.csv"
    assert main(["soil", *SOIL, *FAST, "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert err.startswith("clmfit soil: this run will take ~") and "quadrature nodes" in err
    assert main(["soil", *SOIL, *FAST, "-q", "-o", str(out)]) == 0
    assert "will take" not in capsys.readouterr().err


def test_nu_zero_is_accepted_with_a_warning_and_solved_exactly(tmp_path, capsys):
    # Static check at ν = 0 against the closed form in docs/design.md: for a point load far
    # from a small patch w = P(1 − ν²)/(πEr); ν = 0 is not a special case of the kernel.
    out = tmp_path / "s.csv"
    argv = ["soil", "--E", "160e6", "--rho", "1600", "--nu", "0", "--beta", "4e-4", "--n", "8",
            "--spacing", "0.6", "--patch-x", "0.05", "--patch-y", "0.05", "--fmin", "0.01",
            "--fmax", "0.03", "--df", "0.01", "-o", str(out)]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "warning: --nu = 0 is outside the typical range" in err and "RuntimeWarning" not in err
    s = read_spectra(out)
    r = 8 * 0.6
    assert s.at(8)[0].real == pytest.approx(1 / (np.pi * 160e6 * r), rel=5e-3)


@pytest.mark.parametrize(("band", "count"), [(("20", "20"), "1 frequency;"),
                                             (("20", "30"), "2 frequencies;")])
def test_fewer_frequencies_than_a_spectra_csv_needs_say_why(tmp_path, capsys, band, count):
    # The solver takes one frequency (the static tests use one); the file is for calibrate,
    # whose readers need three, so a one-frequency grid is refused with that reason, not with
    # "--fmin must be below --fmax".
    fmin, fmax = band
    err = refused(tmp_path, capsys, [*SOIL, "--n", "2", "--fmin", fmin, "--fmax", fmax,
                                     "--df", "10"], count, "at least 3", "five CLM parameters")
    assert "below" not in err


def test_the_library_solves_a_single_frequency():
    s = foundation_spectra(SoilProfile.homogeneous(160e6, 1600, 0.3, 4e-4),
                           FoundationGeometry(n=2), [20.0])
    assert s.freq_hz.tolist() == [20.0] and np.all(np.isfinite(s.X))


def test_output_to_stdout_and_summary_to_stderr(tmp_path, capsys):
    assert main(["soil", *SOIL, *FAST, "-o", "-"]) == 0
    cap = capsys.readouterr()
    assert cap.out.startswith("# clmfit-spectra: 1") and "freq_hz,x_m,uz_re,uz_im" in cap.out
    assert "standard output: 3 frequencies 10-30 Hz x 5 foundations" in cap.err
    assert not (tmp_path / "-").exists()


@pytest.mark.parametrize("where", ["folder", "nodir/s.csv"])
def test_output_is_checked_before_the_computation(tmp_path, capsys, monkeypatch, where):
    def never(*args, **kwargs):
        raise AssertionError("the solver ran before -o was checked")

    monkeypatch.setattr(cli_soil, "foundation_spectra", never)
    (tmp_path / "folder").mkdir()
    out = tmp_path / where
    assert main(["soil", *SOIL, *FAST, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "-o" in err and "Traceback" not in err, err
    assert not (tmp_path / "folder").is_file() and not list(tmp_path.rglob("*.csv"))


def test_output_onto_the_profile_is_refused(tmp_path, capsys):
    prof = tmp_path / "layers.csv"
    prof.write_text(f"{HEADER},160e6,1900,0.3,4e-4\n")
    assert main(["soil", "--profile", str(prof), *FAST, "-o", str(prof)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "input" in err
    assert prof.read_text() == f"{HEADER},160e6,1900,0.3,4e-4\n"


@pytest.mark.parametrize(("bad", "word"), [(np.nan, "not finite"), (np.inf, "not finite"),
                                           (0.0, "zero"), (1j, "not passive")])
def test_a_non_finite_or_degenerate_solve_is_a_solver_error_never_written(tmp_path, capsys,
                                                                          monkeypatch, bad,
                                                                          word):
    def broken(profile, geometry, omega, *args):
        return np.full((omega.size, geometry.n + 1), bad, dtype=complex)

    monkeypatch.setattr(solver, "_chunk", broken)
    out = tmp_path / "s.csv"
    assert main(["soil", *SOIL, *FAST, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and word in err and "10 Hz" in err, err
    assert not out.exists()


def test_check_result_accepts_the_solver_and_refuses_active_or_nan_results():
    s = foundation_spectra(SoilProfile.homogeneous(160e6, 1600, 0.3, 4e-4),
                           FoundationGeometry(n=2), [5.0, 50.0])
    X = s.X[:, 2:]
    solver.check_result(X, s.freq_hz)
    for broken in (np.conj(X), np.where(np.arange(3) == 1, np.nan, X), np.zeros_like(X)):
        with pytest.raises(SolverError):
            solver.check_result(broken, s.freq_hz)


def test_a_quadrature_that_cannot_converge_is_a_solver_error_within_seconds(tmp_path, capsys):
    # A very stiff crust on a very soft half-space, nearly static: the adaptive rule's work is
    # bounded (REFINE_BUDGET times its initial nodes), so it gives up quickly instead of
    # refining until memory runs out.
    prof = tmp_path / "layers.csv"
    prof.write_text(f"{HEADER}1,5e9,2500,0.2,1e-5\n,5e6,1800,0.45,1e-5\n")
    refused(tmp_path, capsys, ["--profile", str(prof), "--n", "3", "--fmin", "0.001",
                               "--fmax", "0.003", "--df", "0.001"], "did not converge")


def test_the_progress_bar_covers_the_geometric_table_then_the_frequencies(tmp_path,
                                                                          monkeypatch):
    calls = []

    class Recorder:
        def __init__(self, total, **kwargs):
            self.total = total

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

        def update(self, steps):
            calls.append(steps)

    monkeypatch.setattr(cli_soil, "Progress", Recorder)
    # A pitch no other test uses, so that the table is built (not cached) here.
    argv = ["soil", *SOIL, *FAST, "--spacing", "0.713", "-o", str(tmp_path / "s.csv")]
    assert main(argv) == 0
    assert sum(calls) == cli_soil.PROGRESS_STEPS and len(calls) >= 2
    assert all(c > 0 for c in calls)

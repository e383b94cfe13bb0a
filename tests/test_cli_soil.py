"""``clmfit soil`` end to end through ``main(argv)``, the layers.csv reader, and bad input."""

import math

import numpy as np
import pytest

from clmfit.cli import main
from clmfit.fit import fit_clm
from clmfit.io import read_profile, read_spectra
from clmfit.soil import FoundationGeometry, Layer, SoilProfile, foundation_spectra

SOIL = ["--E", "160e6", "--rho", "1600", "--nu", "0.30", "--beta", "4e-4"]
FAST = ["--n", "3", "--fmin", "5", "--fmax", "50", "--df", "5"]


def test_soil_writes_csv_v1_that_reads_back_and_calibrates(tmp_path, capsys):
    out = tmp_path / "spectra.csv"
    assert main(["soil", *SOIL, *FAST, "-o", str(out)]) == 0
    assert "10 frequencies 5-50 Hz x 7 foundations" in capsys.readouterr().out
    s = read_spectra(out)
    assert s.n == 3 and s.spacing_m == 0.6 and not s.mirrored
    np.testing.assert_allclose(s.freq_hz, np.arange(5.0, 51.0, 5.0))
    meta = s.metadata
    assert meta["clmfit-spectra"] == "1" and meta["E_pa"] == "1.6e+08" and meta["n"] == "3"
    for key in ("soil_profile", "damping_model", "method", "clmfit_version", "patch_x_m",
                "patch_y_m"):
        assert key in meta
    # The file holds what the library computes, to the 13 digits written.
    direct = foundation_spectra(SoilProfile.homogeneous(160e6, 1600, 0.3, 4e-4),
                                FoundationGeometry(n=3), s.freq_hz)
    np.testing.assert_allclose(s.X, direct.X, rtol=1e-11)
    result = fit_clm(s)
    assert result.parameters.k_f > 0 and result.n == 3
    assert main(["calibrate", str(out)]) == 0


def test_soil_with_profile_file(tmp_path):
    prof = tmp_path / "layers.csv"
    prof.write_text("# soft over stiff\nthickness_m,E_pa,rho_kgm3,nu,beta_s\n"
                    "2.0,50e6,1800,0.35,4e-4\n,300e6,2000,0.30,4e-4\n")
    out = tmp_path / "s.csv"
    assert main(["soil", "--profile", str(prof), *FAST, "-o", str(out)]) == 0
    s = read_spectra(out)
    assert s.metadata["soil_layers"] == "1" and "h=2 E=5e+07" in s.metadata["soil_profile"]


def test_read_profile_with_hysteretic_damping(tmp_path):
    prof = tmp_path / "layers.csv"
    prof.write_text("thickness_m,E_pa,rho_kgm3,nu,xi\n1.5,60e6,1800,0.35,0.03\n"
                    "3,120e6,1900,0.3,0.02\ninf,300e6,2000,0.3,0.02\n")
    p = read_profile(prof)
    assert p.damping == "hysteretic" and len(p.layers) == 3
    assert p.layers[0] == Layer(1.5, 60e6, 1800, 0.35, xi=0.03)
    assert math.isinf(p.layers[-1].thickness_m)


BAD = [
    (["--E", "0", "--rho", "1600", "--nu", "0.3", "--beta", "4e-4"], "--E"),
    (["--E", "-1e6", "--rho", "1600", "--nu", "0.3", "--beta", "4e-4"], "--E"),
    (["--E", "160e6", "--rho", "1600", "--nu", "0.5", "--beta", "4e-4"], "--nu"),
    (["--E", "160e6", "--rho", "1600", "--nu", "0.6", "--beta", "4e-4"], "--nu"),
    (["--E", "160e6", "--rho", "0", "--nu", "0.3", "--beta", "4e-4"], "--rho"),
    (["--E", "160e6", "--rho", "1600", "--nu", "0.3", "--beta", "-1e-4"], "--beta"),
    (["--E", "160e6", "--rho", "1600", "--nu", "0.3", "--xi", "-0.01"], "--xi"),
    (["--E", "160e6", "--rho", "1600", "--nu", "0.3"], "damping"),
    (["--E", "160e6", "--nu", "0.3", "--beta", "4e-4"], "--rho"),
    ([*SOIL, "--patch-x", "0.7"], "--patch-x"),
    ([*SOIL, "--n", "0"], "--n"),
    ([*SOIL, "--fmin", "50", "--fmax", "10"], "--fmin"),
    ([*SOIL, "--spacing", "-0.6"], "--spacing"),
]


@pytest.mark.parametrize(("argv", "word"), BAD)
def test_bad_options_give_one_line_and_exit_2(tmp_path, capsys, argv, word):
    out = tmp_path / "s.csv"
    assert main(["soil", *argv, "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "error" in err and word in err, err
    assert not out.exists()


@pytest.mark.parametrize(("text", "word"), [
    ("thickness_m,E_pa,rho_kgm3,nu,beta_s\n2.0,50e6,1800,0.35,4e-4\n3.0,300e6,2000,0.3,4e-4\n",
     "half-space"),
    ("thickness_m,E_pa,rho_kgm3,nu,beta_s\n,50e6,1800,0.35,4e-4\n,300e6,2000,0.3,4e-4\n",
     "half-space"),
    ("thickness_m,E_pa,rho_kgm3,nu,beta_s\n2.0,50e6,1800,0.6,4e-4\n,300e6,2000,0.3,4e-4\n",
     "nu"),
    ("thickness_m,E_pa,rho_kgm3,nu,beta_s\n-2.0,50e6,1800,0.3,4e-4\n,300e6,2000,0.3,4e-4\n",
     "thickness"),
    ("thickness_m,E_pa,rho_kgm3,nu\n,50e6,1800,0.3\n", "beta_s"),
    ("thickness_m,E_pa,rho_kgm3,nu,beta_s\n,abc,1800,0.3,4e-4\n", "E_pa"),
    ("thickness_m,E_pa,rho_kgm3,nu,beta_s\n", "no layers"),
])
def test_bad_profiles_give_one_line_and_exit_2(tmp_path, capsys, text, word):
    prof = tmp_path / "layers.csv"
    prof.write_text(text)
    assert main(["soil", "--profile", str(prof), "-o", str(tmp_path / "s.csv")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "layers.csv" in err and word in err, err


def test_zero_damping_is_refused_with_a_reason(tmp_path, capsys):
    argv = ["soil", "--E", "160e6", "--rho", "1600", "--nu", "0.3", "--beta", "0"]
    assert main([*argv, "-o", str(tmp_path / "s.csv")]) == 2
    assert "damping > 0" in capsys.readouterr().err

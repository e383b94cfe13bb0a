"""Inputs a user easily gets wrong: each gets a hint (a warning) or a refusal, never a silent
result (issue 24, section 4)."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import TABLE1, chain_spectra_by_quadrature

from clmfit import fit_clm, fit_clm_extended
from clmfit.cli import main
from clmfit.errors import ClmfitWarning, InputError
from clmfit.io import read_profile, write_spectra


@pytest.fixture(scope="module")
def chain():
    """Exact spectra of the Table 1 chain, 1–100 Hz, 2·15 + 1 foundations (symmetric)."""
    return chain_spectra_by_quadrature(TABLE1, np.arange(1.0, 101.0), n=15)


def test_frequencies_in_rad_per_s_in_a_spectra_csv_get_the_convert_hint(tmp_path, chain,
                                                                         capsys):
    # 2π × (1, 2, …, 100): the grid a run asked for in Hz and written in rad/s
    path = tmp_path / "rad.csv"
    write_spectra(path, dataclasses.replace(chain, freq_hz=2 * np.pi * chain.freq_hz))
    assert main(["calibrate", str(path)]) == 0
    err = capsys.readouterr().err
    assert "look like rad/s" in err and "column freq_hz" in err
    assert "clmfit convert" in err and "--freq-unit rad/s" in err


def test_frequencies_in_hz_get_no_unit_warning(tmp_path, chain, capsys):
    path = tmp_path / "hz.csv"
    write_spectra(path, chain)
    assert main(["calibrate", str(path)]) == 0
    assert "rad/s" not in capsys.readouterr().err


def _one_side_scaled(spectra, factor):
    X = spectra.X.copy()
    X[:, : spectra.n] *= factor
    return dataclasses.replace(spectra, X=X)


def test_spectra_whose_sides_differ_are_refused_with_a_hint(tmp_path, chain, capsys):
    # x < 0 at 70 % of x > 0: k_c would absorb the error; the refusal says what to check
    path = tmp_path / "lopsided.csv"
    write_spectra(path, _one_side_scaled(chain, 0.7))
    assert main(["calibrate", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "not symmetric" in err and "x_m" in err and "x >= 0" in err


def test_slightly_lopsided_spectra_calibrate_with_a_warning(chain):
    with pytest.warns(ClmfitWarning, match="not symmetric"):
        fit_clm(_one_side_scaled(chain, 0.95))


def test_symmetric_and_mirrored_spectra_calibrate_without_a_symmetry_warning(chain, recwarn):
    fit_clm(chain)
    fit_clm(chain.truncate(10))
    assert not [w for w in recwarn if "symmetric" in str(w.message)]


def test_extended_fit_refuses_lopsided_spectra(chain):
    with pytest.raises(InputError, match="not symmetric"):
        fit_clm_extended(_one_side_scaled(chain, 0.7), neighbours=1, order=0)


def test_a_vehicle_file_whose_axle_weighs_more_than_40_t_is_refused(tmp_path, capsys):
    # m_c = 90 t is inside m_c's own range, but the axle, g (m_c + m_b + m_w) = 918.216 kN, is
    # more than twice the heaviest heavy-haul axle (about 40 t)
    path = tmp_path / "vehicle.json"
    path.write_text(json.dumps({"m_c": 9e4, "m_b": 1.6e3, "m_w": 2e3, "k_1": 0.61e6,
                                "d_1": 2e4, "k_2": 1.05e6, "d_2": 5e3}))
    assert main(["simulate", "--vehicle", str(path), "-o", str(tmp_path / "run.csv")]) == 2
    err = capsys.readouterr().err
    assert "918.216 kN" in err and "20 to 400 kN" in err and str(path) in err
    assert not (tmp_path / "run.csv").exists()


@pytest.mark.parametrize("band", [["--fit-fmin", "10", "--fit-fmax", "12"],   # 3 frequencies
                                  ["--fit-fmin", "60", "--fit-fmax", "100"]])  # under an octave
def test_calibrate_extended_refuses_a_band_too_narrow_to_judge(tmp_path, chain, capsys, band):
    path = tmp_path / "s.csv"
    write_spectra(path, chain)
    out = tmp_path / "e.json"
    assert main(["calibrate", str(path), "--extended", *band, "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("clmfit calibrate: error: --fit-fmin") and "octave" in err
    assert "at least 10 frequencies" in err and not out.exists()


def test_the_extended_verdict_names_the_band_it_was_judged_on(tmp_path, chain, capsys):
    # asked to 200 Hz, the spectra end at 100 Hz: the verdict holds on 5–100 Hz and says so
    path = tmp_path / "s.csv"
    write_spectra(path, chain)
    assert main(["calibrate", str(path), "--extended", "--neighbours", "1", "--order", "0",
                 "--fit-fmin", "5", "--fit-fmax", "200"]) == 0
    out = capsys.readouterr().out
    track = next(line for line in out.splitlines() if "track error" in line)
    assert "over 5–100 Hz (tolerance 1 %" in track
    band = next(line for line in out.splitlines() if line.strip().startswith("band"))
    assert "5–200 Hz asked for" in band


SOIL = ["soil", "--E", "160e6", "--rho", "1800", "--nu", "0.3", "--beta", "4e-4"]
ABAQUS = Path(__file__).resolve().parents[1] / "datasets" / "abaqus"


@pytest.mark.parametrize("value, guess", [("60", "0.6 m (the value in cm)"),
                                          ("650", "0.65 m (the value in mm)")])
def test_a_pitch_in_cm_or_mm_is_refused_with_the_value_in_m(tmp_path, capsys, value, guess):
    # 60 m was taken, and cost a ten-minute solve of foundations that do not form a track
    out = tmp_path / "s.csv"
    argvs = [[*SOIL, "--n", "2", "--spacing", value, "-o", str(out)],
             ["convert", str(ABAQUS / "ssd-u3.rpt"), "--nodes", str(ABAQUS / "nodes.csv"),
              "--spacing", value, "-o", str(out)]]
    for argv in argvs:
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and not out.exists()
        assert f"--spacing = {value} m" in err and "0.1 to 5 m" in err
        assert err.endswith(f"did you mean {guess}?")


def test_a_pitch_out_of_range_with_no_likely_unit_gets_no_guess(capsys):
    assert main([*SOIL, "--n", "2", "--spacing", "20", "-o", "-"]) == 2
    err = capsys.readouterr().err
    assert "--spacing = 20 m" in err and "did you mean" not in err


def _profile(tmp_path, thickness):
    path = tmp_path / "layers.csv"
    path.write_text("thickness_m,E_pa,rho_kgm3,nu,beta_s\n"
                    f"{thickness},60e6,1800,0.35,4e-4\n,160e6,1900,0.3,4e-4\n")
    return path


def test_a_layer_thickness_in_mm_is_warned_of_with_the_value_in_m(tmp_path, capsys):
    path = _profile(tmp_path, 2000)
    out = tmp_path / "s.csv"
    argv = ["soil", "--profile", str(path), "--n", "2", "--fmin", "1", "--fmax", "3"]
    assert main([*argv, "-o", str(out)]) == 0
    err = capsys.readouterr().err
    line = next(w for w in err.splitlines() if "thickness_m" in w)
    assert "warning" in line and "layers.csv: line 2: thickness_m = 2000 m" in line
    assert "did you mean 20 m (the value in cm) or 2 m (the value in mm)?" in line


@pytest.mark.parametrize("thickness", [0.3, 2.0, 100.0])
def test_layers_of_a_track_soil_get_no_thickness_warning(tmp_path, thickness, recwarn):
    read_profile(_profile(tmp_path, thickness))
    assert not [w for w in recwarn if "thickness" in str(w.message)]

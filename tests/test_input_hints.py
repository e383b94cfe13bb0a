"""Inputs a user easily gets wrong: each gets a hint (a warning) or a refusal, never a silent
result (issue 24, section 4)."""

import dataclasses
import json

import numpy as np
import pytest
from conftest import TABLE1, chain_spectra_by_quadrature

from clmfit import fit_clm, fit_clm_extended
from clmfit.cli import main
from clmfit.errors import ClmfitWarning, InputError
from clmfit.io import write_spectra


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

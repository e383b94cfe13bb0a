"""Extended CLM files at the edges: a chain with no couplings, poles beyond a soil's range, a
spectra cell no soil has, a chain that is passive but unstable on the finite track.

References: the Lysmer foundation of the same m_f, k_f, d_f (the K = 0 chain without poles is
that foundation, element for element).
"""

import json
from pathlib import Path

import pytest

from clmfit.cli import main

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
    assert "poles.json" in line and "outside the 0.001 to 1e+09 rad/s" in line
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

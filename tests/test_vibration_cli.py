"""``clmfit soil --transfer`` and ``clmfit vibration`` end to end, and their bad inputs."""

import json

import numpy as np
import pytest

from clmfit.cli import main
from clmfit.io.transfer_csv import read_transfer
from clmfit.vibration import SoilForces

SOIL = ["--E", "160e6", "--rho", "1600", "--nu", "0.30", "--beta", "4e-4"]
TINY = ["--n", "3", "--fmin", "1", "--fmax", "20", "--df", "1"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("vib")
    transfer = d / "transfer.csv"
    assert main(["soil", *SOIL, *TINY, "--distances", "4,8", "--transfer", str(transfer),
                 "--x-max", "12", "-o", str(d / "soil.csv"), "-q"]) == 0
    t = np.arange(0, 2, 0.01)
    F = np.exp(-(((t[:, None] - 0.5 - 0.02 * np.arange(11)) / 0.05) ** 2)) * 1e4
    forces = d / "forces.csv"
    SoilForces(t, -3.0, 0.6, F, 30.0, "test", "x = 0 at the receivers").save(forces)
    return d, transfer, forces


def test_soil_transfer_and_vibration_happy_path(files, capsys):
    d, transfer, forces = files
    T = read_transfer(transfer)
    assert T.y_m.tolist() == [4.0, 8.0] and T.x_max_m == pytest.approx(12.0)
    assert (d / "soil.csv").exists()
    out = {k: d / f"v.{k}" for k in ("csv", "json", "png")}
    spectra = d / "spectra.csv"
    assert main(["vibration", "--forces", str(forces), "--transfer", str(transfer),
                 "-o", str(out["csv"]), "--json", str(out["json"]), "--plot", str(out["png"]),
                 "--spectra", str(spectra)]) == 0
    text = capsys.readouterr().out
    assert "PPV [mm/s]" in text and "dominant band" in text
    summary = json.loads(out["json"].read_text())
    assert [r["y_m"] for r in summary["receivers"]] == [4.0, 8.0]
    assert summary["receivers"][0]["ppv_mms"] > summary["receivers"][1]["ppv_mms"] > 0
    assert out["png"].stat().st_size > 1000
    assert out["csv"].read_text().splitlines()[2].startswith("t_s,v_ms@0:4,v_ms@0:8")
    assert spectra.read_text().count("\n") > 5


def _refused(argv, capsys, match, outputs):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and match in err[0], err
    assert not any(p.exists() for p in outputs)


def test_bad_inputs_one_line_exit_2_nothing_written(files, capsys, tmp_path):
    _d, transfer, forces = files
    out = [tmp_path / "v.csv", tmp_path / "v.json"]
    base = ["vibration", "--transfer", str(transfer), "-o", str(out[0]), "--json", str(out[1])]
    t = np.arange(0, 1, 0.01)

    def forces_file(name, **kw):
        args = {"t_s": t, "x0_m": 0.0, "spacing_m": 0.6, "F_N": np.ones((t.size, 3))}
        args.update(kw)
        path = tmp_path / name
        SoilForces(**args).save(path)
        return str(path)

    _refused([*base, "--forces", forces_file("s.csv", spacing_m=0.5)], capsys,
             "differs from the transfer file's 0.6 m", out)
    _refused([*base, "--forces", forces_file("w.csv", F_N=np.ones((t.size, 60)))], capsys,
             "no receiver sees them all", out)
    _refused([*base, "--forces", str(forces), "--receivers", "30:4"], capsys,
             "beyond the transfer file's x range", out)
    t2 = np.arange(0, 1, 0.05)
    _refused([*base, "--forces", forces_file("a.csv", t_s=t2, F_N=np.ones((t2.size, 3)))],
             capsys, "aliases the transfer band", out)
    _refused(["soil", *SOIL, *TINY, "--transfer", str(tmp_path / "t.csv")], capsys,
             "--transfer needs --distances", [tmp_path / "t.csv"])


def _vibration(files, receivers, tmp_path):
    _d, transfer, forces = files
    out = tmp_path / "v.json"
    argv = ["vibration", "--forces", str(forces), "--transfer", str(transfer),
            "--receivers", receivers, "--json", str(out)]
    return main(argv), out


def test_a_negative_x_takes_the_option_form_and_y_below_the_axis_is_mirrored(files, tmp_path,
                                                                              capsys):
    # "-2:-4" begins with "-": it was taken for an option ("expected one argument")
    code, out = _vibration(files, "-2:-4,-2:8", tmp_path)
    assert code == 0
    err = capsys.readouterr().err
    warned = [line for line in err.splitlines() if "warning" in line]
    assert len(warned) == 1 and "mirror image" in warned[0] and "-2:-4 as -2:4" in warned[0]
    mirrored = json.loads(out.read_text())["receivers"]
    assert [(r["x_m"], r["y_m"]) for r in mirrored] == [(-2.0, 4.0), (-2.0, 8.0)]
    code, out = _vibration(files, "-2:4", tmp_path)
    assert code == 0 and "warning" not in capsys.readouterr().err
    # the same field: the mirror image reads what the receiver on this side reads
    same = json.loads(out.read_text())["receivers"][0]
    assert same["ppv_mms"] == pytest.approx(mirrored[0]["ppv_mms"], rel=1e-12)


@pytest.mark.parametrize("receivers, words", [
    ("0:0.1", ["receiver 0:0.1 is on the track", "x = -3.125 to 3.125 m, |y| <= 0.2 m",
               "distances (4, 8 m)"]),
    ("1:-0", ["receiver 1:-0 is on the track"]),
    ("0:4,1:8,0:4", ["receiver 0:4 is given twice"]),
    ("0:4,0:-4", ["receivers 0:4 and 0:-4 are one point", "symmetric"]),
])
def test_receivers_on_the_track_or_given_twice_are_refused(files, tmp_path, capsys, receivers,
                                                           words):
    code, out = _vibration(files, receivers, tmp_path)
    assert code == 2 and not out.exists()
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and all(w in err[0] for w in words), err


def test_absurd_forces_are_one_line_without_numpy_warnings(files, tmp_path, capsys):
    # forces of 1e300 N: two RuntimeWarning lines (overflow), then exit 1 writing NaN to JSON
    _d, transfer, _forces = files
    t = np.arange(0, 2, 0.01)
    huge = tmp_path / "huge.csv"
    SoilForces(t, -3.0, 0.6, np.full((t.size, 11), 1e300), 30.0, "test", "x").save(huge)
    out = tmp_path / "v.json"
    assert main(["vibration", "--forces", str(huge), "--transfer", str(transfer),
                 "--json", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "RuntimeWarning" not in err[0] and not out.exists(), err
    assert "forces up to 1e+300 N" in err[0] and "are the forces in N" in err[0]

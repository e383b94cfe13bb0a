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


def test_huge_forces_are_refused_in_one_line_not_written_as_nan(files, capsys, tmp_path):
    """A forces file of 1e200 N (a broken file or a wrong unit) gave NaN dB in every band of
    ``--spectra`` and exit 1 with ``--json``; it is refused, naming the force and the limit."""
    _d, transfer, forces = files
    lines = forces.read_text().splitlines()
    head = [ln for ln in lines if ln.startswith("#") or ln.startswith("t_s")]
    rows = [ln.split(",") for ln in lines[len(head):]]
    huge = tmp_path / "huge.csv"
    huge.write_text("\n".join([*head, *(",".join([r[0], *(f"{float(v) * 1e196:.9e}"
                                                         for v in r[1:])]) for r in rows)])
                    + "\n")
    out = [tmp_path / "v.json", tmp_path / "s.csv"]
    _refused(["vibration", "--forces", str(huge), "--transfer", str(transfer), "--json",
              str(out[0]), "--spectra", str(out[1])], capsys, "expected at most 1e+09 N", out)


def test_levels_of_a_huge_response_are_finite_and_scale_exactly(files):
    """The RMS and one-third-octave levels are computed on the velocity scaled by its peak, so
    a response of 1e170 times the size (a transfer in wrong units) squares without overflow:
    every measure scales by exactly 1e170 (+3400 dB), none is NaN."""
    import dataclasses
    import warnings

    from clmfit import ground_vibration, load_forces, load_transfer

    _d, transfer, forces = files
    F, T = load_forces(forces), load_transfer(transfer)
    base = ground_vibration(F, T)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        big = ground_vibration(F, dataclasses.replace(T, H=T.H * 1e170))
    np.testing.assert_allclose(big.ppv_mms, base.ppv_mms * 1e170, rtol=1e-12)
    np.testing.assert_allclose(big.rms_max_mms, base.rms_max_mms * 1e170, rtol=1e-12)
    assert np.isfinite(base.levels_db).all()
    np.testing.assert_allclose(big.levels_db, base.levels_db + 3400.0, rtol=0, atol=1e-9)


def test_ground_vibration_reads_the_files_it_is_given_as_paths(files):
    from clmfit import ground_vibration, load_forces, load_transfer

    _d, transfer, forces = files
    by_path = ground_vibration(str(forces), transfer)
    by_object = ground_vibration(load_forces(forces), load_transfer(transfer))
    np.testing.assert_array_equal(by_path.ppv_mms, by_object.ppv_mms)

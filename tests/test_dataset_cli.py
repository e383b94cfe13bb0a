"""``clmfit dataset`` on bad input, concurrent sweeps, cut files and signals.

Everything the user controls is refused before any work, in one line naming the option; a
second sweep on a file being written is refused; a row cut short by a kill is reported, never
dropped silently; and no worker process outlives the sweep, whether it is stopped (SIGTERM) or
killed (SIGKILL). The signal tests run the real command in a subprocess and kill it early.
"""

import fcntl
import functools
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from surrogate_standin import SETTINGS, Interrupt, standin_spectra

from clmfit.cli import main
from clmfit.errors import InputError
from clmfit.surrogate.dataset import sweep
from clmfit.surrogate.dataset_table import read_dataset
from clmfit.surrogate.sweep import calibrate_soil

COMPUTE = functools.partial(calibrate_soil, spectra_fn=standin_spectra)
REPO = Path(__file__).resolve().parents[1]


def error_line(capsys):
    """The one error line of a refused run (warnings of the run may precede it)."""
    err = capsys.readouterr().err
    errors = [ln for ln in err.splitlines() if ": error: " in ln]
    assert len(errors) == 1 and "Traceback" not in err, err
    return errors[0]


@pytest.mark.parametrize("extra, message", [
    (["--E-range", "20", "400"], "--E-range 20 400: E = 20 Pa: expected"),
    (["--E-range", "20", "400"], "did you mean 2e+07"),
    (["--E-range", "400e6", "20e6"], "--E-range 4e+08 2e+07: the low end 4e+08 must be below"),
    (["--rho-range", "1.4", "2.6"], "--rho-range 1.4 2.6: rho = 1.4 kg/m^3"),
    (["--rho-range", "2600", "1400"], "--rho-range 2600 1400: the low end"),
    (["--nu-range", "0.2", "0.5"], "--nu-range 0.2 0.5: nu = 0.5: expected"),
    (["--nu-range", "0.3", "0.3"], "--nu-range 0.3 0.3: the low end 0.3 must be below"),
    (["--beta-range", "0", "1e-3"], "--beta-range 0 0.001: beta = 0 s: expected (0, 0.01]"),
    (["--beta-range", "1e-4", "nan"], "--beta-range 0.0001 nan: beta = nan"),
    (["--fmin", "80", "--fmax", "10"], "--fit-fmin 80 --fit-fmax 10: the calibration band's low"),
    (["--fit-fmax", "0"], "--fit-fmax 0: expected a frequency above 0 Hz"),
    (["--fit-fmax", "nan"], "--fit-fmax nan: expected a finite frequency"),
    (["--fit-fmin", "-inf"], "--fit-fmin -inf: expected a finite frequency"),
    (["--fit-fmin", "99.5"], "the calibration band holds 1 of the soil model's 100 frequencies"),
    (["--seed", "-1"], "--seed -1: expected an integer >= 0"),
    (["--samples", "0"], "--samples 0: expected at least 1"),
    (["--samples", "1000000000000"], "--samples 1000000000000: at most 100000 soils per dataset;"
                                     " this many would take about"),
    (["--workers", "0"], "--workers 0: expected at least 1"),
    (["--workers", "100000"], "--workers 100000: at most"),
    (["--scheduler-timeout", "nan"], "--scheduler-timeout nan: expected more than 0"),
])
def test_bad_arguments_are_refused_before_any_work(tmp_path, capsys, extra, message):
    out = tmp_path / "d.csv"
    assert main(["dataset", "-o", str(out), *extra]) == 2
    assert message in error_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_the_old_band_options_still_work_with_a_warning(tmp_path, capsys):
    assert main(["dataset", "-o", str(tmp_path / "d.csv"), "--fmax", "0"]) == 2
    err = capsys.readouterr().err
    assert "--fmax is deprecated, use --fit-fmax" in err and "--fit-fmax 0:" in err


@pytest.mark.parametrize("output, message", [
    ("{tmp}", "-o {tmp}: is a folder, expected a file name"),
    ("{tmp}/no/d.csv", "folder {tmp}/no does not exist"),
    ("-", "-o -: a dataset is appended to"),
])
def test_outputs_are_checked_first(tmp_path, capsys, output, message):
    output = output.format(tmp=tmp_path)
    assert main(["dataset", "-o", output, "--samples", "2"]) == 2
    assert message.format(tmp=tmp_path) in error_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_soil_outside_the_typical_range_warns_as_the_soil_command_does(tmp_path, capsys):
    # nu = 0 is physical (accepted with a warning, as by `clmfit soil`); beta = 0 is refused above
    assert main(["dataset", "-o", str(tmp_path / "d.csv"), "--nu-range", "0", "0.3",
                 "--fit-fmax", "0"]) == 2
    err = capsys.readouterr().err
    assert "warning: --nu-range 0 0.3: nu = 0 is outside the typical range" in err
    assert "error: --fit-fmax 0" in err


def test_resuming_with_another_seed_or_band_names_the_options(tmp_path, capsys):
    out = tmp_path / "d.csv"
    sweep(out, 2, settings=SETTINGS, compute=COMPUTE, workers=1, seed=1)
    with pytest.raises(InputError, match=r"other arguments: --seed 1 in the file, 4 now; rerun"):
        sweep(out, 2, settings=SETTINGS, compute=COMPUTE, workers=1, seed=4)
    with pytest.raises(InputError, match=r"--samples 2 in the file, 3 now"):
        sweep(out, 3, settings=SETTINGS, compute=COMPUTE, workers=1, seed=1)
    from dataclasses import replace
    with pytest.raises(InputError, match=r"--fit-fmax 100 in the file, 50 now"):
        sweep(out, 2, settings=replace(SETTINGS, fmax_hz=50.0), compute=COMPUTE, workers=1,
              seed=1)
    from clmfit.surrogate.sampling import SoilRanges
    with pytest.raises(InputError, match=r"--nu-range 0.2 0.45 in the file, 0.2 0.4 now"):
        sweep(out, 2, settings=SETTINGS, compute=COMPUTE, workers=1, seed=1,
              ranges=SoilRanges(nu=(0.2, 0.4)))


def test_a_second_sweep_on_a_locked_output_is_refused_at_once(tmp_path, capsys):
    out = tmp_path / "d.csv"
    lock = tmp_path / ".d.csv.lock"
    with open(lock, "w") as fh:  # what a running sweep holds
        fcntl.flock(fh, fcntl.LOCK_EX)
        t0 = time.perf_counter()
        assert main(["dataset", "-o", str(out), "--samples", "2", "--workers", "1"]) == 2
        assert time.perf_counter() - t0 < 5
        assert f"{out}: another clmfit dataset is writing this file now" in error_line(capsys)
    assert not out.exists()
    # once it is free, a sweep takes the lock and removes the lock file at the end
    rep = sweep(out, 2, settings=SETTINGS, compute=COMPUTE, workers=1)
    assert rep.complete and not lock.exists()


def test_a_row_cut_by_a_kill_is_reported_and_computed_again(tmp_path, capsys):
    ref, part = tmp_path / "ref.csv", tmp_path / "part.csv"
    sweep(ref, 4, settings=SETTINGS, compute=COMPUTE, workers=1)
    with pytest.raises(KeyboardInterrupt):
        sweep(part, 4, settings=SETTINGS, compute=Interrupt(2, COMPUTE), workers=1)
    whole = part.read_text(encoding="utf-8")
    lines = whole.splitlines(keepends=True)
    n_lines = len(lines)
    # the kill came while the third row was being written: cut inside a number
    third = ref.read_text(encoding="utf-8").splitlines()[n_lines]
    part.write_text(whole + third[:-40], encoding="utf-8")
    # training on it: refused, naming the line
    assert main(["train", str(part), "-o", str(tmp_path / "w.json")]) == 2
    line = error_line(capsys)
    assert f"{part}: line {n_lines + 1}: the last row is cut short" in line
    assert not (tmp_path / "w.json").exists()
    # resuming it: the cut row is removed with a warning and its soil computed again
    rep = sweep(part, 4, settings=SETTINGS, compute=COMPUTE, workers=1)
    assert rep.computed == 2 and rep.complete
    assert any(f"line {n_lines + 1}: the last row is cut short" in w for w in rep.warnings)
    assert read_dataset(part).parameters.tolist() == read_dataset(ref).parameters.tolist()


def test_a_whole_last_row_without_its_line_end_is_kept(tmp_path):
    out = tmp_path / "d.csv"
    sweep(out, 3, settings=SETTINGS, compute=COMPUTE, workers=1)
    text = out.read_text(encoding="utf-8")
    out.write_text(text[:-1], encoding="utf-8")  # only the final newline lost
    assert read_dataset(out).soils.shape == (3, 4)
    rep = sweep(out, 3, settings=SETTINGS, compute=COMPUTE, workers=1)
    assert rep.computed == 0 and rep.warnings == ()
    assert out.read_text(encoding="utf-8") == text


def test_a_row_with_a_wrong_field_count_names_its_line(tmp_path, capsys):
    out = tmp_path / "d.csv"
    sweep(out, 3, settings=SETTINGS, compute=COMPUTE, workers=1)
    lines = out.read_text(encoding="utf-8").splitlines(keepends=True)
    lines[-2] = lines[-2].replace(",", ",0,", 1)
    out.write_text("".join(lines), encoding="utf-8")
    with pytest.raises(InputError, match=rf"line {len(lines) - 1}: 20 fields, expected 19"):
        read_dataset(out)
    # a generic CSV cut in its last row (no line end, too few fields)
    generic = tmp_path / "g.csv"
    generic.write_text("E_pa,rho_kgm3,nu,beta_s,m_f,k_f,d_f,k_c,d_c\n"
                       "1e8,1800,0.3,4e-4,100,2e7,5e4,5e6,-1e4\n1e8,1800,0.3,4e-4,100,2e7")
    with pytest.raises(InputError, match="line 3: the last row is cut short .no line end, 6 of 9"):
        read_dataset(generic)


def test_a_long_sweep_says_how_long_first(tmp_path, capsys, monkeypatch):
    import clmfit.surrogate.dataset as ds

    def fake_sweep(path, n, progress=None, **kwargs):
        progress(0, n)
        return ds.SweepReport(str(path), n, n, 0, 0, float("nan"), float("nan"), 0.0, True)

    monkeypatch.setattr(ds, "sweep", fake_sweep)
    out = str(tmp_path / "d.csv")
    assert main(["dataset", "-o", out, "--samples", "600", "--workers", "2"]) == 0
    err = capsys.readouterr().err
    assert "600 soils to compute on 2 worker(s): about 3 min" in err
    assert main(["dataset", "-o", out, "--samples", "20", "--workers", "2"]) == 0
    assert "to compute" not in capsys.readouterr().err  # a short one does not


# --- processes ------------------------------------------------------------------------------

pytestmark_proc = pytest.mark.skipif(not Path("/proc/self/stat").exists(),
                                     reason="needs Linux /proc")


def _stat(pid):
    """(state, ppid) of a process from /proc, or None if it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text.rsplit(")", 1)[1].split()
    return fields[0], int(fields[1])


def _descendants(pid):
    children = {}
    for d in os.listdir("/proc"):
        if d.isdigit() and (st := _stat(int(d))) is not None:
            children.setdefault(st[1], []).append(int(d))
    found, stack = [], [pid]
    while stack:
        for c in children.get(stack.pop(), []):
            found.append(c)
            stack.append(c)
    return found


def _alive(pid):
    st = _stat(pid)
    return st is not None and st[0] not in ("Z", "X")


def _start_sweep(tmp_path):
    """`clmfit dataset --workers 2` in a subprocess, once its two workers are running.

    400 soils take about 20 s on two cores, so the sweep is still running when a test signals
    it, even on a loaded machine.
    """
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "clmfit", "dataset", "--samples", "400", "--workers", "2",
         "-o", str(tmp_path / "d.csv"), "--no-progress"],
        cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        workers = [p for p in _descendants(proc.pid) if _alive(p)]
        if len(workers) >= 2:
            return proc, workers
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    proc.kill()
    _, err = proc.communicate()
    pytest.fail(f"the sweep did not start its workers: {err}")


def _wait_gone(pids, timeout_s=5.0):
    """The processes still alive after ``timeout_s`` (then killed, not to outlive the test)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and any(_alive(p) for p in pids):
        time.sleep(0.05)
    left = [p for p in pids if _alive(p)]
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    return left


@pytestmark_proc
def test_sigterm_stops_the_workers_and_leaves_no_temporary_file(tmp_path):
    proc, workers = _start_sweep(tmp_path)
    time.sleep(0.3)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert "terminated" in err and "Traceback" not in err
    assert _wait_gone(workers) == []
    left = [p.name for p in tmp_path.iterdir()]
    assert not any(n.endswith(".tmp") or n.endswith(".lock") for n in left), left


@pytestmark_proc
def test_workers_exit_by_themselves_when_the_sweep_is_killed(tmp_path):
    proc, workers = _start_sweep(tmp_path)
    proc.kill()
    proc.wait(timeout=10)  # (not communicate: orphaned workers would hold its pipes open)
    left = _wait_gone(workers)
    proc.stdout.close()
    proc.stderr.close()
    assert left == []
    # The kernel releases the lock when the last thread of the last holder is gone; a worker's
    # leader thread shows as a zombie while its watchdog thread is still being torn down.
    deadline = time.monotonic() + 5.0
    with open(tmp_path / ".d.csv.lock", "w") as fh:
        while True:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.05)

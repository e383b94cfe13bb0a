"""The free-field superposition, its time-frequency consistency, and the vibration measures."""

import numpy as np
import pytest

from clmfit.errors import ClmfitWarning, InputError
from clmfit.io.forces_csv import read_forces
from clmfit.soil import SoilProfile
from clmfit.soil.transfer import transfer_functions
from clmfit.vibration import SoilForces, ground_vibration
from clmfit.vibration.metrics import (
    band_centres,
    ppv_mms,
    running_rms_max_mms,
    third_octave_levels,
)

PROFILE = SoilProfile.homogeneous(160e6, 1600.0, 0.30, 4e-4)


@pytest.fixture(scope="module")
def transfer():
    return transfer_functions(PROFILE, [8.0, 16.0], x_max_m=30.0, freq_hz=np.arange(1.0, 51.0))


def test_harmonic_force_gives_the_transfer_function(transfer):
    dt, f0 = 1 / 500, 20.0
    t = np.arange(0, 6, dt)
    F = np.zeros((t.size, 21))
    # ramped on and off: a record that starts and ends near zero (not a cut copy)
    ramp = np.clip(np.minimum(t, t[-1] - t) / 0.5, 0, 1)
    F[:, 10] = ramp * np.sin(2 * np.pi * f0 * t)  # foundation at x = 0
    forces = SoilForces(t, -6.0, 0.6, F)
    rec = [(0.0, 8.0), (3.0, 16.0), (-4.2, 8.0)]
    g = ground_vibration(forces, transfer, rec)
    steady = (g.t_s > 2) & (g.t_s < 5.4)
    tt = g.t_s[steady]
    basis = np.column_stack([np.sin(2 * np.pi * f0 * tt), np.cos(2 * np.pi * f0 * tt)])
    i = int(np.flatnonzero(transfer.freq_hz == f0)[0])
    for r, (x, y) in enumerate(rec):
        s, c = np.linalg.lstsq(basis, g.velocity_ms[r, steady], rcond=None)[0]
        ref = 2j * np.pi * f0 * transfer.H[i, list(transfer.y_m).index(y), round(abs(x) / 0.6)]
        assert abs(complex(s, c) / ref - 1) < 0.005  # amplitude and phase, 0.5 %


def test_pulse_against_direct_convolution_and_padding(transfer):
    dt = 1 / 200
    t = np.arange(0, 1.5, dt)
    F = np.zeros((t.size, 3))
    F[:, 1] = np.exp(-(((t - 0.3) / 0.02) ** 2))  # a short pulse on the middle foundation
    F[:, 2] = 0.5 * np.exp(-(((t - 0.5) / 0.03) ** 2))
    forces = SoilForces(t, -0.6, 0.6, F)
    g = ground_vibration(forces, transfer, [(0.0, 8.0)])
    g2 = ground_vibration(forces, transfer, [(0.0, 8.0)], pad=2)
    assert np.max(np.abs(g2.velocity_ms - g.velocity_ms)) < 1e-12 * np.abs(g.velocity_ms).max()
    # The impulse response of iωH by a direct inverse DFT, one period 1/df around the delay.
    df = transfer.freq_hz[1] - transfer.freq_hz[0]
    P = round(1 / (df * dt))
    w = 2 * np.pi * transfer.freq_hz
    ref = np.zeros(g.t_s.size)
    for j, x in enumerate(forces.x_m):
        H = 1j * w * transfer.H[:, 0, round(abs(x) / 0.6)]
        delay = round(np.hypot(x, 8.0) / transfer.rayleigh_speed_ms / dt)
        n = np.arange(delay - P // 2, delay + P - P // 2)
        h = 2 * df * dt * np.real(np.exp(1j * np.outer(n * dt, w)) @ H)
        full = np.convolve(F[:, j], h)  # starts at n[0]
        for k, v in enumerate(full):
            if 0 <= n[0] + k < ref.size:
                ref[n[0] + k] += v
    assert np.max(np.abs(g.velocity_ms - ref)) < 1e-9 * np.abs(ref).max()
    # only whole bands inside the 1-50 Hz table: 1 Hz (edges 0.89-1.12 Hz) to 40 Hz (45 Hz);
    # the 50 Hz band would reach 56 Hz, where H is zero by construction
    assert g.band_hz[0] == pytest.approx(1.0) and g.band_hz[-1] == pytest.approx(10 ** 1.6)


def test_third_octave_level_of_a_pure_tone():
    dt, fc, amp = 1e-3, 10**1.5, 2e-4
    t = np.arange(0, 20, dt)
    v = amp * np.sin(2 * np.pi * fc * t)
    centres = band_centres(10.0, 100.0)
    levels = third_octave_levels(v, dt, centres)
    b = int(np.argmin(np.abs(centres - fc)))
    assert levels[b] == pytest.approx(20 * np.log10(amp / np.sqrt(2) / 1e-9), abs=0.5)
    assert levels[b - 1] < levels[b] - 12 and levels[b + 1] < levels[b] - 12
    assert ppv_mms(v) == pytest.approx(1e3 * amp, rel=1e-6)
    # a window of 31.6 periods: the largest RMS over it is within 0.3 % of amp/√2
    assert running_rms_max_mms(v, dt) == pytest.approx(1e3 * amp / np.sqrt(2), rel=3e-3)


def test_refusals(transfer, tmp_path):
    t = np.arange(0, 1, 1 / 200)
    ok = SoilForces(t, 0.0, 0.6, np.ones((t.size, 3)))
    with pytest.raises(InputError, match="spacing"):
        ground_vibration(SoilForces(t, 0.0, 0.5, np.ones((t.size, 3))), transfer)
    with pytest.raises(InputError, match="aliases"):
        t2 = np.arange(0, 1, 1 / 50)
        ground_vibration(SoilForces(t2, 0.0, 0.6, np.ones((t2.size, 3))), transfer)
    with pytest.raises(InputError, match="beyond the transfer file's x range"):
        ground_vibration(ok, transfer, [(40.0, 8.0)])
    with pytest.raises(InputError, match="not one of the transfer file's"):
        ground_vibration(ok, transfer, [(0.0, 9.0)])
    with pytest.raises(InputError, match="span"):
        ground_vibration(SoilForces(t, 0.0, 0.6, np.ones((t.size, 120))), transfer)
    path = tmp_path / "f.csv"
    ok.save(path)
    back = read_forces(path)
    assert back.F_N.tolist() == ok.F_N.tolist() and back.dt_s == pytest.approx(ok.dt_s)
    lines = path.read_text().splitlines()
    path.write_text("\n".join([*lines[:6], "0.5,1,x,1", *lines[7:]]) + "\n")
    with pytest.raises(InputError, match=r"line 7: column F_1: 'x'"):
        read_forces(path)


def test_the_fast_reader_reads_what_the_line_by_line_reader_reads(tmp_path):
    # numpy's C parser reads plain rows; any other row falls back to the line-by-line
    # reader, which names the line and column of a fault: both give the same numbers
    from clmfit.files.csvtext import fast_number_array, header_and_rows, number_array, table_parts

    t = np.arange(0.0, 0.2, 0.005)
    forces = SoilForces(t, -1.2, 0.6, np.random.default_rng(1).normal(size=(t.size, 5)) * 1e4)
    path = tmp_path / "f.csv"
    forces.save(path)
    text = path.read_text()
    _, header, _, body, tail = table_parts(text)
    fast = fast_number_array(body, len(header))
    slow = number_array("f", header_and_rows(text)[3], header, "")
    assert fast is not None and np.array_equal(fast, slow) and tail[-1][0] == text.count("\n")
    assert np.array_equal(read_forces(path).F_N, slow[:, 1:])
    for bad in ("nan", "1e5 # note", "x"):  # not plain numbers: the slow path's business
        assert fast_number_array(body.replace(body.split(",")[3], bad, 1), len(header)) is None


def test_a_receiver_across_the_axis_reads_its_mirror_image_with_a_warning(transfer):
    t = np.arange(0, 1, 1 / 200)
    forces = SoilForces(t, 0.0, 0.6, np.exp(-(((t[:, None] - 0.3) / 0.05) ** 2)) * np.ones(3))
    with pytest.warns(ClmfitWarning, match="mirror image.*3:-8 as 3:8"):
        across = ground_vibration(forces, transfer, [(3.0, -8.0)])
    here = ground_vibration(forces, transfer, [(3.0, 8.0)])
    assert across.receivers_m.tolist() == [[3.0, 8.0]]
    assert np.array_equal(across.velocity_ms, here.velocity_ms)
    with pytest.raises(InputError, match=r"on the track.*\|y\| <= 0.2 m"):
        ground_vibration(forces, transfer, [(0.6, 0.0)])

"""Time the dispersion curves of a layered soil: five layers, 0.5–100 Hz, three modes.

The case of issue 23: ``clmfit.dispersion`` of the benchmarks' five-layer profile (that of
``bench_soil.py``) at 200 frequencies 0.5, 1, …, 100 Hz, its first three Rayleigh modes, phase
and group velocity (target ≤ 1 s). Baseline, in the same process: one evaluation of the same
profile's surface compliance G(k, ω) at 40 000 (k, ω) pairs (200 wavenumbers × the 200
frequencies), the kernel the secular function is made of. The two are timed alternately,
``REPEATS`` times each; the medians and the median of the ratios are printed, since absolute
times on a shared machine are noisy.

Run on one core: ``python benchmarks/bench_dispersion.py``.
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import statistics
import time

import numpy as np
from bench_soil import HALFSPACE, LAYERS
from timing import case

from clmfit.soil import SoilProfile
from clmfit.soil.dispersion import dispersion
from clmfit.soil.kernel import surface_compliance

PROFILE = SoilProfile((*LAYERS, HALFSPACE))
FREQ = np.arange(0.5, 100.01, 0.5)
MODES = 3
TARGET_S = 1.0
REPEATS = 5


def curves():
    return dispersion(PROFILE, FREQ, MODES)


def kernel():
    w = 2 * np.pi * FREQ
    k = w[:, None] / np.linspace(100.0, 500.0, 200)[None, :]
    surface_compliance(PROFILE, k, np.broadcast_to(w[:, None], k.shape))


def _timed(fn):
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def measure(repeats=REPEATS):
    """Median seconds of the kernel baseline and of the curves, and the median ratio."""
    curves()  # the first call imports scipy and numpy's pieces
    base, run = [], []
    for _ in range(repeats):
        base.append(_timed(kernel))
        run.append(_timed(curves))
    ratio = statistics.median(r / b for r, b in zip(run, base, strict=True))
    return statistics.median(base), statistics.median(run), ratio


def cases():
    """The figure of issue 23, in the table format of ``run_all.py``."""
    base, run, _ = measure()
    return [case(f"dispersion, 5 layers, {FREQ.size} f 0.5-100 Hz, {MODES} modes", run,
                 "surface compliance G(k, w) of the same soil at 40 000 pairs", base,
                 target=f"≤ {TARGET_S:g} s", target_seconds=TARGET_S)]


def main():
    base, run, ratio = measure()
    print(f"surface compliance, 5 layers, 40 000 (k, w) pairs   {base:7.3f} s  (median)")
    print(f"dispersion, 5 layers, {FREQ.size} f, {MODES} modes          {run:7.3f} s  (median; "
          f"target <= {TARGET_S:g} s)")
    print(f"ratio (median of {REPEATS} alternate runs)               {ratio:7.2f}x")


if __name__ == "__main__":
    main()

"""Time rigid foundations against flexible ones: the same soil, row and frequencies.

Issue 17's target: a rigid-foundation soil run costs at most 3× a flexible one. Each case
times ``foundation_spectra`` of the Table 1 soil (41 foundations × 100 frequencies, 1–100 Hz)
with the flexible and the rigid model of one footprint, interleaved in the same process, best
of 5 each, warm (the geometric table and the sub-patch lattices cached, as in every soil after
the first); the ratio is what counts. The centre receiver (flexible) is timed too.

It also prints the cost model's estimate of the rigid part
(:func:`clmfit.soil.cost.estimate_footprint_cost`) next to the measured extra time.

Run on one core: ``python benchmarks/bench_rigid.py``.
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import time

import numpy as np
from timing import case

from clmfit.soil import SoilProfile, foundation_spectra
from clmfit.soil.cost import estimate_footprint_cost
from clmfit.soil.footprint import make_footprint
from clmfit.soil.foundations import FoundationRow

FREQ = np.arange(1.0, 101.0)
SOIL = SoilProfile.homogeneous(160e6, 1600.0, 0.30, 4e-4)
REPEAT = 5


def interleaved(fns, repeat=REPEAT):
    """Best wall time of each of ``fns``, their runs interleaved (the same load on each) [s]."""
    best = [float("inf")] * len(fns)
    for _ in range(repeat):
        for i, fn in enumerate(fns):
            t = time.perf_counter()
            fn()
            best[i] = min(best[i], time.perf_counter() - t)
    return best


def footprint_times(name: str, model: str = "rigid", receiver: str = "mean"):
    """(flexible, other) best seconds for the footprint ``name``, and the other geometry."""
    fp = make_footprint(name)
    flexible = FoundationRow(patch_x_m=fp.patch_x_m, patch_y_m=fp.patch_y_m, rails=fp.rails)
    other = FoundationRow(patch_x_m=fp.patch_x_m, patch_y_m=fp.patch_y_m, rails=fp.rails,
                        foundation=model, receiver=receiver)
    for g in (flexible, other):  # build the caches
        foundation_spectra(SOIL, g, FREQ)
    flex, rigid = interleaved([lambda: foundation_spectra(SOIL, flexible, FREQ),
                               lambda: foundation_spectra(SOIL, other, FREQ)])
    return flex, rigid, other


def cases():
    """The figures of issue 17, in the table format of ``run_all.py``."""
    rows = []
    for name in ("rail-seat", "sleeper", "ballast-spread"):
        flex, rigid, _ = footprint_times(name)
        rows.append(case(f"soil, rigid {name}, 41 foundations × 100 f, warm", rigid,
                         f"the same, flexible {name}", flex, 3.0, "≤ 3×"))
    return rows


def main():
    print(f"{'case':<44s} {'flexible':>9s} {'other':>9s} {'ratio':>6s} {'est. extra':>10s}")
    for name in ("rail-seat", "sleeper", "ballast-spread"):
        for model, receiver in (("rigid", "mean"), ("flexible", "centre")):
            flex, other, geometry = footprint_times(name, model, receiver)
            est = estimate_footprint_cost(SOIL, geometry, FREQ).seconds
            label = f"{name}, {model}, receiver {receiver}"
            print(f"{label:<44s} {flex:8.3f}s {other:8.3f}s {other / flex:5.2f}x "
                  f"{est:8.3f}s (measured {other - flex:.3f}s)")


if __name__ == "__main__":
    main()

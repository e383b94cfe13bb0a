"""Time the dataset sweep (``clmfit dataset``): one worker, two local workers, two Dask workers.

Baseline, in the same run: the same soils swept by one worker in this process. Two workers
are 80 % efficient when they take at most 1 / (2 × 0.8) = 0.625 of that time. The time of
1000 soils on two cores is extrapolated from the two-worker run (the soils of a design cost
about the same on average; the per-soil median and spread are printed).

Run: ``python benchmarks/bench_dataset.py [--soils 24]``
"""

import argparse
import tempfile
import time
from pathlib import Path

from timing import case

from clmfit.surrogate.dataset import sweep

#: Soils timed by default: enough that a Dask sweep's fixed cost (connecting, a first soil in
#: each worker) is a small part, as it is in a sweep of hundreds.
SOILS = 64


def _sweep_seconds(n, **kwargs):
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        sweep(Path(tmp) / "d.csv", n, seed=7, **kwargs)
        return time.perf_counter() - t


def _dask_seconds(n):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        return None
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster):
        _sweep_seconds(8, scheduler=cluster.scheduler_address)  # warm both workers
        return _sweep_seconds(n, scheduler=cluster.scheduler_address)


def cases(n=SOILS):
    """The sweep's figures (see the module)."""
    _sweep_seconds(2, workers=1)  # warm this process (imports, geometric tables)
    one = _sweep_seconds(n, workers=1)
    two = _sweep_seconds(n, workers=2)
    rows = [
        case(f"dataset, {n} soils, 2 local workers", two, "same soils, 1 worker", one,
             0.625, "≥ 80 % efficiency (≤ 0.625×)"),
        case("dataset, 1000 soils, 2 local workers (extrapolated)", two * 1000 / n,
             f"same soils, 1 worker (×1000/{n})", one * 1000 / n, None, "≤ 180 s",
             target_seconds=180.0),
    ]
    dask = _dask_seconds(n)
    if dask is not None:
        rows.append(case(f"dataset, {n} soils, 2 Dask workers", dask, "same soils, 1 worker",
                         one, 0.625, "≥ 80 % efficiency (≤ 0.625×)"))
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--soils", type=int, default=SOILS, help="soils in each timed sweep")
    args = p.parse_args()
    for r in cases(args.soils):
        ratio = r["seconds"] / r["baseline_seconds"]
        print(f"{r['case']:<52} {r['seconds']:8.2f} s  {ratio:5.2f}x {r['baseline']}"
              f"   target {r['target']}")


if __name__ == "__main__":
    main()

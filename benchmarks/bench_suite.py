"""Time the test suite as CI and a new contributor run it: a fresh clone of this checkout, an
empty numba cache, ``python -m pytest -q -n auto`` (one pytest-xdist worker per core; the
time-stepping kernels compile once, beside the tests that do not step). Target (issue 28): at
most 150 s on two cores, the compile included; the README states what it measured.

Also printed: the suite's CPU time (user + system of pytest, its workers and every process they
wait for, from ``resource``). On a shared machine the wall time grows with the load; compare
CPU times measured in the same period (this checkout against another: ``--against PATH``).

The clone is ``git clone`` of this checkout's committed state (uncommitted changes are not
timed); clmfit is imported from the clone (``PYTHONPATH``), so the installed package must be
this project's dependencies, not necessarily this checkout.

Run: ``python benchmarks/bench_suite.py`` (two to five minutes).
"""

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from timing import IMPORT_BASELINE, ROOT, case, process_seconds

#: The suite's time to reach on two cores [s].
TARGET_S = 150.0


def suite_seconds(root=ROOT) -> tuple:
    """(wall time, CPU time) of the suite in a fresh clone of ``root`` with an empty numba
    cache [s]; a failing suite raises."""
    with tempfile.TemporaryDirectory() as tmp:
        clone = Path(tmp) / "clone"
        subprocess.run(["git", "clone", "-q", "--local", str(root), str(clone)], check=True)
        env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba"),
               "PYTHONPATH": str(clone)}
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "pytest", "-q", "-n", "auto", "-p",
                        "no:cacheprovider"], cwd=clone, env=env, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        return wall, cpu


def cases():
    """The suite's figure of issue 28 in the table format of ``run_all.py``."""
    wall, cpu = suite_seconds()
    baseline = process_seconds(IMPORT_BASELINE, 3)
    return [case("test suite, fresh clone, empty numba cache, pytest -n auto", wall,
                 'python -c "import numpy, scipy.linalg"', baseline, None,
                 f"≤ {TARGET_S:g} s", target_seconds=TARGET_S),
            case("test suite, the same run, CPU time (user + system, every process)", cpu,
                 'python -c "import numpy, scipy.linalg"', baseline, None, "")]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--against", help="another checkout, timed after this one the same way")
    args = p.parse_args()
    for root in filter(None, [ROOT, args.against]):
        wall, cpu = suite_seconds(root)
        print(f"{root}: test suite (fresh clone, empty numba cache, -n auto): {wall:.1f} s wall "
              f"(target <= {TARGET_S:g} s on two cores), {cpu:.1f} s CPU")


if __name__ == "__main__":
    main()

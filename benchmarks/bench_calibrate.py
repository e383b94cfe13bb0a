"""Time calibration: the whole ``clmfit calibrate`` process, and the fit alone.

Cases, each against a baseline measured in the same run (absolute times on a shared machine
are noisy; ratios are what count):

- ``clmfit calibrate datasets/table1_soil.csv``, whole process (``python -m clmfit`` from the
  repository root), against ``python -c "import numpy, scipy.linalg"``: the two interleaved,
  best of several runs each; target ≤ 1.5× (issue 15);
- the fit alone (``fit_clm`` of 21 receivers × 100 frequencies, exact active-set solver), the
  same read from CSV, and the cvxpy reference (Clarabel, reused problem), against an
  unconstrained ``numpy.linalg.lstsq`` of the same weighted system (the cheapest possible
  answer); target for the fit: ≤ 1 ms (absolute, issue 15).

Run: ``python benchmarks/bench_calibrate.py``; ``cases()`` returns the figures for
``benchmarks/run_all.py``.
"""

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import best_of

ROOT = Path(__file__).resolve().parents[1]
# time this checkout's clmfit, as the whole-process case does (python -m clmfit from ROOT),
# not whichever one is installed
sys.path.insert(0, str(ROOT))

from clmfit.fit import _weighted_system, fit_clm  # noqa: E402
from clmfit.io import read_spectra, write_spectra  # noqa: E402
from clmfit.lsq import DEFAULT_SOLVERS  # noqa: E402
from clmfit.model import CLMParameters, infinite_chain_compliance  # noqa: E402
from clmfit.spectra import Spectra, spectra_impedances  # noqa: E402

TABLE1 = CLMParameters(146.78, 36.24e6, 73.56e3, 12.43e6, -8.25e3)
IMPORT_BASELINE = [sys.executable, "-c", "import numpy, scipy.linalg"]
CALIBRATE = [sys.executable, "-m", "clmfit", "calibrate", "datasets/table1_soil.csv"]
PROCESS_RUNS = 7


def _process_seconds(cmd) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def whole_process(runs=PROCESS_RUNS):
    """Best wall times [s] of the calibrate process and of the import baseline, interleaved."""
    calib, base = [], []
    for _ in range(runs):
        base.append(_process_seconds(IMPORT_BASELINE))
        calib.append(_process_seconds(CALIBRATE))
    return min(calib), min(base)


def fit_times():
    """Best times [s] of the fit, read + fit, the cvxpy fit and the unconstrained lstsq."""
    freq = np.linspace(1.0, 100.0, 100)
    j = np.arange(-10, 11)
    s = Spectra(freq, j, infinite_chain_compliance(TABLE1, 2 * np.pi * freq, j), 0.6)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "s.csv"
        write_spectra(path, s)

        def lstsq():
            P1, P2 = spectra_impedances(s)
            A, b = _weighted_system(s.omega, {"P1": P1, "P2": P2}, "relative", 5)
            np.linalg.lstsq(A, b, rcond=None)

        fit_clm(s, solvers=DEFAULT_SOLVERS)  # compile the cvxpy problem once
        return {
            "lstsq": best_of(lstsq, 200),
            "fit": best_of(lambda: fit_clm(s), 200),
            "read+fit": best_of(lambda: fit_clm(read_spectra(path)), 50),
            "cvxpy": best_of(lambda: fit_clm(s, solvers=DEFAULT_SOLVERS), 30),
        }


def cases():
    """The calibration figures, measured now, in the table format of ``run_all.py``."""
    calib, base = whole_process()
    t = fit_times()
    lstsq = "numpy.linalg.lstsq, unconstrained, same system"
    return [
        {"case": "clmfit calibrate datasets/table1_soil.csv, whole process", "seconds": calib,
         "baseline": 'python -c "import numpy, scipy.linalg"', "baseline_seconds": base,
         "target_ratio": 1.5, "target": "<= 1.5x the import baseline"},
        {"case": "fit_clm, 21 receivers x 100 frequencies (exact active set)",
         "seconds": t["fit"], "baseline": lstsq, "baseline_seconds": t["lstsq"],
         "target_ratio": None, "target": "<= 1 ms"},
        {"case": "read CSV + fit_clm (21 receivers x 100 frequencies)",
         "seconds": t["read+fit"], "baseline": lstsq, "baseline_seconds": t["lstsq"],
         "target_ratio": None, "target": ""},
        {"case": "fit_clm with the cvxpy reference (Clarabel, reused problem)",
         "seconds": t["cvxpy"], "baseline": lstsq, "baseline_seconds": t["lstsq"],
         "target_ratio": None, "target": "(reference)"},
    ]


def main():
    for c in cases():
        ratio = c["seconds"] / c["baseline_seconds"]
        target = f"target {c['target']}" if c["target"] else ""
        met = ""
        if c["target_ratio"] is not None:
            met = "met" if ratio <= c["target_ratio"] else "NOT met"
        elif c["target"] == "<= 1 ms":
            met = "met" if c["seconds"] <= 1e-3 else "NOT met"
        print(f"{c['case']}\n    {1e3 * c['seconds']:9.3f} ms = {ratio:6.2f}x "
              f"{c['baseline']} ({1e3 * c['baseline_seconds']:.3f} ms)   {target} {met}")


if __name__ == "__main__":
    main()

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

import tempfile
from pathlib import Path

import numpy as np
from timing import best_of, case, whole_process_vs_import

from clmfit.fit import _weighted_system, fit_clm
from clmfit.io import read_spectra, write_spectra
from clmfit.lsq import DEFAULT_SOLVERS
from clmfit.model import CLMParameters, infinite_chain_compliance
from clmfit.spectra import Spectra, spectra_impedances

TABLE1 = CLMParameters(146.78, 36.24e6, 73.56e3, 12.43e6, -8.25e3)
CALIBRATE = ["-m", "clmfit", "calibrate", "datasets/table1_soil.csv"]
PROCESS_RUNS = 7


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
    calib, base = whole_process_vs_import(CALIBRATE, PROCESS_RUNS)
    t = fit_times()
    lstsq = "numpy.linalg.lstsq, unconstrained, same system"
    return [
        case("clmfit calibrate datasets/table1_soil.csv, whole process", calib,
             'python -c "import numpy, scipy.linalg"', base, 1.5, "≤ 1.5×"),
        case("fit_clm, 21 receivers × 100 frequencies (exact active set)", t["fit"], lstsq,
             t["lstsq"], None, "≤ 1 ms", target_seconds=1e-3),
        case("read CSV + fit_clm (21 receivers × 100 frequencies)", t["read+fit"], lstsq,
             t["lstsq"]),
        case("fit_clm, cvxpy reference (Clarabel, reused problem)", t["cvxpy"], lstsq,
             t["lstsq"], None, "(reference)"),
    ]


def main():
    from run_all import table

    print(table(cases()))


if __name__ == "__main__":
    main()

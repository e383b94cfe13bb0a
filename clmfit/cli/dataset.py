"""``clmfit dataset``: sweep many soils through the soil solver and the calibration."""

from __future__ import annotations

import math
import os
import sys
import warnings

from clmfit.cli._footprint import add_footprint_args, foundations_from_args
from clmfit.cli._input import add_fit_band_args
from clmfit.cli._output import check_outputs
from clmfit.errors import ClmfitWarning
from clmfit.progress import Progress

HELP = "sweep soils (E, rho, nu, beta) through the soil solver and the fit into a training table"
DESCRIPTION = """\
Draw soils from a space-filling design over the given ranges, compute for each the soil spectra
(clmfit soil's default geometry and frequencies) and the CLM calibration, and append one row per
soil to the output CSV as it finishes. Restarted with the same arguments, the sweep computes only
the soils still missing; a soil that fails is recorded with its error.

Every range and the calibration band are checked before any work. At most 100000 soils per
dataset (about 0.6 s of one core each) and 4 workers per CPU. A sweep expected to last more than
30 s says how long first, and shows a progress bar on a terminal (--no-progress: none). One
sweep at a time writes an output: a second one on the same file is refused while the first runs
(lock file .NAME.lock beside it). The worker processes end with the sweep, however it ends.

examples:
  clmfit dataset --samples 600 --workers 2 -o datasets/training.csv
  clmfit dataset --samples 600 -o datasets/training.csv --scheduler tcp://10.0.0.5:8786
"""

#: Sweeps expected to take longer than this print an estimate first [s].
ESTIMATE_ABOVE_S = 30.0


def add_args(p):
    """Add the options of ``clmfit dataset`` to its parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The parser of ``clmfit dataset``.
    """
    p.add_argument("--samples", type=int, default=600,
                   help="number of soils (default 600, at most 100000)")
    p.add_argument("-o", "--output", required=True, help="dataset CSV (created or resumed)")
    p.add_argument("--workers", type=int, default=None,
                   help="local worker processes (default: one per CPU, at most 4 per CPU; "
                        "1 = no subprocess)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on a Dask distributed scheduler instead, e.g. tcp://host:8786")
    p.add_argument("--scheduler-timeout", type=float, default=10.0, metavar="S",
                   help="seconds to try to reach the scheduler (default 10, at most 600)")
    p.add_argument("--seed", type=int, default=0,
                   help="seed of the design, an integer >= 0 (default 0)")
    p.add_argument("--design", choices=("lhs", "sobol"), default="lhs",
                   help="Latin hypercube (default) or scrambled Sobol")
    p.add_argument("--E-range", nargs=2, type=float, metavar=("LO", "HI"), dest="E_range",
                   default=(20e6, 400e6), help="Young's modulus [Pa] (default 20e6 400e6)")
    p.add_argument("--rho-range", nargs=2, type=float, metavar=("LO", "HI"),
                   default=(1400.0, 2600.0), help="density [kg/m3] (default 1400 2600)")
    p.add_argument("--nu-range", nargs=2, type=float, metavar=("LO", "HI"),
                   default=(0.20, 0.45), help="Poisson's ratio (default 0.20 0.45)")
    p.add_argument("--beta-range", nargs=2, type=float, metavar=("LO", "HI"),
                   default=(1e-4, 1.3e-3),
                   help="damping coefficient beta [s] (default 1e-4 1.3e-3)")
    add_fit_band_args(p, lowest="the lowest computed")
    add_footprint_args(p.add_argument_group(
        "foundations (as clmfit soil; the networks trained on it refuse spectra of others)"))


def run(args) -> int:
    """Run ``clmfit dataset`` with the parsed options ``args``; return the exit code (0)."""
    from clmfit.soil import FoundationGeometry
    from clmfit.surrogate.dataset import check_workers, sweep
    from clmfit.surrogate.sampling import (
        SoilRanges,
        check_samples,
        check_seed,
        duration_text,
        estimate_seconds,
    )
    from clmfit.surrogate.sweep import default_settings

    check_outputs(args, {"output": "-o"}, no_stdout={
        "output": "a dataset is appended to as it is computed, and resumed from, so it"})
    check_samples(args.samples)
    check_seed(args.seed)
    ranges = SoilRanges(tuple(args.E_range), tuple(args.rho_range), tuple(args.nu_range),
                        tuple(args.beta_range)).validate()
    row = FoundationGeometry()
    settings = default_settings(args.fmin, args.fmax, geometry=foundations_from_args(
        args, row.spacing_m, row.n)).validate()
    workers = check_workers(args.workers) if args.workers is not None else (os.cpu_count() or 1)
    bar = {}

    def progress(done, total):
        if "bar" not in bar:
            seconds = estimate_seconds(total, workers)
            if not args.scheduler and not args.quiet and seconds > ESTIMATE_ABOVE_S:
                print(f"clmfit dataset: {total} soils to compute on {min(workers, total)} "
                      f"worker(s): about {duration_text(seconds)} (~0.6 s of one core per soil)",
                      file=sys.stderr)
            bar["bar"] = Progress(total, label="dataset", delay=0.5)
        else:
            bar["bar"].update()

    try:
        report = sweep(
            args.output, args.samples, ranges=ranges, seed=args.seed, design=args.design,
            settings=settings, workers=args.workers, scheduler=args.scheduler,
            progress=progress, connect_timeout_s=args.scheduler_timeout,
        )
    finally:
        if "bar" in bar:
            bar["bar"].close()
    print(f"{report.path}: {report.total} soils ({report.already_done} already there, "
          f"{report.computed} computed, {report.failed} failed) in {report.elapsed_s:.1f} s")
    if math.isfinite(report.solver_s):
        print(f"per soil: soil solver {report.solver_s:.3g} s, fit {report.fit_s:.3g} s "
              "(mean over this run's successful soils, in the workers)")
    for note in report.warnings:
        warnings.warn(note, ClmfitWarning, stacklevel=1)
    if report.failed:
        warnings.warn(f"{report.failed} soil(s) failed; see the 'error' column", ClmfitWarning,
                      stacklevel=1)
    return 0

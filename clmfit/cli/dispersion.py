"""``clmfit dispersion``: phase and group velocity of the Rayleigh modes of a layered soil."""

from __future__ import annotations

import math
import sys

import numpy as np

from clmfit.cli._output import check_outputs
from clmfit.cli._soil_options import add_soil_args, soil_from_args
from clmfit.errors import InputError
from clmfit.files.atomic import STDOUT
from clmfit.plotting import save_figure
from clmfit.soil.dispersion import MAX_MODES, dispersion
from clmfit.soil.profile import SoilProfile

HELP = "dispersion curves: phase and group velocity of a soil's Rayleigh modes"
DESCRIPTION = f"""\
Phase and group velocity of the first Rayleigh modes (0: the fundamental) of a homogeneous or
layered soil against frequency, from the layers' stiffness matrices, for the elastic soil: the
damping (--beta or --xi, or the profile's) is recorded but does not change the curves, and
may be left out. A mode below its cut-off, or faster than the half-space's shear waves
(leaky), is nan. See docs/dispersion.md.

examples:
  clmfit dispersion --E 20e6 --rho 1800 --nu 0.35 --beta 4e-4 -o d.csv
  clmfit dispersion --E 20e6 --rho 1800 --nu 0.35 --beta 4e-4 -o - | head
  clmfit dispersion --profile layers.csv --fmin 0.5 --fmax 100 --df 0.5 --modes 3 \\
      -o d.csv --json d.json --plot d.png

At most {MAX_MODES} modes.
"""

#: Most frequencies of one run.
MAX_FREQUENCIES = 10_000


def add_args(p):
    """Add the options of ``clmfit dispersion`` to its parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    add_soil_args(p, "stiffness-proportional damping beta [s] (recorded; the curves are those "
                     "of the elastic soil)",
                  "hysteretic damping ratio instead of --beta (recorded)")
    fr = p.add_argument_group("frequencies")
    fr.add_argument("--fmin", type=float, default=1.0, metavar="HZ", help="first [Hz] (default 1)")
    fr.add_argument("--fmax", type=float, default=100.0, metavar="HZ",
                    help="last [Hz] (default 100)")
    fr.add_argument("--df", type=float, default=1.0, metavar="HZ", help="step [Hz] (default 1)")
    p.add_argument("--modes", type=int, default=1,
                   help=f"number of modes, 1 (the fundamental) to {MAX_MODES} (default 1)")
    p.add_argument("-o", "--output", metavar="CSV",
                   help="dispersion CSV to write ('-': standard output)")
    p.add_argument("--json", metavar="FILE", help="JSON summary")
    p.add_argument("--plot", metavar="PNG", help="figure: phase and group velocity")


def profile_from_args(args) -> SoilProfile:
    """The soil of the options: a profile file, or --E --rho --nu with at most one damping.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options: ``profile``, or ``E``, ``rho``, ``nu`` and at most one of ``beta``
        and ``xi`` (none: β = 0), each checked as ``clmfit soil`` checks it.

    Returns
    -------
    SoilProfile
        The soil.
    """
    return soil_from_args(args, damping_required=False)


def frequencies_from_args(args) -> np.ndarray:
    """fmin, fmin + df, …, up to fmax (included when on the grid) [Hz].

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options ``fmin``, ``fmax``, ``df`` [Hz].

    Returns
    -------
    numpy.ndarray
        The frequencies [Hz], at most :data:`MAX_FREQUENCIES`.
    """
    for name in ("fmin", "fmax", "df"):
        v = getattr(args, name)
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"--{name} {v:g}: expected a positive frequency [Hz]")
    if args.fmin > args.fmax:
        raise InputError(f"--fmin {args.fmin:g} must not be above --fmax {args.fmax:g} [Hz]")
    steps = (args.fmax - args.fmin) / args.df * (1 + 1e-12)
    if steps >= MAX_FREQUENCIES:
        raise InputError(f"--df {args.df:g}: more than {MAX_FREQUENCIES} frequencies from "
                         f"--fmin {args.fmin:g} to --fmax {args.fmax:g} Hz; give a larger --df")
    return args.fmin + args.df * np.arange(math.floor(steps) + 1)


def run(args) -> int:
    """Run ``clmfit dispersion`` with the parsed options ``args``; return the exit code (0)."""
    check_outputs(args, {"output": "-o", "json": "--json", "plot": "--plot"},
                  figures=("plot",), inputs=[args.profile] if args.profile else [],
                  no_stdout={"json": "the JSON summary"})
    if not 1 <= args.modes <= MAX_MODES:
        raise InputError(f"--modes {args.modes}: expected 1 to {MAX_MODES}")
    profile = profile_from_args(args)
    curves = dispersion(profile, frequencies_from_args(args), args.modes)
    if args.output:
        curves.save(args.output)
    if args.json:
        curves.save_summary(args.json)
    if args.plot:
        save_figure(curves.plot(), args.plot)
    print(curves, file=sys.stderr if args.output == STDOUT else sys.stdout)
    return 0

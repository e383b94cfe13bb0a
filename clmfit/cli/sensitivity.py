"""``clmfit sensitivity``: normalised sensitivity of each CLM parameter to each soil property."""

from __future__ import annotations

from clmfit.errors import InputError

HELP = "normalised sensitivity of the parameters to E, rho, nu, beta from the networks (Figure 9)"
DESCRIPTION = """\
Evaluate, with the networks' analytic gradients on a Latin-hypercube sample of the training
range, R = (dp/ds)(range of s)/(spread of p) (how far s alone moves p across the range, the
plotted figure), each input's share of mean |R|, and the elasticity S = (dp/ds)(s/p) (where p
is not near zero); print their means and optionally plot R.

example:
  clmfit sensitivity --sensitivity-plot figure9.png
"""

#: Largest ``--samples``: about 4 s and 0.2 GB on a 2-core machine.
MAX_SAMPLES = 200_000
#: Measured cost of one soil of the sample: seconds and bytes (shipped weights, H = 20).
_SECONDS_PER_SOIL = 2e-5
_BYTES_PER_SOIL = 850


def add_args(p):
    """Add the options of ``clmfit sensitivity`` to its parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The parser of ``clmfit sensitivity``.
    """
    p.add_argument("--weights", help="weights JSON (default: the weights shipped with clmfit)")
    p.add_argument("--sensitivity-plot", "--plot", dest="plot", metavar="PNG",
                   help="write the bar chart (Figure 9; .png, .pdf or .svg); --plot is the "
                   "same option")
    p.add_argument("--samples", type=int, default=2000,
                   help=f"soils in the sample (2000, at most {MAX_SAMPLES})")
    p.add_argument("--seed", type=int, default=0, help="seed of the sample, an integer >= 0 (0)")


def run(args) -> int:
    """Run ``clmfit sensitivity`` with the parsed options ``args``; return the exit code (0)."""
    from clmfit.cli._output import check_outputs
    from clmfit.surrogate.weights import load_weights

    check_samples(args.samples, args.seed)
    check_outputs(args, {"plot": "--sensitivity-plot"}, figures=("plot",),
                  inputs=[args.weights] if args.weights else [])
    report_sensitivity(load_weights(args.weights), args.plot, args.samples, args.seed)
    return 0


def check_samples(samples: int, seed: int) -> None:
    """Refuse a sample size outside 1..:data:`MAX_SAMPLES` or a negative seed (InputError).

    Parameters
    ----------
    samples : int
        Soils in the sample (``--samples``).
    seed : int
        Its random seed (``--seed``).
    """
    from clmfit.checks import check_count

    if samples > MAX_SAMPLES:
        raise InputError(
            f"--samples {samples}: at most {MAX_SAMPLES} (that many soils would take about "
            f"{_SECONDS_PER_SOIL * samples:.3g} s and {_BYTES_PER_SOIL * samples / 2**30:.3g} "
            "GiB; the mean sensitivities settle within a few thousand)")
    check_count(samples, "--samples", 1, MAX_SAMPLES)
    check_count(seed, "--seed", 0)


def report_sensitivity(model, plot=None, samples: int = 2000, seed: int = 0) -> dict:
    """Print the sensitivity table (and plot it); return it as a dict.

    Parameters
    ----------
    model : Surrogate
        The networks.
    plot : str or os.PathLike, optional
        The figure's file (default: no figure).
    samples : int
        Soils in the sample (default 2000).
    seed : int
        Its random seed (default 0).

    Returns
    -------
    dict
        The sensitivities (:meth:`Sensitivity.to_dict`).
    """
    from clmfit.surrogate.sensitivity import sensitivity_with_figure

    check_samples(samples, seed)
    res = sensitivity_with_figure(model, plot, samples, seed)
    print(res)
    return res.to_dict()

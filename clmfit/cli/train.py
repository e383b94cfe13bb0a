"""``clmfit train``: train the five networks on a dataset and write the weights file."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from clmfit.checks import check_count
from clmfit.errors import InputError
from clmfit.surrogate.mlp import LIMITS

HELP = "train the five networks on a dataset; write the weights JSON and a validation report"
DESCRIPTION = """\
Train one 4 -> H -> 1 sigmoid network per CLM parameter on the successful rows of a dataset
written by 'clmfit dataset' (or any CSV with columns E_pa,rho_kgm3,nu,beta_s,m_f,k_f,d_f,k_c,d_c),
with a seeded train/validation split and early stopping, and write the weights as JSON. With a
column m_f_unc (the fit's m_f without m_f >= 0; 'clmfit dataset' writes it) the m_f network is
trained on it and predicts max(0, network); without it, on m_f itself (with a note).

examples:
  clmfit train datasets/training.csv -o weights.json --test datasets/heldout.csv
  clmfit train datasets/training.csv -o weights.json --export-matrices matrices/ \\
      --sensitivity --sensitivity-plot figure9.png
"""


def add_args(p):
    """Add the options of ``clmfit train`` to its parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The parser of ``clmfit train``.
    """
    p.add_argument("dataset", help="training dataset CSV")
    p.add_argument("-o", "--output", required=True, help="weights JSON to write")
    p.add_argument("--hidden", type=int, default=20, help="hidden units per network "
                   f"(default 20, at most {LIMITS['hidden'][1]})")
    p.add_argument("--seed", type=int, default=0, help="seed of the split and the initial "
                   "weights, an integer >= 0 (default 0)")
    p.add_argument("--val-fraction", type=float, default=0.2,
                   help="share of soils held back for validation/early stopping, strictly "
                   "between 0 and 1 (default 0.2)")
    p.add_argument("--optimizer", choices=("lbfgs", "adam"), default="lbfgs")
    p.add_argument("--max-iter", type=int, default=4000, help="iterations per run "
                   f"(default 4000, at most {LIMITS['max_iter'][1]})")
    p.add_argument("--patience", type=int, default=400,
                   help="early stopping: iterations without a better validation loss (400)")
    p.add_argument("--restarts", type=int, default=3, help="initialisations per network "
                   f"(3, at most {LIMITS['restarts'][1]})")
    p.add_argument("--weighting", choices=("none", "relative"), default="none",
                   help="loss: plain mean squared error (default, the paper's) or weighted "
                   "towards small values by 1/max(|target|, 0.3 max)^2")
    p.add_argument("--test", metavar="CSV", help="held-out dataset: report and record the "
                   "relative errors on it")
    p.add_argument("--export-matrices", metavar="DIR",
                   help="write W1, W2 of each network as CSV and Markdown into this folder "
                   "(created if its parent exists)")
    p.add_argument("--sensitivity", action="store_true",
                   help="print the normalised sensitivities over the training range")
    p.add_argument("--sensitivity-plot", metavar="PNG",
                   help="plot them (Figure 9; .png, .pdf or .svg)")


#: Above this estimated training time [s] the estimate is printed before training starts.
ANNOUNCE_SECONDS = 20.0
#: Longest estimated training accepted [s] (the defaults on 600 soils: about 2.5 min).
MAX_SECONDS = 24 * 3600.0


def check_args(args) -> None:
    """Every option and output of ``train``, before any work (:class:`InputError`).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``clmfit train``.
    """
    from clmfit.cli._output import check_folder_output, check_outputs

    for dest, option in (("hidden", "--hidden"), ("max_iter", "--max-iter"),
                         ("patience", "--patience"), ("restarts", "--restarts")):
        check_count(getattr(args, dest), option, *LIMITS[dest])
    check_count(args.seed, "--seed", 0)
    if not 0 < args.val_fraction < 1:
        raise InputError(f"--val-fraction {args.val_fraction:g}: expected a number strictly "
                         "between 0 and 1 (default 0.2)")
    check_outputs(args, {"output": "-o", "sensitivity_plot": "--sensitivity-plot"},
                  figures=("sensitivity_plot",), inputs=[args.dataset, args.test],
                  no_stdout={"output": "the weights JSON (train prints its report there)"})
    if args.export_matrices is not None:
        check_folder_output(args.export_matrices, "--export-matrices",
                            inputs=[args.dataset, args.test, args.output])


def run(args) -> int:
    """Run ``clmfit train`` with the parsed options ``args``; return the exit code (0)."""
    from clmfit import progress
    from clmfit.surrogate.dataset_table import read_dataset
    from clmfit.surrogate.training import (
        check_training_data,
        error_summary,
        estimate_seconds,
        split_sizes,
        train_surrogate,
    )
    from clmfit.surrogate.weights import save_weights

    check_args(args)
    data = read_dataset(args.dataset)
    test = read_dataset(args.test) if args.test else None
    if data.m_f_unc is None:
        print(f"note: {args.dataset} has no m_f_unc column (a version 1 dataset): the m_f "
              "network is trained on the constrained m_f, whose kink at 0 it rounds off, and "
              "is not clipped; recompute the dataset with 'clmfit dataset' to train it on "
              "m_f_unc", file=sys.stderr)
    check_training_data(data.soils, str(args.dataset))
    n_train, n_val = split_sizes(data.soils.shape[0], args.val_fraction)
    seconds = estimate_seconds(data.soils, data.parameters[:, 1], n_val, hidden=args.hidden,
                               max_iter=args.max_iter, restarts=args.restarts,
                               optimizer=args.optimizer)
    if seconds > MAX_SECONDS:
        raise InputError(
            f"--hidden {args.hidden}, --max-iter {args.max_iter}, --restarts {args.restarts} "
            f"on {n_train} soils: estimated at most {_duration(seconds)} of training, above "
            f"the {_duration(MAX_SECONDS)} clmfit accepts; lower one of them")
    if seconds > ANNOUNCE_SECONDS:
        print(f"training 5 networks x {args.restarts} restart(s) x up to {args.max_iter} "
              f"iterations on {n_train} soils: estimated at most {_duration(seconds)} "
              "(early stopping usually ends sooner)", file=sys.stderr)
    settings = data.header.get("settings")
    info = {
        "dataset": {"file": Path(args.dataset).name, "sha256": data.sha256,
                    "rows": int(data.soils.shape[0]), "failed_rows": data.n_failed,
                    "design": data.header.get("design")},
        "settings": settings,
        "stand_in": not (isinstance(settings, dict)
                         and settings.get("model") == "clmfit.soil.foundation_spectra"),
    }
    if data.misfit is not None:  # predict says where the direct fit itself is poor
        from clmfit.surrogate.fit_quality import quality_table

        info["fit_quality"] = quality_table(data.soils, data.misfit)
    with progress.Progress(5 * args.restarts * args.max_iter, "training") as bar:
        model = train_surrogate(
            data.soils, data.parameters, hidden=args.hidden, seed=args.seed,
            val_fraction=args.val_fraction, optimizer=args.optimizer, max_iter=args.max_iter,
            patience=args.patience, restarts=args.restarts, weighting=args.weighting,
            info=info, m_f_unc=data.m_f_unc, progress=bar.update,
        )
    tr = model.info["training"]
    if data.m_f_unc is not None:
        print("m_f: network trained on m_f_unc (the fit without m_f >= 0), prediction "
              "max(0, network)")
    print(f"trained 5 networks (H={args.hidden}, {args.optimizer}, seed {args.seed}) on "
          f"{tr['n_train']} soils, validated on {tr['n_val']} ({args.dataset}, "
          f"sha256 {data.sha256[:12]})")
    print(summary_table("validation", model.info["validation"], model))
    if test is not None:
        outside = model.outside_range(test.soils).any(axis=1)
        held = error_summary(model.predict(test.soils), test.parameters)
        model.info["heldout"] = {"file": Path(args.test).name, "sha256": test.sha256,
                                 "rows": int(test.soils.shape[0]),
                                 "outside_training_range": int(outside.sum()), "errors": held}
        print(summary_table(f"held-out ({args.test}, {test.soils.shape[0]} soils)", held))
    if args.sensitivity or args.sensitivity_plot:
        from clmfit.surrogate.sensitivity import sensitivity_with_figure

        res = sensitivity_with_figure(model, args.sensitivity_plot)
        print(res)
        model.info["sensitivity"] = res.to_dict()
    save_weights(args.output, model)
    if args.export_matrices:
        from clmfit.surrogate.export import export_matrices

        export_matrices(model, args.export_matrices)
    if model.info["stand_in"]:
        print("note: the dataset was not computed with clmfit's soil solver "
              f"(model {settings.get('model') if isinstance(settings, dict) else 'unknown'})",
              file=sys.stderr)
    return 0


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min" if seconds < 7200 else f"{seconds / 3600:.0f} h"


def _percent(value: float) -> str:
    """A fraction as a percentage in 9 characters, "n/a" where it is undefined."""
    return f"{100 * value:8.3f}%" if math.isfinite(value) else f"{'n/a':>9}"


def summary_table(title: str, errors: dict, model=None) -> str:
    """Median, 95th percentile and maximum relative error per parameter, as text.

    Parameters
    ----------
    title : str
        The first line's title (e.g. ``"validation"``).
    errors : dict
        The statistics of :func:`clmfit.surrogate.training.error_summary`.
    model : Surrogate, optional
        Adds each network's output scale and why.

    Returns
    -------
    str
        The table.
    """
    from clmfit.model import PARAMETER_NAMES
    from clmfit.tables import in_table1_units, unit

    lines = [f"{title}: relative error against direct calibration; p95 of |error|",
             f"  {'':6}{'median':>9}{'p95':>9}{'max':>9}{'p95 |err|':>17}"
             + ("  output scale" if model else "")]
    for k, name in enumerate(PARAMETER_NAMES):
        e = errors[name]
        row = (f"  {name:6}{_percent(e['median'])}{_percent(e['p95'])}{_percent(e['max'])}"
               f"{in_table1_units(name, e['p95_abs']):10.3f} {unit(name):6}")
        if model is not None:
            reason = model.info["training"]["networks"][name]["scale_reason"].split(":")[0]
            row += f"  {model.output_offsets[k]:+.4g} + {model.output_scales[k]:.4g} y ({reason})"
        if e.get("near_zero"):
            row += (f"  [{e['near_zero']} soil(s) with {name} ~ 0 left out "
                    f"({e.get('near_zero_predicted_zero', 0)} predicted exactly 0): largest "
                    f"error there {e['max_abs_error_near_zero']:.3g} SI]")
        lines.append(row)
    return "\n".join(lines)

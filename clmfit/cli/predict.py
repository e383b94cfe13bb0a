"""``clmfit predict``: CLM parameters of soils from the trained networks."""

from __future__ import annotations

import csv
import io
import json
import sys
import warnings

from clmfit.errors import ClmfitWarning, InputError
from clmfit.io.soils_csv import output_columns, read_soils_csv

HELP = "predict the five CLM parameters of soils (E, rho, nu, beta) with the trained networks"
DESCRIPTION = """\
Evaluate the five networks for one soil (--E --rho --nu --beta) or for every row of a CSV with
columns E_pa,rho_kgm3,nu,beta_s (all SI). The output CSV repeats the input columns and adds
m_f,k_f,d_f,k_c,d_c in SI units. Input columns that hold a direct calibration (those of a
clmfit dataset: m_f..d_c, m_f_unc, rel_rms_p1, rel_rms_p2, status, active_constraints, solver,
solver_s, fit_s, error) are kept, renamed direct_<name>, so that no row mixes the two sources.

Every soil is checked before any work as `clmfit soil` checks it: a non-physical value is
refused naming the option (or the file, line and column), a value outside the typical range of
soils warns, and so does a soil outside the networks' training range (they extrapolate there).
--json writes a calibration JSON (format clmfit-calibration) with the predicted parameters;
"-" as -o, --json or --table1 means standard output.

examples:
  clmfit predict --E 160e6 --rho 1600 --nu 0.30 --beta 4e-4
  clmfit predict --csv soils.csv -o params.csv
  clmfit predict --table1 table1.md      # networks next to a direct calibration, Table 1 soil
"""

#: The options of one soil, by property.
SOIL_OPTIONS = {"E_pa": "--E", "rho_kgm3": "--rho", "nu": "--nu", "beta_s": "--beta"}


def add_args(p):
    """Add the options of ``clmfit predict`` to its parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The parser of ``clmfit predict``.
    """
    p.add_argument("--E", type=float, help="Young's modulus [Pa]")
    p.add_argument("--rho", type=float, help="density [kg/m3]")
    p.add_argument("--nu", type=float, help="Poisson's ratio [-]")
    p.add_argument("--beta", type=float, help="stiffness-proportional damping beta [s]")
    p.add_argument("--csv", metavar="FILE", help="soils, columns E_pa,rho_kgm3,nu,beta_s")
    p.add_argument("-o", "--output", metavar="FILE", help="output CSV (default: stdout)")
    p.add_argument("--json", metavar="FILE", help="one soil: write a calibration JSON of the "
                   "predicted parameters")
    p.add_argument("--weights", metavar="FILE",
                   help="weights JSON (default: the weights shipped with clmfit)")
    p.add_argument("--table1", nargs="?", const="", metavar="FILE",
                   help="compare with a direct calibration of the solver's spectra for the "
                   "soil given (default the paper's Table 1 soil); save as Markdown to FILE")


def run(args) -> int:
    """Run ``clmfit predict`` with the parsed options ``args``; return the exit code (0)."""
    from clmfit.cli._output import check_outputs
    from clmfit.surrogate.weights import load_weights

    outputs = {"output": "-o", "json": "--json"}
    if args.table1:
        outputs["table1"] = "--table1"
    check_outputs(args, outputs, inputs=[p for p in (args.csv, args.weights) if p])
    single = {f: getattr(args, opt.lstrip("-")) for f, opt in SOIL_OPTIONS.items()}
    given = [f for f, v in single.items() if v is not None]
    if args.csv and given:
        raise InputError("give either --csv or --E --rho --nu --beta, not both")
    if args.table1 is not None:
        if args.csv or args.output or args.json:
            raise InputError("--table1 compares one soil; it takes no --csv, -o or --json")
        soil = _soil_from_options(single) if given else None
        return _table1(load_weights(args.weights), soil, args.table1)
    if args.csv:
        if args.json:
            raise InputError("--json is for one soil; for a CSV use -o")
        header, rows, soils = read_soils_csv(args.csv)
        return _many(load_weights(args.weights), args.csv, header, rows, soils, args)
    if args.output:
        raise InputError("-o is for --csv; for one soil use --json")
    soil = _soil_from_options(single)
    return _one(load_weights(args.weights), soil, args)


def _soil_from_options(single: dict) -> list:
    """The soil of --E --rho --nu --beta, each checked (one line naming the option)."""
    from clmfit.soil.properties import check_soil

    missing = [SOIL_OPTIONS[f] for f, v in single.items() if v is None]
    if missing:
        raise InputError(f"missing {' '.join(missing)} (or give --csv FILE)")
    return list(check_soil(single, names=SOIL_OPTIONS).values())


def _describe(model) -> str:
    s = model.info.get("settings")
    if not isinstance(s, dict):
        return "soil model geometry and band: not recorded in the weights file"
    f = s.get("freq_hz") or [float("nan")]
    fmin = s.get("fmin_hz")
    band = f"{min(f) if fmin is None else max(fmin, min(f)):g}-{s.get('fmax_hz'):g} Hz"
    geom = ", ".join(f"{k}={v}" for k, v in (s.get("geometry") or {}).items())
    label = "" if not model.info.get("stand_in", False) else " [NOT the clmfit soil solver]"
    return (f"trained on: {s.get('model')}{label}; geometry {geom}; fit band {band}, "
            f"{s.get('weighting')} weighting")


def _warn_range(model, soils, values) -> list[str]:
    """Warn, one line each, of predictions that break the constraints, soils outside the
    training range and soils whose direct fit would be poor; return the lines.
    """
    from clmfit.surrogate.fit_quality import poor_fit_line
    from clmfit.surrogate.predictor import INPUT_NAMES, violates_constraints

    said = []
    bad = violates_constraints(values)
    if bad.any():
        said.append(f"{int(bad.sum())} prediction(s) break the stability or passivity "
                    "constraints (k_f + 4 k_c >= 0, d_f + 4 d_c >= 0, ...)")
    out = model.outside_range(soils)
    if out.any():
        cols = [INPUT_NAMES[k] for k in range(4) if out[:, k].any()]
        said.append(f"{int(out.any(axis=1).sum())} soil(s) outside the training range in "
                    f"{', '.join(cols)}; the networks extrapolate there")
    said += [line for line in (poor_fit_line(model, soils),) if line]
    for line in said:
        warnings.warn(line, ClmfitWarning, stacklevel=2)
    return said


def _provenance(model, args, soil=None, inputs=()):
    """The prediction's provenance: the soil, the predicted set, the networks' geometry and
    band, the weights file.
    """
    import hashlib
    from importlib import resources

    from clmfit.provenance import Provenance, file_record
    from clmfit.surrogate.predictor import INPUT_NAMES
    from clmfit.surrogate.weights import SHIPPED

    s = model.info.get("settings") or {}
    f = s.get("freq_hz") or []
    band = [max(s.get("fmin_hz") or min(f), min(f)), s.get("fmax_hz") or max(f)] if f else None
    if args.weights:
        weights = file_record(args.weights, "weights")
    else:
        data = resources.files("clmfit").joinpath("data", SHIPPED).read_bytes()
        weights = {"file": f"clmfit/data/{SHIPPED}", "sha256": hashlib.sha256(data).hexdigest(),
                   "kind": "weights"}
    return Provenance(
        "prediction", dict(zip(INPUT_NAMES, map(float, soil), strict=True)) if soil is not None
        else {}, {"name": "clm", "source": f"the networks of {weights['file']}"},
        (s.get("geometry") or {}).get("spacing_m"), tuple(band) if band else None,
        valid={"band_hz": band} if band else {}, inputs=(weights, *inputs))


def _one(model, soil, args) -> int:
    from clmfit import __version__
    from clmfit.files.atomic import STDOUT, atomic_write
    from clmfit.fit import CALIBRATION_FORMAT, CALIBRATION_VERSION
    from clmfit.model import PARAMETER_NAMES, CLMParameters
    from clmfit.surrogate.predictor import INPUT_NAMES
    from clmfit.tables import parameter_lines

    values = model.predict([soil])[0]
    said = _warn_range(model, [soil], values[None, :])
    text = [_describe(model), parameter_lines(CLMParameters.from_array(values))]
    # with the JSON on standard output, the summary goes to stderr
    print("\n".join(text), file=sys.stderr if args.json == STDOUT else sys.stdout)
    if args.json:
        doc = {
            "format": CALIBRATION_FORMAT,
            "version": CALIBRATION_VERSION,
            "clmfit_version": __version__,
            "parameters": dict(zip(PARAMETER_NAMES, map(float, values), strict=True)),
            "source": {"method": "clmfit predict",
                       "weights": args.weights or "clmfit/data/weights.json",
                       "soil": dict(zip(INPUT_NAMES, map(float, soil), strict=True)),
                       "settings": model.info.get("settings"),
                       "outside_training_range": bool(model.outside_range([soil]).any())},
            "warnings": said,
        }
        prov = _provenance(model, args, soil)
        doc["provenance"] = prov.with_(model={**prov.model, "values": doc["parameters"]},
                                       kind="calibration").to_dict()
        with atomic_write(args.json) as fh:
            fh.write(json.dumps(doc, indent=2, allow_nan=False) + "\n")
    return 0


def _many(model, path, header, rows, soils, args) -> int:
    from clmfit.files.atomic import STDOUT, atomic_write
    from clmfit.model import PARAMETER_NAMES

    values = model.predict(soils, check=False)  # checked by read_soils_csv
    _warn_range(model, soils, values)
    from clmfit.provenance import file_record

    buf = io.StringIO()
    prov = _provenance(model, args, inputs=(file_record(path, "soils"),))
    buf.write(f"# provenance: {prov.to_text()}\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([*output_columns(header, str(path)), *PARAMETER_NAMES])
    for fields, v in zip(rows, values, strict=True):
        w.writerow([*fields, *(repr(float(x)) for x in v)])
    with atomic_write(args.output or STDOUT) as fh:
        fh.write(buf.getvalue())
    print(f"{path}: {len(rows)} soil(s) predicted", file=sys.stderr)
    return 0


def _table1(model, soil, save) -> int:
    from clmfit.files.atomic import STDOUT, atomic_write
    from clmfit.surrogate.compare import TABLE1_SOIL, compare, comparison_table

    cmp = compare(model, tuple(soil) if soil else TABLE1_SOIL)
    out = sys.stderr if save == STDOUT else sys.stdout
    print(_describe(model), file=out)
    print(comparison_table(cmp), end="", file=out)
    if save:
        with atomic_write(save) as fh:
            fh.write(comparison_table(cmp, markdown=True))
    return 0

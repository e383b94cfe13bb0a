"""``clmfit simulate``: a vehicle running over the track on a Winkler, Lysmer, CLM, extended
CLM or chains foundation.
"""

from __future__ import annotations

import math
import sys
import warnings
from pathlib import Path

from clmfit.checks import check_count
from clmfit.cli._aliases import deprecated_alias
from clmfit.cli._chains_file import split_chains
from clmfit.cli._input import add_allow_mismatch
from clmfit.cli._output import check_outputs
from clmfit.cli._track import add_track_args, track_from_args
from clmfit.errors import ClmfitWarning, InputError
from clmfit.files.atomic import STDOUT
from clmfit.io.simulation_files import CSV_COLUMNS  # noqa: F401 (the columns, named here too)
from clmfit.progress import Progress
from clmfit.provenance import TABLE1_SET
from clmfit.run.pass_window import FORCES_LENGTH_M
from clmfit.studies import FOUNDATION_NAMES

HELP = "time-domain run of a vehicle or a train over the track (Hertz contact, Newmark)"
DESCRIPTION = """\
Time-domain run of the paper's single-axle half-bogie (Figure 10) over a ballasted track on a
winkler, lysmer, clm, clm-extended or clm-chains foundation (section 4, Figures 10-12). One rail is
modelled: it carries half the axle (half of every vehicle mass, spring and damper). Implicit
Newmark (average acceleration), nonlinear Hertz contact solved by Newton's method each step.
Deflections are positive downwards everywhere (printout, CSV, JSON, figures).

clm-extended is the extended CLM of clmfit calibrate --extended (--params x.json): its
couplings to K neighbours and its internal dofs in the finite track (docs/extended.md).
clm-chains is the CLM with internal mass chains of clmfit calibrate --extended --speeds
(--params chains.json; the default foundation with such a file): one dof per chain and sleeper,
joined to the neighbours' (docs/critical_speed.md, Time-stepping the chains).

The lysmer foundation is the CLM set without coupling (k_c = d_c = 0) unless --lysmer-params
gives a Lysmer set fitted to the soil (clmfit calibrate --lysmer); the output names which.

--train thalys|ice|freight|metro|FILE runs a whole train: the shipped ones (clmfit/data/trains/,
each with its source) are whole vehicles, car bodies and bogie frames that bounce and pitch on
primary and secondary suspensions, the Thalys articulated on Jacobs bogies; one rail carries
half of each vehicle. A FILE is a train JSON of version 2 (whole vehicles, docs/simulate.md) or
of version 1 (axle positions and loads, e.g. datasets/trains/thalys.json: each axle an
independent half-bogie whose car-body share gives its static load).

--irregularity names the rail's unevenness: a measured profile, a
measured PSD, or a standard spectrum (fra-1 ... fra-6: FRA classes, coefficients as quoted in
the literature, not confirmed; german-low, german-high; iso3095: the ISO 3095 roughness limit).
Both rails are drawn with --seed and a --coherence between them, from v/f_max (the band the
time step resolves) to 50 m, through the Hertz patch's contact filter 2 J1(ka)/(ka); the run
is on their mean and states the spectrum, seed, coherence and band (docs/simulate.md). By
default a pass with --forces runs on german-low (seed 0, coherence 1: dynamic axle loads for
the free field), any other run on a smooth rail; --irregularity smooth asks for none.

--forces FILE writes the force of the track on each foundation's soil (both rails, every
--forces-dt) under a --forces-length window, for clmfit vibration; the track is then sized for
the whole pass unless --sleepers is given.

examples:
  clmfit simulate --speed 300 --foundation clm --params params.json -o run.csv --plot deflection.png
  clmfit simulate --speed 300 --compare lysmer,clm --soil-ratio 0.3,1.6 --plot figure11.png
  clmfit simulate --foundation clm-extended --params extended.json --json run.json
  clmfit simulate --compare clm,clm-extended --params clm.json --params extended.json
  clmfit simulate --speed 200 --params datasets/chains_soft.json --json run.json
  clmfit simulate --speed 300 --animate track.gif
  clmfit simulate --speed 300 --train thalys --forces forces.csv
  clmfit simulate --speed 100 --train freight --foundation winkler
  clmfit simulate --train thalys --irregularity fra-5 --coherence 0.5 --seed 3 --forces f.csv
"""

FOUNDATION_CHOICES = FOUNDATION_NAMES

#: Plausible Hertz constants [N/m^1.5] (steel wheels on steel rails are ~1e11).
HERTZ_RANGE = (1e9, 1e13)


def add_args(p) -> None:
    """Options of ``clmfit simulate``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The parser of ``clmfit simulate``.
    """
    p.add_argument("--speed", type=float, default=300.0, help="vehicle speed [km/h] (300)")
    p.add_argument("--foundation", choices=FOUNDATION_CHOICES, default=None,
                   help="foundation under the ballast (clm; clm-chains when --params is a "
                        "chains calibration)")
    p.add_argument("--compare", metavar="LIST",
                   help="comma-separated foundations to run one after the other, e.g. lysmer,clm")
    p.add_argument("--soil-ratio", metavar="LIST",
                   help="comma-separated ratios k_b/k_f, e.g. 0.3,1.6; the foundation set of each "
                        "is the base set with the soil modulus scaled (see docs)")
    p.add_argument("--params", metavar="FILE", action="append", default=[],
                   help="CLM calibration JSON (default: the paper's Table 1, manual), an "
                        "extended one (clmfit calibrate --extended) for clm-extended, or a "
                        "chains one (clmfit calibrate --extended --speeds) for clm-chains; give "
                        "it once for each")
    p.add_argument("--lysmer-params", metavar="FILE",
                   help="Lysmer calibration JSON (clmfit calibrate --lysmer); without it the "
                        "lysmer foundation is the CLM set with k_c = d_c = 0")
    add_track_args(p)
    add_allow_mismatch(p)
    p.add_argument("--vehicle", metavar="FILE",
                   help="JSON of the axle: m_c, m_b, m_w, k_1, d_1, k_2, d_2 (SI, per axle)")
    p.add_argument("--sleepers", type=int,
                   help="sleepers in the track (100; with --train or --forces: what the pass "
                        "needs)")
    p.add_argument("--elements-per-bay", type=int, default=4,
                   help="rail beam elements per sleeper bay (4)")
    p.add_argument("--clearance", type=float, default=6.0,
                   help="distance of the run's start and end from the rail ends [m] (6)")
    p.add_argument("--dt", type=float, help="time step [s] (default: from --dt-fmax)")
    p.add_argument("--dt-fmax", type=float, default=500.0, metavar="HZ",
                   help="frequency that sets the time step: dt gives 20 steps per period of it "
                        "[Hz] (500)")
    deprecated_alias(p, "--fmax", "--dt-fmax", type=float)
    p.add_argument("--hertz", type=float, metavar="C_H",
                   help="Hertz constant [N/m^1.5] (default: from the wheel and rail radii)")
    p.add_argument("--irregularity", metavar="FILE|NAME",
                   help="rail profile CSV (x_m,z_m), a track PSD CSV "
                        "(wavenumber_rad_m,psd_m2_per_rad_m), smooth, or a spectrum whose two "
                        "rails are drawn: fra-1 ... fra-6, german-low, german-high, iso3095 "
                        "(default: german-low for a pass with --forces, else smooth)")
    p.add_argument("--seed", type=int, default=0, help="seed of a random profile, >= 0 (0)")
    p.add_argument("--coherence", type=float, default=1.0, metavar="G2",
                   help="magnitude-squared coherence of the two drawn rails, 0 to 1; the model "
                        "runs on their mean (1: identical rails)")
    p.add_argument("--wheel-unevenness", metavar="NAME|MM",
                   help="wheel out-of-roundness, periodic with the circumference: a spectrum "
                        "name (e.g. iso3095) or an RMS per wheel [mm] of the iso3095 shape")
    p.add_argument("--wheel-flat", metavar="D,L[,AXLE]",
                   help="a wheel flat (1 - cos form): depth and length [mm], on AXLE (1, the "
                        "lead); it meets the rail at the window's middle (without --forces, "
                        "the track's) and every circumference from the window's start")
    p.add_argument("--dipped-joint", metavar="D,A[,X]",
                   help="a dipped rail joint (a V): depth [mm] and dip angle of each side "
                        "[mrad], at X [m] (the window's middle; without --forces, the "
                        "track's)")
    p.add_argument("-o", "--output", metavar="CSV", help="time histories ('-': standard output)")
    p.add_argument("--json", metavar="FILE", help="summary figures ('-': standard output)")
    p.add_argument("--plot", metavar="PNG", help="deflection plot (Figure 11 with --compare)")
    p.add_argument("--animate", metavar="GIF", help="animation of the passage (Figure 12)")
    p.add_argument("--frames", type=int, default=60, help="frames of the animation (60)")
    p.add_argument("--train", metavar="NAME|FILE",
                   help="a shipped train, thalys, ice, freight or metro (whole vehicles), or a "
                        "train JSON (default: the single half-bogie)")
    p.add_argument("--forces", metavar="CSV",
                   help="soil forces under the --forces-length window, both rails (forces "
                        "CSV v1, for clmfit vibration)")
    p.add_argument("--forces-dt", type=float, default=1e-3, metavar="S",
                   help="time step of the soil forces [s] (0.001)")
    p.add_argument("--forces-length", type=float, default=FORCES_LENGTH_M, metavar="M",
                   help="length of the window whose soil forces are written [m] "
                        f"({FORCES_LENGTH_M:g})")
    p.add_argument("--forces-taper", type=_taper, metavar="M|auto",
                   help="fade the soil forces in and out over this length at each end of the "
                        "window [m] (a quarter of --forces-length); auto: fades quiet from 1 Hz "
                        "on the run's soil and a window for receivers up to 64 m and the train "
                        "(it lengthens --forces-length when needed; docs/vibration.md, "
                        "Convergence)")


def _taper(text):
    """``--forces-taper``: a length [m] or ``auto``."""
    return text if text == "auto" else float(text)


def _list(text, option, cast):
    items = [t.strip() for t in text.split(",") if t.strip()]
    if not items:
        raise InputError(f"{option} {text!r}: expected a comma-separated list")
    try:
        return [cast(t) for t in items]
    except ValueError:
        raise InputError(f"{option} {text!r}: expected a comma-separated list of numbers") from None


def _check_options(args) -> None:
    """Option values that need no file, checked before anything is read."""
    check_count(args.seed, "--seed", 0)
    if not (math.isfinite(args.coherence) and 0.0 <= args.coherence <= 1.0):
        raise InputError(f"--coherence {args.coherence:g}: expected a magnitude-squared "
                         "coherence from 0 to 1")
    if args.hertz is not None and not (math.isfinite(args.hertz)
                                       and HERTZ_RANGE[0] <= args.hertz <= HERTZ_RANGE[1]):
        raise InputError(f"--hertz {args.hertz:g}: expected a Hertz constant of "
                         f"{HERTZ_RANGE[0]:g} to {HERTZ_RANGE[1]:g} N/m^1.5")
    if args.dt is not None and not (math.isfinite(args.dt) and args.dt > 0):
        raise InputError(f"--dt {args.dt:g}: expected a positive time step in s")
    if not (math.isfinite(args.dt_fmax) and args.dt_fmax > 0):
        raise InputError(f"--dt-fmax {args.dt_fmax:g}: expected a positive frequency in Hz")
    if args.frames < 1:
        raise InputError(f"--frames {args.frames}: expected at least 1")
    if args.train and args.vehicle:
        raise InputError("--vehicle: the axles of a --train come from its file (its "
                         "'suspension' key); expected one of --vehicle and --train")
    if args.forces and (args.compare or args.soil_ratio):
        raise InputError("--forces: writes the soil forces of one run; expected no --compare "
                         "and no --soil-ratio (run each foundation on its own)")


def _features(args) -> dict:
    """--wheel-unevenness, --wheel-flat, --dipped-joint in SI, as :func:`simulate` takes them."""
    out = {}
    if args.wheel_unevenness:
        try:
            out["wheel_unevenness"] = float(args.wheel_unevenness) * 1e-3
        except ValueError:
            out["wheel_unevenness"] = args.wheel_unevenness
    for option, key, scales in (("--wheel-flat", "wheel_flat", (1e-3, 1e-3, 1.0)),
                                ("--dipped-joint", "dipped_joint", (1e-3, 1e-3, 1.0))):
        text = getattr(args, key)
        if text:
            values = _list(text, option, float)
            if len(values) not in (2, 3):
                raise InputError(f"{option} {text!r}: expected 2 or 3 comma-separated numbers")
            out[key] = tuple(v * f for v, f in zip(values, scales, strict=False))
    return out


def _foundations(args, chains=None) -> list:
    default = "clm-chains" if chains is not None and len(args.params) == 1 else "clm"
    foundations = (_list(args.compare, "--compare", str) if args.compare
                   else [args.foundation or default])
    for f in foundations:
        if f not in FOUNDATION_CHOICES:
            raise InputError(f"--compare: {f!r} is not one of {', '.join(FOUNDATION_CHOICES)}")
    return foundations


def _sets(args) -> dict:
    """The foundations, soil ratios and sets of the options, as :func:`simulate` takes them."""
    from clmfit.track.foundations import read_calibration_set, read_extended_calibration

    chains, chains_origin, _ = split_chains(args.params)
    foundations = _foundations(args, chains)
    ratios = _list(args.soil_ratio, "--soil-ratio", float) if args.soil_ratio else []
    base = extended = None
    origin = extended_origin = ""
    for path in args.params:
        if path == chains_origin:
            continue
        model = read_extended_calibration(path, "--params")
        if (base if model is None else extended) is not None:
            raise InputError(f"--params {path}: a second {'CLM' if model is None else 'extended'}"
                             " calibration; expected at most one of each")
        if model is None:
            base, origin = read_calibration_set(path, "--params", "clm"), path
        else:
            extended, extended_origin = model, path
    lysmer = (read_calibration_set(args.lysmer_params, "--lysmer-params", "lysmer")
              if args.lysmer_params else None)
    for given, path, name in ((lysmer, args.lysmer_params, "lysmer"),
                              (extended, extended_origin, "clm-extended"),
                              (chains, chains_origin, "clm-chains")):
        if given is not None and name not in foundations:
            warnings.warn(f"{path} is not used: the run is on {', '.join(foundations)} "
                          f"(--compare {','.join([*foundations, name])} runs it too)",
                          ClmfitWarning, stacklevel=2)
    return {"parameters": base, "foundations": foundations, "soil_ratios": ratios,
            "lysmer_parameters": lysmer, "origin": origin or TABLE1_SET,
            "lysmer_origin": args.lysmer_params or "", "extended": extended,
            "extended_origin": extended_origin, "chains": chains,
            "chains_origin": chains_origin}


def _irregularity(args):
    """The rail profile of --irregularity: a CSV read here, or the name of a random one."""
    from clmfit.run.irregularity import Irregularity

    if not args.irregularity:
        return "default"  # german-low for a pass with --forces, else a smooth rail
    if Path(args.irregularity).suffix.lower() == ".csv" or Path(args.irregularity).exists():
        from clmfit.io.irregularity_csv import read_irregularity
        from clmfit.io.track_psd_csv import read_track_psd, sniff

        if Path(args.irregularity).is_file():
            with open(args.irregularity, encoding="utf-8", errors="replace") as fh:
                if sniff("".join(fh.readline() for _ in range(200))):
                    return read_track_psd(args.irregularity)
        x, z = read_irregularity(args.irregularity)
        return Irregularity(x, z, source=args.irregularity)
    return args.irregularity


def _train(args, vehicle):
    """The train of --train (None: the single half-bogie of --vehicle)."""
    if not args.train:
        return None
    from clmfit.run.train import load_train

    return load_train(args.train)


def run(args) -> int:
    """Run ``clmfit simulate`` with the parsed options ``args``; return the exit code (0)."""
    from clmfit.plotting import save_figure
    from clmfit.run.vehicle import load_vehicle
    from clmfit.studies import simulate

    inputs = [p for p in (*args.params, args.lysmer_params, args.track, args.vehicle,
                          args.irregularity, args.train) if p]
    check_outputs(args, {"output": "-o", "json": "--json", "plot": "--plot",
                         "animate": "--animate", "forces": "--forces"}, figures=("plot",),
                  suffixes={"animate": (".gif",)}, inputs=inputs)
    _check_options(args)
    info = sys.stderr if STDOUT in (args.output, args.json, args.forces) else sys.stdout
    track, vehicle = track_from_args(args), load_vehicle(args.vehicle)
    result = simulate(**_sets(args), track=track, vehicle=vehicle, train=_train(args, vehicle),
                      speed_kmh=args.speed, n_sleepers=args.sleepers,
                      elements_per_bay=args.elements_per_bay, clearance_m=args.clearance,
                      dt=args.dt, dt_fmax_hz=args.dt_fmax, c_h=args.hertz,
                      irregularity=_irregularity(args), seed=args.seed,
                      coherence=args.coherence, **_features(args),
                      n_frames=args.frames if args.animate else 0, progress=Progress,
                      forces_length_m=args.forces_length if args.forces else None,
                      forces_dt=args.forces_dt, forces_taper_m=args.forces_taper,
                      allow_mismatch=args.allow_mismatch)
    print(result, file=info)
    if args.forces:
        result.soil_forces().save(args.forces)
    if args.output:
        result.save_csv(args.output)
    if args.json:
        result.save_json(args.json)
    if args.plot:
        save_figure(result.plot(), args.plot)
    if args.animate:
        from clmfit.run.plots import animate_run

        animate_run(result.results[-1], args.animate)
        if len(result.results) > 1:
            print(f"animation of the last case ({result.cases[-1].label})", file=sys.stderr)
    return 0

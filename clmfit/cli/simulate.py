"""``clmfit simulate``: a vehicle running over the track on a Winkler, Lysmer or CLM foundation."""

from __future__ import annotations

import csv
import json
import math
import sys
import time
from pathlib import Path

from clmfit.checks import check_count
from clmfit.cli._aliases import deprecated_alias
from clmfit.cli._output import check_outputs
from clmfit.errors import InputError, SolverError
from clmfit.io.atomic import STDOUT, atomic_write
from clmfit.progress import Progress

HELP = "time-domain run of a single-axle vehicle over the track (Hertz contact, Newmark)"
DESCRIPTION = """\
Time-domain run of the paper's single-axle half-bogie (Figure 10) over a ballasted track on a
winkler, lysmer or clm foundation (section 4, Figures 10-12). One rail is modelled: it carries
half the axle (half of every vehicle mass, spring and damper). Implicit Newmark (average
acceleration), nonlinear Hertz contact solved by Newton's method each step. Deflections are
positive downwards everywhere (printout, CSV, JSON, figures).

The lysmer foundation is the CLM set without coupling (k_c = d_c = 0) unless --lysmer-params
gives a Lysmer set fitted to the soil (clmfit calibrate --lysmer); the output names which.

examples:
  clmfit simulate --speed 300 --foundation clm --params params.json -o run.csv --plot deflection.png
  clmfit simulate --speed 300 --compare lysmer,clm --soil-ratio 0.3,1.6 --plot figure11.png
  clmfit simulate --speed 300 --animate track.gif
"""

FOUNDATION_CHOICES = ("winkler", "lysmer", "clm")

#: Columns of the time-history CSV; deflections positive down, the irregularity positive up.
CSV_COLUMNS = ("t_s", "x_wheel_m", "rail_deflection_down_m", "sleeper_deflection_down_m",
               "foundation_deflection_down_m", "rail_under_wheel_down_m", "contact_force_n",
               "z_body_down_m", "z_bogie_down_m", "z_wheel_down_m", "irregularity_height_up_m")
#: Plausible Hertz constants [N/m^1.5] (steel wheels on steel rails are ~1e11).
HERTZ_RANGE = (1e9, 1e13)


def add_args(p) -> None:
    """Options of ``clmfit simulate``."""
    p.add_argument("--speed", type=float, default=300.0, help="vehicle speed [km/h] (300)")
    p.add_argument("--foundation", choices=FOUNDATION_CHOICES, default="clm",
                   help="foundation under the ballast (clm)")
    p.add_argument("--compare", metavar="LIST",
                   help="comma-separated foundations to run one after the other, e.g. lysmer,clm")
    p.add_argument("--soil-ratio", metavar="LIST",
                   help="comma-separated ratios k_b/k_f, e.g. 0.3,1.6; the foundation set of each "
                        "is the base set with the soil modulus scaled (see docs)")
    p.add_argument("--params", metavar="FILE",
                   help="CLM calibration JSON (default: the paper's Table 1, manual)")
    p.add_argument("--lysmer-params", metavar="FILE",
                   help="Lysmer calibration JSON (clmfit calibrate --lysmer); without it the "
                        "lysmer foundation is the CLM set with k_c = d_c = 0")
    p.add_argument("--track", metavar="FILE", help="JSON of track parameters (SI)")
    p.add_argument("--vehicle", metavar="FILE",
                   help="JSON of the axle: m_c, m_b, m_w, k_1, d_1, k_2, d_2 (SI, per axle)")
    p.add_argument("--sleepers", type=int, default=100, help="sleepers in the track (100)")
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
    p.add_argument("--irregularity", metavar="FILE|PSD",
                   help="rail profile CSV (x_m,z_m) or a random profile: german-low, german-high")
    p.add_argument("--seed", type=int, default=0, help="seed of a random profile, >= 0 (0)")
    p.add_argument("-o", "--output", metavar="CSV", help="time histories ('-': standard output)")
    p.add_argument("--json", metavar="FILE", help="summary figures ('-': standard output)")
    p.add_argument("--plot", metavar="PNG", help="deflection plot (Figure 11 with --compare)")
    p.add_argument("--animate", metavar="GIF", help="animation of the passage (Figure 12)")
    p.add_argument("--frames", type=int, default=60, help="frames of the animation (60)")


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


def _cases(args, track):
    from clmfit.track.foundations import read_foundation_set
    from clmfit.track.runs import comparison_cases
    from clmfit.track.soil_scaling import TABLE1_MANUAL

    foundations = _list(args.compare, "--compare", str) if args.compare else [args.foundation]
    for f in foundations:
        if f not in FOUNDATION_CHOICES:
            raise InputError(f"--compare: {f!r} is not one of {', '.join(FOUNDATION_CHOICES)}")
    ratios = _list(args.soil_ratio, "--soil-ratio", float) if args.soil_ratio else []
    base = (read_foundation_set(args.params, "--params", "clm")[0] if args.params
            else TABLE1_MANUAL)
    lysmer = (read_foundation_set(args.lysmer_params, "--lysmer-params", "lysmer")[0]
              if args.lysmer_params else None)
    return comparison_cases(base, foundations, ratios, track.k_b, lysmer,
                            base_origin=args.params or "the paper's Table 1",
                            lysmer_origin=args.lysmer_params or "")


def _irregularity(args, track):
    from clmfit.track.irregularity import Irregularity, random_profile
    from clmfit.track.runs import MAX_SLEEPERS

    if not args.irregularity:
        return None
    if Path(args.irregularity).suffix.lower() == ".csv" or Path(args.irregularity).exists():
        from clmfit.io.irregularity_csv import read_irregularity

        x, z = read_irregularity(args.irregularity)
        return Irregularity(x, z, source=args.irregularity)
    sleepers = min(max(args.sleepers, 2), MAX_SLEEPERS)  # the plan refuses more, later
    return random_profile(args.irregularity, (sleepers - 1) * track.spacing, seed=args.seed)


def run(args) -> int:
    """Run ``clmfit simulate``."""
    from clmfit.track.parameters import load_track
    from clmfit.track.runs import plan_runs, run_case
    from clmfit.track.vehicle import load_vehicle

    inputs = [p for p in (args.params, args.lysmer_params, args.track, args.vehicle,
                          args.irregularity) if p]
    check_outputs(args, {"output": "-o", "json": "--json", "plot": "--plot",
                         "animate": "--animate"}, figures=("plot",),
                  suffixes={"animate": (".gif",)}, inputs=inputs)
    _check_options(args)
    info = sys.stderr if STDOUT in (args.output, args.json) else sys.stdout
    track = load_track(args.track)
    vehicle = load_vehicle(args.vehicle)
    cases = _cases(args, track)
    plan = plan_runs(track, cases, vehicle=vehicle, n_sleepers=args.sleepers,
                     elements_per_bay=args.elements_per_bay, clearance_m=args.clearance,
                     speed_kmh=args.speed, dt=args.dt, dt_fmax_hz=args.dt_fmax, c_h=args.hertz,
                     n_frames=args.frames if args.animate else 0)
    irregularity = _irregularity(args, track)
    top = plan.modes
    print(f"time step {plan.dt:g} s {plan.dt_how}; highest local mode: {top.highest_name} "
          f"{top.highest_hz:.0f} Hz ({1 / (top.highest_hz * plan.dt):.1f} steps per period)",
          file=info)
    print(f"track: {args.sleepers} sleepers ({plan.length:g} m), {args.elements_per_bay} "
          f"elements per bay; run {plan.x_start:g} m to {plan.x_end:g} m at {args.speed:g} km/h; "
          f"wheel load {vehicle.static_wheel_load / 1e3:.2f} kN (half the axle); "
          f"C_H {plan.c_h:.3g} N/m^1.5; deflections positive down", file=info)
    results = []
    wall0 = time.perf_counter()
    for k, c in enumerate(plan.cases):
        with Progress(plan.n_steps, label=c.label) as bar:
            res = run_case(plan, k, irregularity=irregularity, progress=bar.update)
        results.append(res)
        print(f"{c.label}: {c.note}", file=info)
        lost = (f"; contact lost in {res.contact_loss_steps} steps"
                if res.contact_loss_steps else "")
        print(f"  max rail deflection {res.max_rail_deflection * 1e3:.4f} mm, static "
              f"{res.static_deflection * 1e3:.4f} mm, DAF {res.amplification:.4f}; max contact "
              f"force {res.max_contact_force / 1e3:.2f} kN "
              f"({res.max_contact_force / res.static_wheel_load:.3f} x static){lost}", file=info)
        print(f"  {res.steps} steps, {res.n_dof} dof, {res.simulated_s:.3f} s simulated in "
              f"{res.wall_s:.2f} s ({res.simulated_s / res.wall_s:.2f} x real time, "
              f"{1e6 * res.wall_s / res.steps:.0f} us/step), Newton <= {res.newton_max_iter} it.",
              file=info)
    wall = time.perf_counter() - wall0
    comparison = compare_cases(plan.cases, results)
    for row in comparison:
        soil = "base soil" if row["soil_ratio"] is None else f"k_b/k_f = {row['soil_ratio']:g}"
        print(f"{soil}: clm vs {row['lysmer_set_name']}: max deflection "
              f"{row['clm_max_down_m'] * 1e3:.4f} vs {row['lysmer_max_down_m'] * 1e3:.4f} mm "
              f"({100 * row['max_difference_rel']:+.2f} %), histories differ by at most "
              f"{100 * row['history_difference_rel']:.2f} % of the peak", file=info)

    if args.output:
        _write_csv(args.output, plan.cases, results)
    if args.json:
        _write_json(args.json, plan.cases, results, comparison, wall, irregularity)
    if args.plot:
        from clmfit.track.simulate_plots import plot_comparison, plot_run

        if len(results) == 1:
            plot_run(results[0], args.plot)
        else:
            plot_comparison([(c.legend, c.ratio, r) for c, r in
                             zip(plan.cases, results, strict=True)], args.plot)
    if args.animate:
        from clmfit.track.simulate_plots import animate_run

        animate_run(results[-1], args.animate)
        if len(results) > 1:
            print(f"animation of the last case ({plan.cases[-1].label})", file=sys.stderr)
    return 0


def compare_cases(cases, results) -> list[dict]:
    """CLM against Lysmer for every soil that has both (deflections positive down).

    Parameters
    ----------
    cases : sequence of clmfit.track.runs.RunCase
    results : sequence of clmfit.track.simulate.SimulationResult
        One per case.
    """
    import numpy as np

    from clmfit.track.runs import LYSMER_SETS

    rows = []
    by = {(c.foundation, c.ratio): (c, r) for c, r in zip(cases, results, strict=True)}
    for ratio in dict.fromkeys(c.ratio for c in cases):
        if ("clm", ratio) not in by or ("lysmer", ratio) not in by:
            continue
        clm = by["clm", ratio][1]
        lys_case, lys = by["lysmer", ratio]
        peak = max(clm.max_rail_deflection, lys.max_rail_deflection)
        rows.append({
            "soil_ratio": ratio,
            "lysmer_set": lys_case.lysmer_set,
            "lysmer_set_name": LYSMER_SETS.get(lys_case.lysmer_set, "lysmer"),
            "clm_max_down_m": clm.max_rail_deflection,
            "lysmer_max_down_m": lys.max_rail_deflection,
            "max_difference_rel": (clm.max_rail_deflection - lys.max_rail_deflection)
            / lys.max_rail_deflection,
            "history_difference_rel": float(np.abs(clm.rail_ref - lys.rail_ref).max()) / peak,
        })
    return rows


def _write_csv(path, cases, results) -> None:
    multi = len(results) > 1
    with atomic_write(path) as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow((("case",) if multi else ()) + CSV_COLUMNS)
        for c, r in zip(cases, results, strict=True):
            cols = (r.t, r.x_wheel, r.rail_ref, r.sleeper_ref, r.foundation_ref, r.rail_wheel,
                    r.contact_force, r.z_vehicle[:, 0], r.z_vehicle[:, 1], r.z_vehicle[:, 2],
                    r.irregularity)
            for row in zip(*cols, strict=True):
                vals = [f"{v:.9g}" for v in row]
                w.writerow(([c.label] if multi else []) + vals)


def _write_json(path, cases, results, comparison, wall, irregularity) -> None:
    def one(c, r):
        d = r.summary()
        d["soil_ratio"] = c.ratio
        d["soil_note"] = c.note
        d["lysmer_set"] = c.lysmer_set
        d["soil"] = c.soil.as_dict() if c.soil is not None else None
        return d

    items = [one(c, r) for c, r in zip(cases, results, strict=True)]
    if len(items) == 1:
        data = items[0]
    else:
        data = {"cases": items, "comparison": comparison, "dt_s": results[0].dt,
                "simulated_s": sum(r.simulated_s for r in results), "wall_s": wall,
                "static_wheel_load_n": results[0].static_wheel_load,
                "max_rail_deflection_down_m": max(r.max_rail_deflection for r in results),
                "max_contact_force_n": max(r.max_contact_force for r in results)}
    data["sign_convention"] = "deflections and vehicle displacements positive down"
    if irregularity is not None:
        data["irregularity"] = {"source": irregularity.source, "seed": irregularity.seed}
    try:
        text = json.dumps(data, indent=2, allow_nan=False)
    except ValueError:
        raise SolverError("the run's summary holds a non-finite number; --json not "
                          "written") from None
    with atomic_write(path) as fh:
        fh.write(text + "\n")

"""Time ``clmfit soil --distances 8,16,32,64 --transfer t.csv`` against the plain soil run.

Baseline, in the same process: the plain ``clmfit soil --E 160e6 --rho 1600 --nu 0.30 --beta
4e-4`` solve (41 foundations × 100 frequencies, its geometric table built, as in a new
process). The case is the same solve followed by the transfer functions of issue 16 (4
distances × 775 offsets × 100 frequencies, their J0 matrix built). The two are timed
alternately, ``REPEATS`` times each, and the median of the ratios is printed (target ≤ 2×).

Also printed: the two whole commands, run in this process through ``clmfit.cli.main``
(parsing, checks, files written: the transfer CSV has 310 000 rows), and the time of each
part of the transfer functions.

Issue 25 (layered ground): the same transfer functions (4 distances x 775 offsets x 100
frequencies) on the shipped layered soil (datasets/soft_over_stiff_layers.csv: 2 m of 50 MPa
over 300 MPa) against the homogeneous soil above, alternately, cold (J0 matrices built, the
guided modes found): the median ratio (target <= 3x), where a cold layered call's time goes
(each part the best of 7 cold runs; the parts nest: the J0 matrices are inside the
remainder's "all"), and the ratio on three layered profiles not in the tests
(``OTHER_PROFILES``: three layers; stiff over soft, one on the band where its fundamental
mode is trapped). Before issue 25's cost work the shipped soil took 0.297 s against 0.071 s,
4.39x (idle, one core); with it, measured alternately with that code in the same minutes on
the shared 2-core machine (load 20-40, min and median of 7-9 alternate runs each), the ratio
fell from 4.1-5.4 to 3.5-4.0; idle afterwards 3.45x (``docs/vibration.md``, "Cost"). A second
round (the radial tables' Hankel waves by one matrix product, blocks of at least 8 frequencies,
the close pairs of the elastic roots for every frequency at once), measured alternately with
the code before it (load 7-13, three processes of 9 alternate runs each): the layered call's
best time 0.51-0.75 s to 0.42-0.64 s, the homogeneous one's 0.13-0.19 s to 0.12-0.17 s, the
median ratio 3.56-3.82 to 3.27-3.51 (the tables' changes; with all, at load 8-14, 3.66-3.91 to
3.32-3.59): the target of 3 not met. A third round (the remainder's kernel in one call per
group): 3.17 to 3.10 (idle). A fourth, on work only the layered call does (the damped poles'
continuation alongside their direct Newton, the roots' bookkeeping in flat arrays, the
kernel's blocks without sorts, the pole terms over one denominator, the tables' modes only
where they exist), measured against the code before it alternately in one process (two
series of 25 rounds at load 3-4, CPU times): the median ratio 3.16 to 3.08 and 3.25 to 3.04,
the layered call's median 219 to 207 and 246 to 234 ms (``docs/vibration.md``, "Cost"): the
target still not met by a margin that holds. A fifth (the layered remainder's rule: uniform
panels of 13 J0 periods with 30 nodes instead of 5 with 15, 8 nodes on the short graded
panels, smooth pieces from 1.4 |k_s| of the slowest layer), by the criterion that the
transfer functions move by at most 1e-6 of each frequency's largest value (shipped soil, the
three below, a 200 m top layer, the homogeneous soil; < 1.5e-7 except where the rule before
was itself off against the plain integral) and the accuracy benchmark's largest errors stay
to three digits: the kernel's nodes 906 to 749 a frequency, the median CPU ratio 3.01-3.16 to
2.89-2.92 (three series of 15-20 alternate rounds against main in one process, load 4-6).

Run on one core: ``python benchmarks/bench_transfer.py``. ``--calibrate`` instead refits the
coefficients of the transfer functions' cost model (``clmfit.soil.transfer.TRANSFER_COST``) on
this machine and prints, for each case, the estimated and measured times (idle machine).
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import contextlib
import io
import math
import statistics
import sys
import tempfile
import time
from functools import partial
from pathlib import Path

import numpy as np
from timing import best_of, case

from clmfit.soil import FoundationGeometry, Layer, SoilProfile, foundation_spectra
from clmfit.soil import transfer as transfer_module
from clmfit.soil import transfer_rest as rest
from clmfit.soil import transfer_terms as terms
from clmfit.soil.geometry import _shape_table
from clmfit.soil.solver import DEFAULT_FREQ_HZ, DEFAULT_GEOMETRY
from clmfit.soil.transfer import transfer_functions
from clmfit.soil.transfer_table import tabulated_patch_mean

PROFILE = SoilProfile.homogeneous(160e6, 1600.0, 0.30, 4e-4)
LAYERED = SoilProfile((Layer(2.0, 50e6, 1800.0, 0.35, 4e-4),
                       Layer(math.inf, 300e6, 2000.0, 0.30, 4e-4)))
LAYERED_TARGET = 3.0
#: Layered profiles not in the tests (issue 25's cost on other soils; no target): a soft top
#: over two stiffer layers, and a stiff top over a softer half-space (whose fundamental mode
#: leaks into the half-space above 22 Hz: on 1-22 Hz only, against the homogeneous soil on
#: the same band).
OTHER_PROFILES = {
    "3 layers: 1.5 m 40 MPa, 4 m 120 MPa, 400 MPa": (SoilProfile((
        Layer(1.5, 40e6, 1800.0, 0.35, 4e-4), Layer(4.0, 120e6, 1900.0, 0.30, 4e-4),
        Layer(math.inf, 400e6, 2000.0, 0.30, 4e-4))), DEFAULT_FREQ_HZ),
    "stiff over soft: 1 m 300 MPa on 100 MPa, 1-22 Hz": (SoilProfile((
        Layer(1.0, 300e6, 2000.0, 0.30, 4e-4), Layer(math.inf, 100e6, 1800.0, 0.30, 4e-4))),
        DEFAULT_FREQ_HZ[:22]),
    "stiff over soft: 0.5 m 150 MPa on 100 MPa": (SoilProfile((
        Layer(0.5, 150e6, 1900.0, 0.30, 4e-4), Layer(math.inf, 100e6, 1800.0, 0.30, 4e-4))),
        DEFAULT_FREQ_HZ),
}
DISTANCES = [8.0, 16.0, 32.0, 64.0]
SOIL = ["soil", "--E", "160e6", "--rho", "1600", "--nu", "0.30", "--beta", "4e-4", "-q"]
REPEATS = 9
TARGET = 2.0


def _cold():
    """Forget what a new process would not have: the geometric table, the J0 matrix."""
    _shape_table.cache_clear()
    rest.clear_rule_caches()


def _timed(fn):
    _cold()
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def soil():
    foundation_spectra(PROFILE, DEFAULT_GEOMETRY, DEFAULT_FREQ_HZ)


def soil_and_transfer():
    soil()
    transfer_functions(PROFILE, DISTANCES)


def homogeneous_transfer():
    transfer_functions(PROFILE, DISTANCES)


def layered_transfer():
    transfer_functions(LAYERED, DISTANCES)


def ratios(first, second, repeats=REPEATS):
    """Median times of ``first`` and ``second`` and median of their ratios, run alternately."""
    a, b = [], []
    for _ in range(repeats):
        a.append(_timed(first))
        b.append(_timed(second))
    return (statistics.median(a), statistics.median(b),
            statistics.median(y / x for x, y in zip(a, b, strict=True)))


def layered_parts(repeats=7):
    """Where a cold layered call's time goes: {part: best of ``repeats`` cold runs [s]}."""
    from clmfit.soil import transfer_modes as modes
    parts = {"guided modes: elastic roots (find_roots)": (modes, "find_roots"),
             "guided modes: damped poles (Newton, continuation)": (modes, "complex_poles"),
             "remainder: layered kernel at its nodes": (rest, "surface_compliance"),
             "remainder: J0 matrix of the rule": (rest, "_bessel_matrix"),
             "remainder: J0 matrices of the smooth pieces": (rest, "_pieces_j0"),
             "remainder: all (kernel, J0, products, splines)": (rest, "_spline"),
             "radial tables and patch means": (transfer_module, "tabulated_patch_mean")}
    best = dict.fromkeys([*parts, "whole call"], math.inf)
    for _ in range(repeats):
        spent = dict.fromkeys(parts, 0.0)
        originals = {name: getattr(mod, attr) for name, (mod, attr) in parts.items()}

        def timed(name, fn, spent=spent):
            def run(*args, **kwargs):
                start = time.perf_counter()
                try:
                    return fn(*args, **kwargs)
                finally:
                    spent[name] += time.perf_counter() - start
            return run
        _cold()
        for name, (mod, attr) in parts.items():
            setattr(mod, attr, timed(name, originals[name]))
        try:
            start = time.perf_counter()
            layered_transfer()
            spent["whole call"] = time.perf_counter() - start
        finally:
            for name, (mod, attr) in parts.items():
                setattr(mod, attr, originals[name])
        best = {k: min(v, spent[k]) for k, v in best.items()}
    return best


def cli(args, tmp):
    """``clmfit ARGS -o s.csv`` in this process, its messages discarded."""
    from clmfit.cli import main

    def run():
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            assert main([*args, "-o", str(Path(tmp) / "s.csv")]) == 0
    return run


def cases():
    """The cost figure of issue 16, measured now, in the table format of ``run_all.py``."""
    base, _, ratio = ratios(soil, soil_and_transfer)
    hom, _, layered = ratios(homogeneous_transfer, layered_transfer)
    return [case("soil + transfer functions (4 distances x 775 offsets x 100 f), compute",
                 ratio * base, "plain soil solve (41 foundations x 100 f)", base, TARGET,
                 f"≤ {TARGET:g}×"),
            case("transfer functions of a layered soil (2 m over a half-space), 4 x 775 x 100",
                 layered * hom, "the same on a homogeneous soil", hom, LAYERED_TARGET,
                 f"≤ {LAYERED_TARGET:g}×")]


def main():
    base, whole, ratio = ratios(soil, soil_and_transfer)
    print(f"plain soil solve (41 foundations x 100 f), cold     {base:7.3f} s  (median)")
    print(f"soil + transfer functions, 4 x 775 x 100, cold      {whole:7.3f} s  (median)")
    print(f"ratio (median of {REPEATS} alternate runs)                {ratio:7.2f}x  "
          f"(target <= {TARGET:g}x)")

    hom, lay, layered = ratios(homogeneous_transfer, layered_transfer)
    print(f"transfer functions, homogeneous soil, cold          {hom:7.3f} s  (median)")
    print(f"transfer functions, layered soil (2 m layer), cold  {lay:7.3f} s  (median)")
    print(f"ratio (median of {REPEATS} alternate runs)                {layered:7.2f}x  "
          f"(target <= {LAYERED_TARGET:g}x)")

    print("\nwhere a cold layered call's time goes (best of 7 cold runs each):")
    for name, seconds in layered_parts().items():
        print(f"  {name:<50s} {seconds:7.3f} s")

    print("\nother layered profiles, cold, against the homogeneous soil on the same band "
          "(median of 5 alternate runs):")
    for name, (profile, freq) in OTHER_PROFILES.items():
        h, t, r = ratios(partial(transfer_functions, PROFILE, DISTANCES, freq_hz=freq),
                         partial(transfer_functions, profile, DISTANCES, freq_hz=freq), 5)
        print(f"  {name:<50s} {t:7.3f} s  against {h:6.3f} s: {r:5.2f}x")

    with tempfile.TemporaryDirectory() as tmp:
        transfer = [*SOIL, "--distances", "8,16,32,64", "--transfer", str(Path(tmp) / "t.csv")]
        b, w, r = ratios(cli(SOIL, tmp), cli(transfer, tmp), 3)
    print(f"\nwhole commands in this process (clmfit.cli.main, files written):\n"
          f"  clmfit soil ... -o s.csv                          {b:7.3f} s\n"
          f"  ... --distances 8,16,32,64 --transfer t.csv       {w:7.3f} s  = {r:.2f}x")

    print("\nparts of the transfer functions (best of 3):")
    omega = 2 * np.pi * DEFAULT_FREQ_HZ
    x = np.arange(775) * DEFAULT_GEOMETRY.spacing_m
    y = np.array(DISTANCES)
    a, b = DEFAULT_GEOMETRY.patch_x_m, DEFAULT_GEOMETRY.patch_y_m
    parts = {
        "J0 matrix of the remainder": lambda: (rest._bessel_matrix.cache_clear(),
                                               rest._rest_grid.cache_clear(),
                                               terms.field_terms(PROFILE, omega[:1])),
        "frequency constants and remainder table": lambda: terms.field_terms(PROFILE, omega),
    }
    for name, fn in parts.items():
        print(f"  {name:<44s} {best_of(fn, 3):7.3f} s")
    ft = terms.field_terms(PROFILE, omega)
    print(f"  {'radial tables and patch means':<44s} "
          f"{best_of(lambda: tabulated_patch_mean(ft, x, y, a, b), 3):7.3f} s")
    direct = best_of(lambda: transfer_functions(PROFILE, DISTANCES, direct=True), 1)
    print(f"  {'(direct path, every term at every point)':<44s} {direct:7.3f} s")


def calibrate():
    """Refit TRANSFER_COST from the times of the parts, each over its unit of work."""
    from clmfit.soil.transfer_patch import patch_operator
    from clmfit.soil.transfer_table import radial_grid

    tiny = FoundationGeometry(spacing_m=0.6, n=1, patch_x_m=0.01, patch_y_m=0.01)
    cases = [  # (distances, x_max, frequencies, geometry)
        (DISTANCES, 464.4, DEFAULT_FREQ_HZ, DEFAULT_GEOMETRY),
        ([4.0, 8.0, 16.0, 24.0, 32.0, 48.0, 64.0, 96.0], 200.0, DEFAULT_FREQ_HZ[::2],
         DEFAULT_GEOMETRY),
        ([8.0, 16.0], 100.0, np.arange(2.0, 201.0, 2.0), DEFAULT_GEOMETRY),
    ]
    direct_cases = [([8.0, 16.0], 0.0, DEFAULT_FREQ_HZ[::10], tiny),
                    (DISTANCES, 20.0, DEFAULT_FREQ_HZ, DEFAULT_GEOMETRY)]
    unit = {k: [] for k in transfer_module.TRANSFER_COST}
    direct_rows, direct_times = [], []
    for y, x_max, f, g in cases + direct_cases:
        w = transfer_module.transfer_work(PROFILE, g, f, y, x_max)
        omega = 2 * np.pi * f
        unit["matrix"].append(best_of(lambda o=omega: (rest._bessel_matrix.cache_clear(),
                                                       rest._RestTable(PROFILE, o[:1])), 3)
                              / w["matrix"])
        unit["node"].append(best_of(lambda o=omega: rest._RestTable(PROFILE, o), 3) / w["node"])
        ft = terms.field_terms(PROFILE, omega)
        x = np.arange(round(x_max / g.spacing_m) + 1) * g.spacing_m
        a, b = g.patch_x_m, g.patch_y_m
        if (y, x_max, f, g) in direct_cases:
            seconds = best_of(lambda ft=ft, x=x, y=y, a=a, b=b: [
                terms.direct_patch_mean(ft, i, x, np.array(y), a, b)
                for i in range(ft.kR.size)], 3)
            direct_rows.append([w["point"], w["frequency"]])
            direct_times.append(seconds)
            continue
        k = float(np.abs(ft.kR).max())
        h = 2 * np.pi / (16 * k)
        nodes, u = radial_grid(y[0] - 0.5 * b, np.hypot(x[-1] + a, y[-1] + b), h)
        op = best_of(partial(patch_operator, x, np.array(y), a, b, nodes, k, (u, h)), 3)
        table = best_of(partial(tabulated_patch_mean, ft, x, np.array(y), a, b), 3)
        unit["patch"].append(op / w["patch"])
        unit["grid"].append((table - op) / w["grid"])
    fitted = {k: statistics.median(v) for k, v in unit.items() if v}
    for name in ("tables", "value"):  # (not refitted)
        fitted[name] = transfer_module.TRANSFER_COST[name]
    fitted["point"], fitted["frequency"] = np.linalg.solve(direct_rows, direct_times)
    print("TRANSFER_COST = {" + ", ".join(f'"{k}": {v:.2g}' for k, v in fitted.items()) + "}")
    print(f"(in use: {transfer_module.TRANSFER_COST})\n\nestimated (in use) and measured:")
    for y, x_max, f, g in cases + direct_cases:
        direct = (y, x_max, f, g) in direct_cases
        est = transfer_module.estimate_transfer_cost(PROFILE, g, f, y, x_max, direct).seconds
        t = best_of(lambda y=y, x=x_max, f=f, g=g, d=direct: (_cold(), transfer_functions(
            PROFILE, y, x, f, g, direct=d)), 3)
        print(f"  {len(y)} distances, x to {x_max:g} m, {f.size} f to {f[-1]:g} Hz, "
              f"{'direct' if direct else 'tables'}: estimated {est:.3f} s, measured {t:.3f} s")


if __name__ == "__main__":
    calibrate() if "--calibrate" in sys.argv[1:] else main()

"""Time the soil solver: one soil, 21 receivers, 100 frequencies (1–100 Hz), and how it scales.

Baseline, in the same process: one evaluation of the closed-form homogeneous kernel G(k, ω) at
10⁵ (k, ω) pairs, the unit of work of the wavenumber integral. Every figure is printed with its
ratio to that baseline, since absolute times on a shared machine are noisy.

"cold" includes building the geometric table H_j(k) (once per geometry and process, cached);
"warm" is the cost of every further soil with the same foundations (a dataset sweep).

Run on one core: ``python benchmarks/bench_soil.py``. ``--calibrate`` instead refits the
coefficients of the solver's cost model (``clmfit.soil.solver.COST_COEFFICIENTS``) on this
machine and prints, for a set of cases, the estimated and measured times (run it on an idle
machine: a loaded one is slower than the estimate by its load factor).
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import math
import sys
import time

import numpy as np
from timing import best_of

from clmfit.soil import FoundationGeometry, Layer, SoilProfile, foundation_spectra, solver
from clmfit.soil.geometry import TABLE_MARGIN, TABLE_STEP, _shape_table, shape_table, table_range
from clmfit.soil.kernel import surface_compliance

FREQ = np.arange(1.0, 101.0)
HOMOGENEOUS = SoilProfile.homogeneous(160e6, 1600.0, 0.30, 4e-4)
LAYERS = [  # top down; the five-layer profile is all of them over the half-space
    Layer(0.5, 80e6, 1800, 0.33, 4e-4),
    Layer(1.0, 60e6, 1750, 0.35, 4e-4),
    Layer(1.5, 120e6, 1900, 0.30, 4e-4),
    Layer(2.0, 200e6, 1950, 0.30, 4e-4),
    Layer(3.0, 300e6, 2000, 0.28, 4e-4),
]
HALFSPACE = Layer(math.inf, 500e6, 2100, 0.28, 4e-4)
FE_HOURS = 3.0  # "several hours per soil" for the paper's ABAQUS route




def layered(count):
    return SoilProfile((*LAYERS[:count], HALFSPACE)) if count else HOMOGENEOUS


def line(label, seconds, base, extra=""):
    print(f"{label:<52s} {seconds:8.3f} s {seconds / base:8.1f}x  {extra}")


def main():
    k = np.linspace(0.0, 30.0, 1000)
    w = 2 * np.pi * FREQ[:, None]
    base = best_of(lambda: surface_compliance(HOMOGENEOUS, k[None, :], w), 5)
    print(f"{'baseline: homogeneous kernel at 1e5 (k, w) pairs':<52s} {base:8.3f} s "
          f"{1.0:8.1f}x")

    g10 = FoundationGeometry(n=10)
    _shape_table.cache_clear()
    t = time.perf_counter()
    foundation_spectra(HOMOGENEOUS, g10, FREQ)
    cold = time.perf_counter() - t
    warm = best_of(lambda: foundation_spectra(HOMOGENEOUS, g10, FREQ), 3)
    line("homogeneous, 21 receivers x 100 f, cold", cold, base)
    line("homogeneous, 21 receivers x 100 f, warm", warm, base,
         f"{1e3 * warm / FREQ.size:.2f} ms/frequency, "
         f"{1e6 * warm / FREQ.size / 21:.0f} us/(frequency x receiver)")
    five = best_of(lambda: foundation_spectra(layered(5), g10, FREQ), 2)
    line("five layers over a half-space, 21 x 100, warm", five, base,
         f"{1e3 * five / FREQ.size:.2f} ms/frequency")

    print("\ncost against n (homogeneous, 100 f; table built per n):")
    for n in (5, 10, 20, 40):
        g = FoundationGeometry(n=n)
        _shape_table.cache_clear()
        t = time.perf_counter()
        foundation_spectra(HOMOGENEOUS, g, FREQ)
        c = time.perf_counter() - t
        wn = best_of(lambda g=g: foundation_spectra(HOMOGENEOUS, g, FREQ), 2)
        line(f"  n = {n:2d} ({2 * n + 1} receivers), cold / warm", c, base,
             f"warm {wn:.3f} s = {wn / base:.1f}x")

    print("\ncost against the number of layers (21 receivers, 100 f, warm):")
    for count in (0, 1, 2, 3, 5):
        tc = best_of(lambda c=count: foundation_spectra(layered(c), g10, FREQ), 2)
        line(f"  {count} layer(s) over a half-space", tc, base)

    print(f"\nFE route (ABAQUS, '{FE_HOURS:g} hours per soil', order of magnitude): "
          f"clmfit is about {FE_HOURS * 3600 / warm:,.0f}x faster warm "
          f"({FE_HOURS * 3600 / cold:,.0f}x cold) for the homogeneous soil, "
          f"{FE_HOURS * 3600 / five:,.0f}x for five layers.")


def _fit(rows, times):
    """Least squares on relative errors: coefficients c with rows @ c ≈ times."""
    a = np.asarray(rows, float) / np.asarray(times, float)[:, None]
    return np.linalg.lstsq(a, np.ones(len(times)), rcond=None)[0]


def calibrate():
    """Refit COST_COEFFICIENTS: the geometric table, then the quadrature (table cached)."""
    foundation_spectra(HOMOGENEOUS, FoundationGeometry(n=2), FREQ[:3])  # imports, caches
    rows, times = [], []
    for n, k_max in [(2, 128), (2, 512), (2, 2048), (5, 256), (20, 32), (20, 128), (40, 64),
                     (80, 32), (200, 8)]:
        g = FoundationGeometry(n=n)
        _shape_table.cache_clear()
        t = time.perf_counter()
        shape_table(g, k_max)
        times.append(time.perf_counter() - t)
        kt, L = table_range(k_max), g.extent_m
        units = (kt * L / TABLE_STEP + 1 + TABLE_MARGIN) * solver._phi_nodes(0.5 * kt * L)
        rows.append([units, units * (n + 1)])
    table, table_receiver = _fit(rows, times)
    cases = [(HOMOGENEOUS, FoundationGeometry(n=n)) for n in (5, 20, 40)]
    cases += [(layered(c), FoundationGeometry(n=n)) for c in (1, 5) for n in (5, 20)]
    cases += [(SoilProfile.homogeneous(20e6, 1600, 0.3, 4e-4), FoundationGeometry())]
    rows, times = [], []
    for profile, g in cases:
        foundation_spectra(profile, g, FREQ)  # builds the table
        times.append(best_of(lambda p=profile, g=g: foundation_spectra(p, g, FREQ), 2))
        nodes = solver.estimate_cost(profile, g, FREQ).nodes
        rows.append([nodes, nodes * (g.n + 1), nodes * (len(profile.layers) - 1)])
    node, node_receiver, node_layer = _fit(rows, times)
    fitted = {"table": table, "table_receiver": table_receiver, "node": node,
              "node_receiver": node_receiver, "node_layer": node_layer}
    print("COST_COEFFICIENTS = {" + ", ".join(f'"{k}": {v:.2g}' for k, v in fitted.items())
          + "}")
    print(f"(in use: {solver.COST_COEFFICIENTS})\n\nestimated (coefficients in use) and "
          "measured, table built each time:")
    for profile, g in cases:
        _shape_table.cache_clear()
        t = time.perf_counter()
        foundation_spectra(profile, g, FREQ)
        t = time.perf_counter() - t
        est = solver.estimate_cost(profile, g, FREQ).seconds
        print(f"  {len(profile.layers) - 1} layer(s), n = {g.n:3d}: estimated {est:7.3f} s, "
              f"measured {t:7.3f} s, ratio {est / t:5.2f}")


if __name__ == "__main__":
    calibrate() if "--calibrate" in sys.argv[1:] else main()

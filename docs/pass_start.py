"""Where the pass starts: two runs of one pass whose force windows differ in length, compared
on the rail they share (docs/vibration.md, *Where the pass starts*).

The rail profile is anchored at the window's middle sleeper, so two runs with windows of
other lengths see the same rail around it, but their trains start at other distances from
it: a longer window starts its train half the difference farther back. The script runs the
same pass (default: the paper's single axle at 300 km/h over german-low, seed 0) with two
windows (600 and 798 m: anchors 99 m apart, a whole number of output steps) and compares, at
the same positions relative to the anchor,

1. the rail profile under the lead wheel (what the contact follows, contact filter included);
2. the lead axle's wheel–rail force and its car body, by distance from the later start;
3. the soil forces of the same sleepers (raw, one rail seat);
4. PPV 1-80 Hz and broadband, and the largest change of a 4-80 Hz band level, at 8, 16, 32
   and 64 m beside the anchor, both runs' forces cut to the same 360 m around their anchors
   with the same 90 m Gaussian-edged fades.

``--at-rest`` starts the vehicles as before the steady start (the car bodies and bogie frames
at rest above their wheels). ``--train F`` runs a train instead of the single axle: a file
(``datasets/trains/thalys.json``, the half-bogie Thalys of docs/vibration_windows.py) or a
shipped name (``thalys``, the whole vehicles of ``clmfit simulate --train thalys``); 1-2 min
each on the 2-core machine (the single axle: under 1 min). Run from the repository root:
``python docs/pass_start.py [--at-rest] [--train F]``.
"""

import sys
import time

import numpy as np

import clmfit
import clmfit.run.integrate as integrate
from clmfit.run.rail_profiles import anchor_m
from clmfit.run.soil_forces import edge_taper
from clmfit.run.train_start import start_decay_m
from clmfit.run.vehicle_parts import vehicle_parts
from clmfit.vibration import SoilForces, ground_vibration
from clmfit.vibration.transfer_step import step_for_profile

argv = sys.argv[1:]
train = None
if "--train" in argv:
    k = argv.index("--train")
    train = clmfit.load_train(argv[k + 1])
    del argv[k:k + 2]
if "--at-rest" in argv:
    integrate.profile_cosines = lambda *args: None
WINDOWS, CUT, FADE = (600.0, 798.0), 360.0, 90.0  # anchors 165 sleepers apart: 11880 steps
DISTANCES = [8.0, 16.0, 32.0, 64.0]
SPEED = 300 / 3.6
soil = clmfit.SoilProfile.homogeneous(E=160e6, rho=1600, nu=0.3, beta=4e-4)
start = time.perf_counter()
runs = []
for window in WINDOWS:
    run = clmfit.simulate(train=train, speed_kmh=300, forces_length_m=window,
                          forces_taper_m=0.0, irregularity="german-low", seed=0)
    res, plan = run.results[0], run.plan
    runs.append((run, res, anchor_m(plan, 0.6)))
    print(f"{window:g} m window: {plan.n_sleepers} sleepers, anchor {runs[-1][2]:.1f} m, the "
          f"lead axle starts {runs[-1][2] - res.x_wheel[0]:.1f} m before it "
          f"({time.perf_counter() - start:.0f} s)", flush=True)
parts = vehicle_parts(runs[0][0].plan.train.vehicles, runs[0][0].plan.train.model,
                      np.asarray(runs[0][0].plan.train.offsets_m))
print(f"the vehicles' slowest free vibration falls by 1/e over {start_decay_m(parts, SPEED):.0f}"
      " m at 300 km/h", "(started at rest above the wheels)" if "--at-rest" in argv else
      "(started in their steady ride)")

(run_a, ra, aa), (run_b, rb, ab) = runs
ua, ub = ra.x_wheel - aa, rb.x_wheel - ab
shift = round((ua[0] - ub[0]) / (ua[1] - ua[0]))  # B's step at A's first position
n = min(ua.size, ub.size - shift)
ia, ib = np.arange(n), np.arange(n) + shift
assert np.abs(ua[ia] - ub[ib]).max() < 1e-9
print(f"1. rail under the lead wheel, shared stretch: largest difference "
      f"{np.abs(ra.irregularity[ia] - rb.irregularity[ib]).max():.2g} m "
      f"(peak {np.abs(ra.irregularity).max():.2g} m)")
peak = ra.contact_force.max()
since = ua[ia] - ua[0]  # distance from the later start (A's)
print("2. lead axle, by distance from the later start: largest |dF| / peak F, |d body| [m]")
for lo in (0, 30, 100, 200, 300, 400, 500):
    on = (since >= lo) & (since < lo + 100) & (ua[ia] < ua[-1] - 10)
    if on.any():
        df = np.abs(ra.contact_force[ia] - rb.contact_force[ib])[on].max() / peak
        dz = np.abs(ra.z_vehicle[ia, 0] - rb.z_vehicle[ib, 0])[on].max()
        print(f"   {lo:4d}-{lo + 100:4d} m: {df:.2e}  {dz:.2e}")
fa, fb = run_a.soil_forces(), run_b.soil_forces()
xa, xb = fa.x_m - aa, fb.x_m - ab
half = round(CUT / 0.6) // 2
cuts = [int(np.argmin(np.abs(x))) for x in (xa, xb)]
sa, sb = (slice(c - half, c + half + 1) for c in cuts)
every = round(fa.dt_s / ra.dt)
assert shift % every == 0
ta = np.arange(fa.t_s.size) * every
keep = ta + shift < ub.size
ja = np.nonzero(keep)[0]
jb = (ta[ja] + shift) // every
Fa, Fb = fa.F_N[ja][:, sa], fb.F_N[jb][:, sb]
print(f"3. soil forces of the {2 * half + 1} sleepers within {CUT / 2:g} m of the anchor: "
      f"largest difference {np.abs(Fa - Fb).max() / np.abs(Fa).max():.2e} of their peak")
df_hz = step_for_profile(soil, [-CUT / 2, CUT / 2], [(0.0, y) for y in DISTANCES])
table = clmfit.transfer_functions(soil, DISTANCES, CUT / 2 + 10,
                                  freq_hz=df_hz * np.arange(1, round(100 / df_hz) + 1))
weights = edge_taper(2 * half + 1, 0.6, FADE, "gauss")
ppv, levels = [], []
for f, s, anchor in ((fa, sa, aa), (fb, sb, ab)):
    cut = SoilForces(f.t_s, float(f.x_m[s][0]), f.spacing_m, f.F_N[:, s] * weights[None, :],
                     f.speed_ms, metadata={"taper_m": f"{FADE:g}", "fade_shape": "gauss"})
    v = ground_vibration(cut, table, [(anchor, y) for y in DISTANCES], max_seconds=3600)
    ppv.append((v.ppv_mms, v.ppv_broadband_mms))
    bands = (v.band_hz > 3.5) & (v.band_hz < 90)
    levels.append(v.levels_db[:, bands])
print(f"4. PPV at {DISTANCES} m [mm/s], 1-80 Hz / broadband, {CUT:g} m cut, df {df_hz:g} Hz:")
for w, (p, q) in zip(WINDOWS, ppv, strict=True):
    print(f"   {w:g} m window:", " ".join(f"{a:.4g}/{b:.4g}" for a, b in zip(p, q, strict=True)))
print("   change [%]:", " ".join(
    f"{100 * (ppv[1][0][i] / ppv[0][0][i] - 1):+.2f}/{100 * (ppv[1][1][i] / ppv[0][1][i] - 1):+.2f}"
    for i in range(len(DISTANCES))))
dl = levels[1] - levels[0]
worst = dl[np.arange(dl.shape[0]), np.argmax(np.abs(dl), axis=1)]
print("   largest change of a 4-80 Hz band level [dB]:", " ".join(f"{d:+.3f}" for d in worst))
print(f"({time.perf_counter() - start:.0f} s)")

"""Dispersion curves: the Rayleigh speed of a half-space, and the modes of a layered soil.

The layered soil is ``datasets/soft_over_stiff_layers.csv`` (2 m soft clay on a stiffer
half-space). Usage: ``python docs/examples/dispersion.py [OUTPUT_FOLDER]``.
"""

from pathlib import Path

import numpy as np
from _output import output_folder

import clmfit
from clmfit.soil import read_profile

DATA = Path(__file__).resolve().parents[2] / "datasets"
out = output_folder()

half = clmfit.dispersion(clmfit.SoilProfile.homogeneous(20e6, 1800, 0.35, 4e-4), [1.0, 50.0])
print("rayleigh speed =", f"{half.rayleigh_speed_m_s:.6f}", "m/s (E = 20 MPa)")

curves = clmfit.dispersion(read_profile(DATA / "soft_over_stiff_layers.csv"),
                           np.arange(1.0, 101.0), modes=3)
print(curves)
print("min phase velocity =", f"{curves.min_phase_velocity_m_s:.6f}", "m/s")
for f in (5, 20, 50, 100):
    print(f"{f} Hz: phase", curves.phase_velocity_m_s[:, f - 1].round(2), "m/s")

curves.save(out / "dispersion.csv")
curves.save_summary(out / "dispersion.json")
curves.plot().savefig(out / "dispersion.png", dpi=80)
again = clmfit.load_dispersion(out / "dispersion.csv")
print("reloaded the same curves:", np.array_equal(again.phase_velocity_m_s,
                                                   curves.phase_velocity_m_s, equal_nan=True))
for name in ("dispersion.csv", "dispersion.json", "dispersion.png"):
    print("wrote", out / name)

"""A rigid sleeper on the Table 1 soil against the uniform pressure of a flexible one.

The whole sleeper (0.25 x 2.6 m, both rails) is the footprint; the rigid foundation's contact
pressure is solved for, the flexible one carries a uniform pressure. The rigid sleeper is the
stiffer: its compliance X_0 is smaller, and the CLM calibrated on its spectra has a larger k_f.
Usage: ``python docs/examples/rigid_footprint.py [OUTPUT_FOLDER]``.
"""

import numpy as np
from _output import output_folder

import clmfit
from clmfit.soil.foundations import FoundationRow

out = output_folder()
soil = clmfit.SoilProfile.homogeneous(E=160e6, rho=1600, nu=0.3, beta=4e-4)
freq = np.arange(2.0, 62.0, 4.0)  # [Hz]: a coarse grid, a second or two
for model in ("flexible", "rigid"):
    row = FoundationRow(patch_x_m=0.25, patch_y_m=2.6, rails=2, foundation=model,
                      footprint="sleeper")
    spectra = clmfit.soil_spectra(soil, geometry=row, freq_hz=freq)
    fit = clmfit.fit_clm(spectra, 2.0, 58.0)
    print(f"{model}: |X_0| at {freq[0]:g} Hz = {abs(spectra.X[0, spectra.n]):.6e} m/N, "
          f"k_f = {fit.parameters.k_f:.6e} N/m")
    fit.save(out / f"sleeper_{model}.json")
    print("wrote", out / f"sleeper_{model}.json")

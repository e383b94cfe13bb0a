"""From soil properties to the CLM parameters: the soil's surface spectra, then the fit.

The paper's Table 1 soil on a coarse 3 Hz grid (34 frequencies, about a second);
``datasets/table1_soil.csv`` holds the same soil on a 1 Hz grid.
Usage: ``python docs/examples/soil_to_calibration.py [OUTPUT_FOLDER]``.
"""

import numpy as np
from _output import output_folder

import clmfit

out = output_folder()

profile = clmfit.SoilProfile.homogeneous(E=160e6, rho=1600, nu=0.3, beta=4e-4)  # Pa, kg/m³, -, s
spectra = clmfit.soil_spectra(profile, freq_hz=np.linspace(1.0, 100.0, 34))
result = clmfit.fit_clm(spectra)
print(result)
for name, value in result.parameters.as_dict().items():  # SI: kg, N/m, N s/m
    print(f"{name} = {value:.8g}")

result.save(out / "soil_clm.json")
print("wrote", out / "soil_clm.json")

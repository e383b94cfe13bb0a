"""Calibrate the five CLM parameters from a spectra file, print, save, reload and plot them.

The file holds the exact spectra of a CLM chain with the paper's Table 1 parameters, so the fit
gives them back. Usage: ``python docs/examples/calibrate_file.py [OUTPUT_FOLDER]``.
"""

from pathlib import Path

from _output import output_folder

import clmfit

DATA = Path(__file__).resolve().parents[2] / "datasets"
out = output_folder()

spectra = clmfit.load_spectra(DATA / "clm_chain_table1.csv")
result = clmfit.fit_clm(spectra)
print(result)  # Table 1 units, band, misfits, verdict, solver

result.save(out / "clm.json")
again = clmfit.load_calibration(out / "clm.json")
print("reloaded the same parameters:", again.parameters == result.parameters)
for name, value in again.parameters.as_dict().items():  # SI: kg, N/m, N s/m
    print(f"{name} = {value:.8g}")

again.plot().savefig(out / "fit.png", dpi=80)  # a reloaded calibration plots too
print("wrote", out / "clm.json")
print("wrote", out / "fit.png")

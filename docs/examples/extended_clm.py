"""Fit the extended CLM to a layered soil, save and reload it, and put a track on it.

The size (neighbours K, poles) is chosen so that the rail receptance of the default track on the
chain follows the track on the soil itself to 1 % RMS (3 % at most) over 1–100 Hz.
Usage: ``python docs/examples/extended_clm.py [OUTPUT_FOLDER]``.
"""

from pathlib import Path

from _output import output_folder

import clmfit

DATA = Path(__file__).resolve().parents[2] / "datasets"
out = output_folder()

spectra = clmfit.load_spectra(DATA / "layered_soft_over_stiff.csv")
result = clmfit.fit_clm_extended(spectra, tolerance=0.01)
print(result)  # the size chosen, its errors, passivity margin, every size tried

result.save(out / "extended.json")  # "model": "clm-extended", every element in SI
model = clmfit.load_extended_calibration(out / "extended.json").model
print(f"neighbours = {model.K}")
print(f"order = {model.order}")

track, f = clmfit.TrackParameters(), [2.0, 10.0, 25.0, 50.0, 100.0]
ext = clmfit.track_receptance(track, clmfit.Foundation("clm-extended", extended=model), f)
soil = clmfit.track_receptance(track, clmfit.Foundation("halfspace", spectra=spectra), f)
for k, fk in enumerate(f):  # |α| above a sleeper [m/N]
    a, b = abs(ext.point["sleeper"][k]), abs(soil.point["sleeper"][k])
    print(f"{fk:g} Hz: {a:.6e}, {b:.6e}; {100 * (a / b - 1):+.3f} %")

result.plot().savefig(out / "extended.png", dpi=80)
print("wrote", out / "extended.json")
print("wrote", out / "extended.png")

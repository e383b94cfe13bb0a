"""Rail receptance of the default ballasted track on Winkler, CLM and half-space foundations.

The CLM is calibrated on ``datasets/table1_soil.csv``; the half-space takes the soil's own
spectra (every pair of sleepers coupled through the soil); one pandas table holds all three
(``to_dataframe()``). Usage: ``python docs/examples/track_receptance.py [OUTPUT_FOLDER]``.
"""

from pathlib import Path

import pandas as pd
from _output import output_folder

import clmfit

out = output_folder()

spectra = clmfit.load_spectra(Path(__file__).resolve().parents[2] / "datasets/table1_soil.csv")
clm = clmfit.fit_clm(spectra).parameters
track, freq_hz = clmfit.TrackParameters(), [1.0, 10.0, 50.0, 100.0]
rec = {f.kind: clmfit.track_receptance(track, f, freq_hz)
       for f in (clmfit.Foundation("winkler"), clmfit.Foundation("clm", parameters=clm),
                 clmfit.Foundation("halfspace", spectra=spectra))}
print(rec["clm"])
table = pd.concat([r.to_dataframe() for r in rec.values()])  # a row per foundation, position, f
at = table[table.position == "sleeper"].pivot(index="freq_hz", columns="foundation",
                                              values="receptance_abs_m_per_n")  # |α| [m/N]
print("f [Hz]: |α| at a sleeper [m/N] winkler, clm, halfspace; clm - halfspace [%]")
for f, a in at.iterrows():
    print(f"{f:g} Hz: {a['winkler']:.6g}, {a['clm']:.6g}, {a['halfspace']:.6g}; "
          f"{100 * (a['clm'] / a['halfspace'] - 1):+.2f} %")

rec["clm"].save(out / "receptance_clm.csv")
rec["clm"].plot().savefig(out / "receptance_clm.png", dpi=80)
print("wrote", out / "receptance_clm.csv")
print("wrote", out / "receptance_clm.png")

"""The vehicle at 300 km/h over the track on the CLM and on the extended CLM of one soil.

Both chains are fitted to the Table 1 soil's spectra (``fit_clm``, ``fit_clm_extended``); the
extended one runs with its internal dofs and its couplings to K neighbours in the FE track.
Usage: ``python docs/examples/extended_run.py [OUTPUT_FOLDER]``.
"""

from pathlib import Path

from _output import output_folder

import clmfit

DATA = Path(__file__).resolve().parents[2] / "datasets"
out = output_folder()

spectra = clmfit.load_spectra(DATA / "table1_soil.csv")
clm, extended = clmfit.fit_clm(spectra), clmfit.fit_clm_extended(spectra)
run = clmfit.simulate(clm, foundations=("clm", "clm-extended"), extended=extended,
                      n_sleepers=40, speed_kmh=300)
print(run)  # time step, track, each case (the extended one names K and its order), cost

for case, result in zip(run.cases, run.results, strict=True):
    name = case.foundation.replace("-", " ")  # "clm", "clm extended"
    print(f"{name} static deflection = {result.static_deflection:.8g} m")
    print(f"{name} max rail deflection = {result.max_rail_deflection:.8g} m")

run.save(out / "extended_run.json")  # both cases; "soil" holds each chain in SI
run.plot().savefig(out / "extended_run.png", dpi=80)  # Figure 11 for the two chains
print("wrote", out / "extended_run.json")
print("wrote", out / "extended_run.png")

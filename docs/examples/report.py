"""The HTML and PDF report of one soil: calibration, receptance and a short vehicle run.

``report_study`` runs each stage as ``clmfit report`` does; here the networks are left out
(``model=None``), the receptance takes 20 frequencies and the vehicle runs 30 sleepers, so it
all takes a few seconds. Usage: ``python docs/examples/report.py [OUTPUT_FOLDER]``.
"""

from pathlib import Path

import numpy as np
from _output import output_folder

import clmfit

DATA = Path(__file__).resolve().parents[2] / "datasets"
out = output_folder()

spectra = clmfit.load_spectra(DATA / "table1_soil.csv")
study = clmfit.report_study(clmfit.TrackParameters(), spectra=spectra, model=None,
                            freq_hz=np.geomspace(1.0, 100.0, 20), n_sleepers=30)
clm = study.results[0]  # the CLM calibration, then Lysmer's, the receptance, the vehicle runs
print(clm)
print(f"k_f = {clm.parameters.k_f:.8g}")
print("stages [s]:", ", ".join(f"{k} {v:.2f}" for k, v in study.timings.items()))

doc = clmfit.build_report(study.results, title="Table 1 soil", timings=study.timings)
for path in clmfit.write_report(doc, out / "report"):
    print("wrote", path)

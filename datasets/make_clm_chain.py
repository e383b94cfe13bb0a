"""Write ``clm_chain_table1.csv``: exact spectra of an infinite CLM chain with Table 1 values.

These are not soil spectra. They are the displacements X_j(f) of an infinite chain of CLM
foundations with the paper's manually calibrated Table 1 parameters, under a unit force on
foundation 0, from the closed form of the chain's wavenumber integral. Calibrating them must
give back the Table 1 values, which makes the file a check of the whole calibration chain.

Run from the repository root: ``python datasets/make_clm_chain.py``.
"""

from pathlib import Path

import numpy as np

from clmfit.io import write_spectra
from clmfit.model import CLMParameters, infinite_chain_compliance
from clmfit.spectra import Spectra

TABLE1 = CLMParameters(m_f=146.78, k_f=36.24e6, d_f=73.56e3, k_c=12.43e6, d_c=-8.25e3)
N = 20
SPACING_M = 0.6


def main():
    """Write the spectra of the Table 1 chain beside this script."""
    freq = np.arange(1.0, 101.0)
    j = np.arange(-N, N + 1)
    X = infinite_chain_compliance(TABLE1, 2 * np.pi * freq, j)
    meta = {
        "source": "exact spectra of an infinite CLM chain (closed-form wavenumber integral), "
                  "not a soil computation",
        "clm_parameters_si": ", ".join(f"{k}={v:g}" for k, v in TABLE1.as_dict().items()),
        "parameters_from": "Table 1 of the CLM paper (manually calibrated)",
    }
    out = Path(__file__).with_name("clm_chain_table1.csv")
    write_spectra(out, Spectra(freq, j, X, SPACING_M, meta, source=str(out)), one_sided=True)


if __name__ == "__main__":
    main()

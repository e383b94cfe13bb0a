"""The footprint table of docs/soil.md: the Table 1 soil's five CLM parameters for each
footprint and foundation model, next to the paper's Table 1, with the fit misfits.

Each row: ``clmfit soil`` of the paper's Table 1 soil (E 160 MPa, ρ 1600 kg/m³, ν 0.30,
β 0.0004 s; pitch 0.6 m, n = 20, 1–100 Hz) with that footprint and foundation model, then
``clmfit calibrate`` (1–100 Hz, relative weighting). Prints the Markdown table that
docs/soil.md holds between its ``footprint-table`` markers (tests/test_footprint_table.py
recomputes one row against it).

Run from the repository root: ``python docs/footprint_table.py``.
"""

import sys
from pathlib import Path

import numpy as np

# This checkout's clmfit, not an installed one.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from clmfit.fit import fit_clm
from clmfit.soil import SoilProfile, foundation_spectra
from clmfit.soil.footprint import make_footprint
from clmfit.soil.foundations import FoundationRow
from clmfit.surrogate.compare import PAPER_MANUAL

SOIL = SoilProfile.homogeneous(160e6, 1600.0, 0.30, 4e-4)
FOOTPRINTS = ("rail-seat", "sleeper", "ballast-spread")
MODELS = ("flexible", "rigid")
HEADER = ("| footprint | foundation | m_f [kg] | k_f [MN/m] | d_f [kNs/m] | k_c [MN/m] "
          "| d_c [kNs/m] | misfit P1 / P2 |\n| --- | --- | --- | --- | --- | --- | --- | --- |")


def _cells(p) -> str:
    return (f"{p.m_f:.2f} | {p.k_f / 1e6:.2f} | {p.d_f / 1e3:.2f} | {p.k_c / 1e6:.2f} | "
            f"{p.d_c / 1e3:.2f}")


def row(footprint: str, model: str) -> str:
    """One row of the table: the fit of the Table 1 soil's spectra for this footprint."""
    fp = make_footprint(footprint)
    geometry = FoundationRow(patch_x_m=fp.patch_x_m, patch_y_m=fp.patch_y_m, foundation=model,
                           footprint=fp.description, rails=fp.rails)
    spectra = foundation_spectra(SOIL, geometry, np.arange(1.0, 101.0))
    fit = fit_clm(spectra)
    size = f"{fp.patch_x_m:g} × {fp.patch_y_m:g} m"
    return (f"| {footprint} ({size}) | {model} | {_cells(fit.parameters)} | "
            f"{100 * fit.rel_rms_p1:.1f} % / {100 * fit.rel_rms_p2:.1f} % |")


def table() -> str:
    """The whole table, the paper's row first."""
    lines = [HEADER, f"| paper, Table 1 (ABAQUS, manually calibrated) | – | "
                     f"{_cells(PAPER_MANUAL)} | – |"]
    lines += [row(f, m) for f in FOOTPRINTS for m in MODELS]
    return "\n".join(lines)


if __name__ == "__main__":
    print(table())

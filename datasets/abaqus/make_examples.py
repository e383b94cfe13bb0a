"""Write the example FE exports of this folder from a known CLM chain.

The "soil" is an infinite CLM chain with the parameters manually calibrated in the paper's
Table 1 (m_f = 146.78 kg, k_f = 36.24 MN/m, d_f = 73.56 kNs/m, k_c = 12.43 MN/m,
d_c = -8.25 kNs/m); its receptances X_j(ω) are exact (``infinite_chain_compliance``). Each
foundation j = 0…4 (pitch 0.6 m) is seen through two FE nodes whose displacements are
X_j·F·(1 ± δ_j), so their mean is X_j·F exactly, under a force F = 1000 N.

Files written (run ``python datasets/abaqus/make_examples.py`` from the repository root):

* ``ssd-u3.rpt``   ABAQUS/CAE XY report, one table per foundation (real and imaginary U3 of its
                   two nodes), with a header block that gives ``force_N``;
* ``nodes.csv``    the node table (node → foundation position x_m, y_m across the track);
* ``spectra.csv``  the same spectra as a clmfit spectra CSV v1 (exact, per 1 N, x >= 0);
* ``table.csv``    the same node data as a generic table (magnitude [m] and phase [deg]).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from clmfit.files.atomic import atomic_write
from clmfit.io.abaqus_writer import write_abaqus_report
from clmfit.io.spectra_csv import write_spectra
from clmfit.io.spectra_records import spectra_from_records
from clmfit.model import CLMParameters, infinite_chain_compliance

HERE = Path(__file__).resolve().parent
PARAMS = CLMParameters(m_f=146.78, k_f=36.24e6, d_f=73.56e3, k_c=12.43e6, d_c=-8.25e3)
FREQ_HZ = np.arange(2.0, 82.0, 2.0)
SPACING_M = 0.6
N_SIDE = 4
FORCE_N = 1000.0
INSTANCE = "SOIL-1"


def node_labels(j: int) -> tuple[int, int]:
    """The two FE node labels of foundation j."""
    return 100 * (j + 1) + 1, 100 * (j + 1) + 2


def node_displacements(X: np.ndarray) -> dict:
    """(j, label) → complex displacement [m] of each node: X_j F (1 ± δ_j)."""
    out = {}
    for j in range(N_SIDE + 1):
        delta = 0.08 * np.exp(1j * (0.4 + 0.3 * j))
        a, b = node_labels(j)
        out[(j, a)] = X[:, j] * FORCE_N * (1 + delta)
        out[(j, b)] = X[:, j] * FORCE_N * (1 - delta)
    return out


def main(folder: Path = HERE) -> None:
    """Write the four example files into ``folder``."""
    j = np.arange(N_SIDE + 1)
    X = infinite_chain_compliance(PARAMS, 2 * math.pi * FREQ_HZ, j)
    uz = node_displacements(X)

    tables = []
    for jj in j:
        cols = []
        for label in node_labels(int(jj)):
            z = uz[(int(jj), label)]
            cols.append((f"U:U3 (Real) PI: {INSTANCE} N: {label}", z.real))
            cols.append((f"U:U3 (Imaginary) PI: {INSTANCE} N: {label}", z.imag))
        tables.append((FREQ_HZ, cols))
    write_abaqus_report(
        folder / "ssd-u3.rpt", tables,
        header={"ODB": "soil-ssd.odb", "Step": "Harmonic", "force_N": f"{FORCE_N:g}"},
        title="XY data of a steady-state dynamics step: U3 at surface nodes",
    )

    with atomic_write(folder / "nodes.csv") as fh:
        fh.write("# FE node -> position along the track of its foundation [m]; 0 = loaded\n")
        fh.write("node,x_m,y_m\n")
        for jj in j:
            for label, y in zip(node_labels(int(jj)), (-0.1, 0.1), strict=True):
                fh.write(f"{INSTANCE}.{label},{jj * SPACING_M:g},{y:g}\n")

    spectra = spectra_from_records(
        np.repeat(FREQ_HZ, j.size), np.tile(j * SPACING_M, FREQ_HZ.size), X.ravel(),
        source="infinite CLM chain", spacing_m=SPACING_M,
    )
    write_spectra(
        folder / "spectra.csv", spectra,
        {"source": "infinite CLM chain, paper Table 1 (manual) parameters",
         **{k: f"{v:.10g}" for k, v in PARAMS.as_dict().items()}},
        one_sided=True,
    )

    with atomic_write(folder / "table.csv") as fh:
        fh.write(f"# force_N: {FORCE_N:g}\n")
        fh.write("Freq,NodeID,w_abs,w_phase_deg\n")
        for (_, label), z in sorted(uz.items()):
            for f, v in zip(FREQ_HZ, z, strict=True):
                fh.write(f"{f:g},{INSTANCE}.{label},{abs(v):.9e},{math.degrees(np.angle(v)):.9f}\n")


if __name__ == "__main__":
    main()

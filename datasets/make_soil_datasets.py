"""Write the solver's example spectra: ``table1_soil.csv`` and ``layered_soft_over_stiff.csv``.

- ``table1_soil.csv``: the paper's Table 1 soil, a homogeneous half-space with E = 160 MPa,
  ρ = 1600 kg/m³, ν = 0.30, β = 0.0004 s, under the default foundations (pitch 0.6 m, n = 20,
  0.25 m × 0.40 m patches), 1–100 Hz in 1 Hz steps.
- ``layered_soft_over_stiff.csv``: the profile ``soft_over_stiff_layers.csv`` (2 m of soft soil
  over a stiffer half-space), same foundations and frequencies.
- ``table1_soil_300hz.csv``, ``layered_soft_over_stiff_300hz.csv``: the same two soils up to
  300 Hz, for the track receptance on the half-space over 1–300 Hz (``clmfit receptance``).

Both are computed by ``clmfit soil``; run from the repository root:
``python datasets/make_soil_datasets.py``.
"""

from pathlib import Path

from clmfit.cli import main as clmfit

HERE = Path(__file__).resolve().parent


def main():
    """Rebuild the shipped soil spectra with clmfit soil."""
    runs = (
        ["--E", "160e6", "--rho", "1600", "--nu", "0.30", "--beta", "4e-4",
         "-o", str(HERE / "table1_soil.csv")],
        ["--profile", str(HERE / "soft_over_stiff_layers.csv"),
         "-o", str(HERE / "layered_soft_over_stiff.csv")],
        ["--E", "160e6", "--rho", "1600", "--nu", "0.30", "--beta", "4e-4", "--fmax", "300",
         "-o", str(HERE / "table1_soil_300hz.csv")],
        ["--profile", str(HERE / "soft_over_stiff_layers.csv"), "--fmax", "300",
         "-o", str(HERE / "layered_soft_over_stiff_300hz.csv")],
    )
    for argv in runs:
        code = clmfit(["soil", *argv])
        if code:
            raise SystemExit(code)


if __name__ == "__main__":
    main()

"""The paper's Table 1: the networks' prediction next to a direct calibration of the same soil.

The direct route is the soil solver's spectra for the soil and the constrained fit
(``clmfit soil`` then ``clmfit calibrate``); the network route is ``clmfit predict``. Both use
the geometry and band recorded in the weights file.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from clmfit.model import PARAMETER_NAMES, CLMParameters

#: The soil of the paper's Table 1: E 160 MPa, ρ 1600 kg/m³, ν 0.30, β 0.0004 s.
TABLE1_SOIL = (160e6, 1600.0, 0.30, 4e-4)
#: The paper's Table 1 rows, SI.
PAPER_MANUAL = CLMParameters(146.78, 36.24e6, 73.56e3, 12.43e6, -8.25e3)
PAPER_NETWORKS = CLMParameters(150.54, 38.35e6, 77.77e3, 13.91e6, -8.62e3)


@dataclass(frozen=True)
class Comparison:
    """Networks against direct calibration for one soil.

    Attributes
    ----------
    soil : tuple
        E [Pa], ρ [kg/m³], ν [-], β [s].
    direct : CLMParameters
        Calibration of the solver's spectra.
    network : CLMParameters
        The networks' prediction.
    fit_status : str
        Status of the direct calibration.
    rows : dict
        Extra reference rows to show (label → CLMParameters), e.g. the paper's.
    """

    soil: tuple
    direct: CLMParameters
    network: CLMParameters
    fit_status: str = ""
    rows: dict = field(default_factory=dict)

    @property
    def relative_difference(self) -> dict:
        """(network − direct) / |direct| per parameter [-]; NaN where the direct value is 0."""
        d, n = self.direct.as_array(), self.network.as_array()
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.where(d != 0, (n - d) / np.abs(d), np.nan)
        return dict(zip(PARAMETER_NAMES, rel.tolist(), strict=True))


def compare(model, soil=TABLE1_SOIL, settings=None, spectra_fn=None) -> Comparison:
    """Predict ``soil`` with ``model`` and calibrate the solver's spectra of it directly.

    Parameters
    ----------
    model : Surrogate
    soil : sequence of 4 floats
        E [Pa], ρ [kg/m³], ν [-], β [s]; the paper's Table 1 soil by default.
    settings : SweepSettings, optional
        Geometry and band; by default those recorded in the weights (else ``clmfit soil``'s).
    spectra_fn : callable, optional
        ``spectra_fn(soil, settings) -> Spectra`` (default the soil solver).

    Returns
    -------
    Comparison
        The soil, the direct and the networks' parameters [SI], the fit's status and the dataset
        rows.
    """
    from clmfit.surrogate.sweep import (
        SweepSettings,
        calibrate_soil,
        default_settings,
        soil_spectra,
    )

    if settings is None:
        rec = model.info.get("settings")
        settings = (SweepSettings(**{**rec, "freq_hz": tuple(rec["freq_hz"])})
                    if isinstance(rec, dict) else default_settings())
    if spectra_fn is not None:
        from clmfit.surrogate.geometry import check_spectra_model

        given, recorded = spectra_fn, model.info.get("settings")

        def spectra_fn(soil, settings):
            spectra = given(soil, settings)
            check_spectra_model(spectra.metadata, recorded if isinstance(recorded, dict)
                                else None, spectra.source or "spectra")
            return spectra
    row = calibrate_soil(tuple(soil), settings, spectra_fn or soil_spectra)
    direct = CLMParameters(*(row[k] for k in PARAMETER_NAMES))
    network = CLMParameters.from_array(model.predict([soil])[0])
    rows = {}
    if tuple(soil) == TABLE1_SOIL:
        rows = {"Paper: manually calibrated": PAPER_MANUAL, "Paper: Eqs. (5)-(9)": PAPER_NETWORKS}
    return Comparison(tuple(float(v) for v in soil), direct, network, row["status"], rows)


def comparison_rows(cmp: Comparison, direct_label: str = "Direct calibration (soil solver + fit)",
                    number=None) -> tuple:
    """The rows of the paper's Table 1 layout: direct, networks, relative difference and the
    extra reference rows, as ``(label, cells)`` in Table 1 units (two decimals by default).

    Parameters
    ----------
    cmp : Comparison
        The direct and the networks' parameters of one soil.
    direct_label : str
        The label of the direct row.
    number : callable, optional
        Formats a value in Table 1 units (default :func:`clmfit.tables.decimals`).

    Returns
    -------
    tuple of (str, tuple of str)
        The rows.
    """
    from clmfit.tables import decimals, value_cells

    number = number or decimals
    body = [(direct_label, value_cells(cmp.direct, number=number)),
            ("Networks (clmfit predict)", value_cells(cmp.network, number=number)),
            ("Relative difference", tuple(_rel(cmp, k) for k in PARAMETER_NAMES))]
    body += [(label, value_cells(p, number=number)) for label, p in cmp.rows.items()]
    return tuple(body)


def comparison_table(cmp: Comparison, markdown: bool = False) -> str:
    """The comparison in the paper's Table 1 layout, engineering units, as text or Markdown.

    Parameters
    ----------
    cmp : Comparison
        The direct and the networks' parameters of one soil.
    markdown : bool
        A Markdown table (default False: fixed-width text).

    Returns
    -------
    str
        The soil's title line and the table.
    """
    from clmfit.tables import ParameterTable

    table = ParameterTable(PARAMETER_NAMES, comparison_rows(cmp))
    E, rho, nu, beta = cmp.soil
    title = (f"Soil E = {E / 1e6:g} MPa, rho = {rho:g} kg/m3, nu = {nu:g}, beta = {beta:g} s")
    if markdown:
        return f"{title}\n\n{table.markdown()}\n"
    return f"{title}\n{table.text(width=15)}\n"


def _rel(cmp: Comparison, name: str) -> str:
    v = cmp.relative_difference[name]
    if np.isfinite(v):
        return f"{100 * v:+.2f} %"
    from clmfit.tables import in_table1_units, unit

    # direct value 0 (held at its constraint): the absolute difference
    diff = in_table1_units(name, getattr(cmp.network, name) - getattr(cmp.direct, name))
    return f"{diff:+.2f} {unit(name)}"

"""The network studies: the five networks' prediction next to a direct calibration of a
homogeneous soil (:func:`network_study`), and their sensitivities (:func:`sensitivity_study`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Header keys of a homogeneous soil, as ``clmfit soil`` writes them (SI).
SOIL_KEYS = ("E_pa", "rho_kgm3", "nu", "beta_s")

@dataclass(frozen=True)
class NetworkStudy:
    """The networks' prediction for a homogeneous soil next to the direct calibration.

    Attributes
    ----------
    comparison : clmfit.surrogate.compare.Comparison
        Network and direct calibration (of the soil file's own spectra, over the weights' band).
    weights : str
        Which weights file.
    training_range : numpy.ndarray, shape (4, 2)
        Minimum and maximum of E [Pa], ρ [kg/m³], ν [-], β [s] in the training data.
    settings : dict
        Geometry, frequencies, band and weighting the weights were trained on (as recorded).
    warnings : tuple of str
        Soil outside the training range, geometry of the file not that of the weights, ...
    source : str
        The soil's spectra file.
    """

    comparison: object
    weights: str
    training_range: np.ndarray
    settings: dict
    warnings: tuple = ()
    source: str = ""

def homogeneous_soil(metadata: dict) -> tuple | None:
    """E [Pa], ρ [kg/m³], ν [-], β [s] of a homogeneous soil from a spectra file's header.

    None unless the header states all four (``E_pa, rho_kgm3, nu, beta_s``, as ``clmfit soil``
    writes them) as numbers and no layers (``soil_layers`` absent or 0).

    Parameters
    ----------
    metadata : dict
        The spectra file's header.

    Returns
    -------
    tuple of float or None
        (E, ρ, ν, β).
    """
    try:
        if float(metadata.get("soil_layers", 0)) != 0:
            return None
        soil = tuple(float(metadata[k]) for k in SOIL_KEYS)
    except (KeyError, TypeError, ValueError):
        return None
    return soil if all(math.isfinite(v) for v in soil) else None

def geometry_differences(metadata: dict, spacing_m: float, n: int, settings: dict) -> list[str]:
    """How the file's foundation geometry differs from the one the weights were trained on.

    Parameters
    ----------
    metadata : dict
        The spectra file's header.
    spacing_m : float
        Its foundation pitch [m].
    n : int
        Its receivers on each side.
    settings : dict
        The weights' ``settings`` (their ``geometry``).

    Returns
    -------
    list of str
        One sentence per difference.
    """
    geometry = dict(settings.get("geometry") or {})
    stated = {"spacing_m": spacing_m, "n": n}
    for k in geometry:
        if k not in stated and k in metadata:
            try:
                stated[k] = float(metadata[k])
            except ValueError:
                stated[k] = metadata[k]
    out = []
    for k, trained in geometry.items():
        if k not in stated:
            out.append(f"{k} not stated in the file (weights: {trained:g})")
            continue
        v = stated[k]
        if not isinstance(v, float | int):
            out.append(f"{k} {v!r} in the file, {trained:g} in the weights")
        elif not math.isclose(float(v), float(trained), rel_tol=1e-6):
            out.append(f"{k} {v:g} in the file, {trained:g} in the weights")
    return out

def network_study(model, spectra, weights: str = "clmfit/data/weights.json") -> NetworkStudy | None:
    """Networks against the direct calibration of ``spectra``; None for a non-homogeneous soil.

    The direct calibration fits the file's spectra over the band the weights were trained on
    (:func:`clmfit.surrogate.compare.compare` with the file as the spectra).

    Parameters
    ----------
    model : Surrogate
        The networks.
    spectra : Spectra
        The soil's spectra, with the soil in their header.
    weights : str
        The weights' file, named in the report.

    Returns
    -------
    NetworkStudy or None
        The comparison.
    """
    from clmfit.surrogate.compare import compare
    from clmfit.surrogate.predictor import INPUT_NAMES

    soil = homogeneous_soil(spectra.metadata)
    if soil is None:
        return None
    settings = model.info.get("settings")
    settings = settings if isinstance(settings, dict) else {}
    cmp = compare(model, soil, spectra_fn=lambda _soil, _settings: spectra)
    warnings = []
    out = model.outside_range([soil])[0]
    if out.any():
        names = ", ".join(INPUT_NAMES[k] for k in range(4) if out[k])
        warnings.append(f"the soil lies outside the training range in {names}: the networks "
                        "extrapolate there")
    diffs = geometry_differences(spectra.metadata, spectra.spacing_m, spectra.n, settings)
    if diffs:
        warnings.append("the file's foundation geometry is not the one the weights were "
                        "trained on (" + "; ".join(diffs) + "): the two rows answer different "
                        "questions")
    return NetworkStudy(cmp, weights, np.array(model.training_range), settings, tuple(warnings),
                        spectra.source)

@dataclass(frozen=True)
class SensitivityStudy:
    """The networks' normalised sensitivities (the paper's Figure 9).

    Attributes
    ----------
    sensitivity : clmfit.surrogate.sensitivity.Sensitivity
    weights : str
        Which weights file.
    training_range : numpy.ndarray, shape (4, 2)
        The range the sample covers [SI].
    """

    sensitivity: object
    weights: str
    training_range: np.ndarray

def sensitivity_study(model, weights: str = "clmfit/data/weights.json", n_soils: int = 2000,
                      seed: int = 0) -> SensitivityStudy:
    """Sensitivities of ``model`` over its training range (Latin hypercube of ``n_soils``).

    Parameters
    ----------
    model : Surrogate
        The networks.
    weights : str
        The weights' file, named in the report.
    n_soils : int
        Soils of the Latin hypercube (default 2000).
    seed : int
        Its random seed (default 0).

    Returns
    -------
    SensitivityStudy
        The sensitivities and the training range.
    """
    from clmfit.surrogate.sensitivity import sensitivity

    return SensitivityStudy(sensitivity(model, n_soils, seed), weights,
                            np.array(model.training_range))

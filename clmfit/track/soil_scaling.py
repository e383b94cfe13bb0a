"""Foundation parameters for another soil stiffness by the elastic similarity of a half-space.

For a homogeneous elastic half-space at fixed density, Poisson's ratio and loaded geometry,
scaling Young's modulus by s scales every static stiffness by s and the wave speeds by √s, so a
lumped model keeps its form with stiffnesses k_f, k_c × s, dampings d_f, d_c × √s (radiation
damping ~ ρ c A) and the mass m_f unchanged. It is an approximation: the material damping of the
soils of [1]_ (E* = E(1 + iωβ)) does not scale exactly like this, and a calibrated set for the
actual soil (``clmfit calibrate``) is always better.

References
----------
.. [1] G. Kouroussis et al., "A coupled lumped mass system for soil representation in
   railway dynamics and vibration modelling" (see README.md, References).
"""

from __future__ import annotations

import math

from clmfit.errors import InputError
from clmfit.model import CLMParameters

#: Table 1 of [1]_, manually calibrated: E = 160 MPa, ρ = 1600 kg/m³, ν = 0.3, β = 0.0004 s.
TABLE1_MANUAL = CLMParameters(m_f=146.78, k_f=36.24e6, d_f=73.56e3, k_c=12.43e6, d_c=-8.25e3)


def scale_soil(params: CLMParameters, s: float) -> CLMParameters:
    """Scale the soil modulus by ``s`` > 0: k × s, d × √s, m_f unchanged.

    Parameters
    ----------
    params : CLMParameters
        The foundation set [SI].
    s : float
        The factor on the soil modulus, > 0.

    Returns
    -------
    CLMParameters
        The scaled set.
    """
    if not (s > 0 and math.isfinite(s)):
        raise InputError(f"soil scaling factor {s!r}: expected a positive number")
    r = math.sqrt(s)
    return CLMParameters(params.m_f, params.k_f * s, params.d_f * r, params.k_c * s,
                         params.d_c * r)


def factor_for_ratio(params: CLMParameters, k_b: float, ratio: float) -> float:
    """Modulus factor s that makes the ballast-to-foundation ratio k_b / (s k_f) equal ``ratio``.

    Parameters
    ----------
    params : CLMParameters
        Base soil (its k_f [N/m] is scaled).
    k_b : float
        Ballast stiffness under one rail seat [N/m].
    ratio : float
        Wanted k_b / k_f [-], > 0 (the CLM paper: 0.3 stiff soil, 1.6 soft soil).

    Returns
    -------
    float
        s [-].
    """
    if not (ratio > 0 and math.isfinite(ratio)):
        raise InputError(f"ratio {ratio!r}: expected a positive ratio k_b/k_f", field="ratio")
    if params.k_f <= 0:
        raise InputError("soil ratio: the base foundation has k_f = 0, it cannot be scaled")
    return k_b / (ratio * params.k_f)


"""The Rayleigh secular functions of an elastic layered half-space, and the group velocity.

A Rayleigh mode of horizontal wavenumber k at circular frequency ω is a motion of the free
surface without any traction on it: the 2×2 surface impedance Z(k, ω), the layers' stiffness
matrices (:mod:`clmfit.soil.kernel`, Kausel & Roësset) condensed onto the surface, is singular.
For an undamped profile and a phase velocity c = ω/k below the half-space's shear speed (waves
that decay into the half-space: trapped, not leaky, modes) Z₀₀ and Z₁₁ are real and
Z₀₁ = −Z₁₀ imaginary, so that two real functions vanish at the modes:

- F₀ = det Z / (G_hs k)², the surface impedance's determinant made dimensionless with the
  half-space's shear modulus. It has poles where a condensation step divides by zero: where
  the stack below an interface, clamped on top, resonates.
- F₁ = F₀ · Π det(K₂₂ + Z_below) / (G k)², the determinant of the global stiffness matrix of
  the stack (Schur's formula: the surface's determinant times every pivot of the
  condensation). The pivots' zeros cancel the poles of F₀; its own poles are those of the
  layers' stiffness matrices, where one layer clamped on both faces resonates.

The two sets of poles are apart: a root that a pole of one function hides (a pole and a root a
few mm/s apart: no sign change is seen on a grid) is a plain sign change of the other. The
roots are searched in both (:mod:`clmfit.soil.mode_roots`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from clmfit.soil.kernel import (
    KERNEL_BLOCK,
    _condense,
    _halfspace_impedance,
    _layer_stiffness,
    materials,
)
from clmfit.soil.profile import SoilProfile

#: Lowest phase velocity searched, as a fraction of the slowest shear speed: below every
#: layer's Rayleigh speed (0.874 c_s at ν = 0), where no mode exists.
LOW_FRACTION = 0.8
#: The search stops this far (relative) below the half-space's shear speed, where ν_s = 0.
TOP_GAP = 1e-9
#: Relative steps of the central differences of F in k and ω (group velocity).
DIFF_STEP = 1e-6


def elastic(profile: SoilProfile) -> SoilProfile:
    """The profile without damping: the dispersion curves are those of the elastic soil.

    Parameters
    ----------
    profile : SoilProfile
        The soil.

    Returns
    -------
    SoilProfile
        The same layers with β = ξ = 0.
    """
    layers = tuple(dataclasses.replace(layer, beta_s=0.0, xi=0.0) for layer in profile.layers)
    return SoilProfile(layers, profile.damping)


def speed_range(profile: SoilProfile) -> tuple[float, float]:
    """The phase velocities searched for trapped Rayleigh modes.

    Parameters
    ----------
    profile : SoilProfile
        The soil.

    Returns
    -------
    (float, float)
        :data:`LOW_FRACTION` × the slowest shear speed, and just below the half-space's
        shear speed [m/s].
    """
    cs = [layer.cs_ms for layer in profile.layers]
    return LOW_FRACTION * min(cs), cs[-1] * (1.0 - TOP_GAP)


def secular(profile: SoilProfile, k, omega) -> np.ndarray:
    """(F₀, F₁)(k, ω) of an elastic profile (see the module) [-], shape (2, *broadcast shape).

    Parameters
    ----------
    profile : SoilProfile
        An elastic profile (:func:`elastic`).
    k, omega : array_like
        Wavenumbers [1/m] > 0 and circular frequencies [rad/s] > 0, broadcast together.
    """
    k, omega = np.broadcast_arrays(np.asarray(k, dtype=float), np.asarray(omega, dtype=float))
    kf, wf = np.ravel(k), np.ravel(omega)
    out = np.empty((2, kf.size))
    for start in range(0, kf.size, KERNEL_BLOCK):
        sl = slice(start, start + KERNEL_BLOCK)
        out[:, sl] = _secular_block(profile, kf[sl], wf[sl])
    return out.reshape((2, *k.shape))


def _secular_block(profile, k, omega):
    mats = materials(profile, omega)
    Z = _halfspace_impedance(k, *mats[-1])
    pivots = np.ones(k.shape)
    for (mu, ks2, kp2), layer in zip(mats[-2::-1], profile.layers[-2::-1], strict=True):
        K11, K12 = _layer_stiffness(k, mu, ks2, kp2, layer.thickness_m)
        # det(K22 + Z), K22 = J K11 J (as in kernel._condense): real for real k below k_s
        a, b, d = K11[0] + Z[0], Z[1] - K11[1], K11[3] + Z[3]
        scale = mu.real * k
        pivots *= (a * d + b * b).real / (scale * scale)
        Z = _condense(K11, K12, Z)
    scale = profile.halfspace.mu_pa * k
    f0 = (Z[0] * Z[3] - Z[1] * Z[2]).real / (scale * scale)
    return f0, f0 * pivots


def group_velocity(profile: SoilProfile, c: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """dω/dk = −(∂F/∂k)/(∂F/∂ω) at the roots (implicit differentiation of F(k, ω) = 0).

    Central differences; of the two secular functions, the one more nearly linear across the
    root (farther from a pole) is differentiated.

    Parameters
    ----------
    profile : SoilProfile
        An elastic profile (:func:`elastic`).
    c : numpy.ndarray
        Phase velocities of the modes [m/s] (NaN: no mode).
    omega : numpy.ndarray
        Circular frequencies [rad/s], broadcast against ``c``.

    Returns
    -------
    numpy.ndarray
        The group velocities [m/s], NaN where ``c`` is NaN.
    """
    c, omega = np.broadcast_arrays(np.asarray(c, dtype=float), np.asarray(omega, dtype=float))
    ok = np.isfinite(c)
    out = np.full(c.shape, np.nan)
    if not ok.any():
        return out
    w, k = omega[ok], omega[ok] / c[ok]
    hk, hw = DIFF_STEP * k, DIFF_STEP * w
    kk = np.concatenate([k + hk, k - hk, k, k])
    ww = np.concatenate([w, w, w + hw, w - hw])
    F = secular(profile, kk, ww).reshape(2, 4, -1)
    dk = (F[:, 0] - F[:, 1]) / (2 * hk)
    dw = (F[:, 2] - F[:, 3]) / (2 * hw)
    with np.errstate(invalid="ignore", divide="ignore"):
        bend = np.abs(F[:, 0] + F[:, 1]) / np.abs(F[:, 0] - F[:, 1])
    pick = np.argmin(np.nan_to_num(bend, nan=np.inf), axis=0)
    cols = np.arange(k.size)
    out[ok] = -dk[pick, cols] / dw[pick, cols]
    return out

"""The Euler–Bernoulli rail: exact span dynamic stiffness and the continuous-beam receptance.

Time dependence is e^{iωt}. A rail of bending stiffness EI [N m²] and mass per metre m′ [kg/m]
obeys EI w'''' − m′ω² w = q. Its free waves have λ⁴ = m′ω²/EI.

The span stiffness is built from the four Krylov functions of λx,

    φ1 = Σ λ⁴ᵏ x⁴ᵏ/(4k)!,  φ2 = Σ λ⁴ᵏ x⁴ᵏ⁺¹/(4k+1)!,  φ3 = Σ λ⁴ᵏ x⁴ᵏ⁺²/(4k+2)!,
    φ4 = Σ λ⁴ᵏ x⁴ᵏ⁺³/(4k+3)!,

whose coefficients are the state (w, w′, w″, w‴) at x = 0. They are entire functions of λ⁴, so
the stiffness is exact and well conditioned from ω = 0 up to the first clamped–clamped frequency
of the span (above 3 kHz for a 0.6 m span of a UIC60 rail).
"""

from __future__ import annotations

import math

import numpy as np

#: Below this |λx| the Krylov functions are summed as series (closed forms lose digits there).
_SERIES_LIMIT = 2.0
_SERIES_TERMS = 12


def _krylov(lam4, x):
    """φ1..φ4(x) for λ⁴ = ``lam4`` (array), length x [m]; each of the shape of ``lam4``."""
    lam4 = np.asarray(lam4, dtype=complex)
    z4 = lam4 * x**4
    out = [np.zeros_like(lam4) for _ in range(4)]
    small = np.abs(z4) < _SERIES_LIMIT**4
    if np.any(small):
        zs = z4[small]
        term = np.ones_like(zs)
        sums = [np.zeros_like(zs) for _ in range(4)]
        for k in range(_SERIES_TERMS):
            for r in range(4):
                sums[r] += term * x**r / math.factorial(4 * k + r)
            term = term * zs
        for r in range(4):
            out[r][small] = sums[r]
    big = ~small
    if np.any(big):
        lam = lam4[big] ** 0.25
        z = lam * x
        c, s, ch, sh = np.cos(z), np.sin(z), np.cosh(z), np.sinh(z)
        out[0][big] = (ch + c) / 2
        out[1][big] = (sh + s) / (2 * lam)
        out[2][big] = (ch - c) / (2 * lam**2)
        out[3][big] = (sh - s) / (2 * lam**3)
    return out


def span_transfer(lam4, length):
    """Transfer matrix of a free span: state (w, w′, w″, w‴) at x = 0 → at x = ``length``.

    Parameters
    ----------
    lam4 : array_like, shape (nf,)
        λ⁴ = m′ω²/EI [1/m⁴].
    length : float
        Span length [m].

    Returns
    -------
    numpy.ndarray, shape (nf, 4, 4)
    """
    lam4 = np.asarray(lam4, dtype=complex)
    p1, p2, p3, p4 = _krylov(lam4, length)
    L4 = lam4
    rows = [
        [p1, p2, p3, p4],
        [L4 * p4, p1, p2, p3],
        [L4 * p3, L4 * p4, p1, p2],
        [L4 * p2, L4 * p3, L4 * p4, p1],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def span_stiffness(EI: float, mass_per_length: float, omega, length: float) -> np.ndarray:
    """Exact dynamic stiffness of an Euler–Bernoulli span between two nodes.

    Degrees of freedom (w₁, w′₁, w₂, w′₂) at x = 0 and x = ``length``; the generalised nodal
    forces are (EI w‴(0), −EI w″(0), −EI w‴(l), EI w″(l)), i.e. the forces and moments the nodes
    apply to the span.

    Parameters
    ----------
    EI : float
        Bending stiffness [N m²].
    mass_per_length : float
        Mass per metre [kg/m].
    omega : array_like, shape (nf,)
        Circular frequency [rad/s].
    length : float
        Span length [m], > 0.

    Returns
    -------
    numpy.ndarray, shape (nf, 4, 4), complex
        Symmetric dynamic stiffness [N/m, N, N m].
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    T = span_transfer(mass_per_length * w**2 / EI, length)
    T11, T12, T21, T22 = T[:, :2, :2], T[:, :2, 2:], T[:, 2:, :2], T[:, 2:, 2:]
    nf = w.size
    # (w''(0), w'''(0)) = T12^{-1} [(w(l), w'(l)) − T11 (w(0), w'(0))]
    inv12 = np.linalg.inv(T12)
    A0 = -inv12 @ T11  # curvature state at 0 from u0
    B0 = inv12  # ... and from ul
    Al = T21 + T22 @ A0  # curvature state at l from u0
    Bl = T22 @ B0  # ... and from ul
    K = np.empty((nf, 4, 4), dtype=complex)
    # rows: f1 = EI w'''(0), m1 = −EI w''(0), f2 = −EI w'''(l), m2 = EI w''(l)
    K[:, 0, :2], K[:, 0, 2:] = A0[:, 1], B0[:, 1]
    K[:, 1, :2], K[:, 1, 2:] = -A0[:, 0], -B0[:, 0]
    K[:, 2, :2], K[:, 2, 2:] = -Al[:, 1], -Bl[:, 1]
    K[:, 3, :2], K[:, 3, 2:] = Al[:, 0], Bl[:, 0]
    return EI * K


def continuous_support_stiffness(track, omega) -> np.ndarray:
    """Smeared two-layer support s(ω) per metre of rail [N/m²] of design.md.

    s = s_p (s_b − m_s′ω²) / (s_p + s_b − m_s′ω²), s_p = (k_p + iωd_p)/L, s_b = (k_b + iωd_b)/L,
    m_s′ = m_s/L, with L the sleeper pitch (ballast on rigid ground).

    Parameters
    ----------
    track : TrackParameters
        The track (SI).
    omega : array_like
        Angular frequencies [rad/s].

    Returns
    -------
    numpy.ndarray of complex
        s(ω) [N/m²], shaped like ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    L = track.spacing
    sp = (track.k_p + 1j * w * track.d_p) / L
    sb = (track.k_b + 1j * w * track.d_b) / L
    ms = track.m_s / L
    return sp * (sb - ms * w**2) / (sp + sb - ms * w**2)


def continuous_beam_receptance(EI: float, mass_per_length: float, support, omega) -> np.ndarray:
    """Point receptance of an infinite Euler–Bernoulli beam on a continuous support [m/N].

    k⁴ = (m′ω² − s)/EI with the root Re k > 0, Im k < 0; α = −(1 + i)/(4 EI k³).

    Parameters
    ----------
    EI : float
        Bending stiffness [N m²].
    mass_per_length : float
        Mass per metre [kg/m].
    support : array_like, shape (nf,)
        Support stiffness per metre s(ω) [N/m²], complex.
    omega : array_like, shape (nf,)
        Circular frequency [rad/s].

    Returns
    -------
    numpy.ndarray of complex
        α(ω) [m/N], shaped like ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    k4 = (mass_per_length * w**2 - np.asarray(support, dtype=complex)) / EI
    roots = k4[..., None] ** 0.25 * np.array([1, 1j, -1, -1j])
    # the decaying, outgoing root (Re k > 0, Im k < 0); at the boundary take the largest Re k − Im k
    score = roots.real - roots.imag
    k = np.take_along_axis(roots, np.argmax(score, axis=-1)[..., None], axis=-1)[..., 0]
    return -(1 + 1j) / (4 * EI * k**3)

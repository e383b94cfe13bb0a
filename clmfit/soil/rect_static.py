"""Closed-form means of the static point-load field 1/ρ over rectangles on the surface.

The static surface displacement of a half-space under a unit point force is c/(2πρ)
(c = (1 − ν)/G, ρ the distance). Its means over rectangles follow from repeated
antiderivatives of 1/ρ (Cauchy's formula for repeated integration):

    F(u, v) = ∫₀ᵘ∫₀ᵛ dy dx / ρ = u asinh(v/u) + v asinh(u/v),
    Φ(u, v) = ∫₀ᵘ∫₀ᵛ (u − x)(v − y) / ρ dy dx
            = (u² v / 2) asinh(v/u) + (u v² / 2) asinh(u/v) − ρ³ / 6,

F odd and Φ even in each argument (Φ_u = Φ_v = 0 on the axes, so its even extension is smooth
enough). The mean over one h_x × h_y rectangle of the field of a uniform unit load on another,
centres (X, Y) apart, is the second difference of Φ in both directions divided by (h_x h_y)²;
the mean from a point over a rectangle is the first difference of F divided by its area.
"""

from __future__ import annotations

import numpy as np

#: Beyond this many sub-patch sizes the second differences of Φ lose (ρ/h)⁴·1e-16 of their
#: digits (1e-10 here); the two-term expansion used instead is off by (h/ρ)⁴/15 (1e-7).
FAR_RATIO = 30.0

_SECOND = ((-1.0, 1.0), (0.0, -2.0), (1.0, 1.0))


def _asinh_ratio(num, den):
    """den² · num · asinh(num/den)-type terms vanish with den: asinh(num/den) with den = 0 → 0
    weight (callers multiply by den).
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, np.arcsinh(num / np.where(den > 0, den, 1.0)), 0.0)


def _phi(u, v):
    u, v = np.abs(u), np.abs(v)
    rho = np.hypot(u, v)
    return (0.5 * u * u * v * _asinh_ratio(v, u) + 0.5 * u * v * v * _asinh_ratio(u, v)
            - rho**3 / 6.0)


def _f(u, v):
    su, sv = np.sign(u), np.sign(v)
    u, v = np.abs(u), np.abs(v)
    return su * sv * (u * _asinh_ratio(v, u) + v * _asinh_ratio(u, v))


def pair_mean_inverse_distance(X, Y, hx: float, hy: float) -> np.ndarray:
    """Mean of 1/ρ over an h_x × h_y rectangle due to a unit load spread over another [1/m].

    Parameters
    ----------
    X, Y : array_like
        Offsets of the receiving rectangle's centre from the loaded one's [m].
    hx, hy : float
        Their sides along x and y [m].

    Returns
    -------
    numpy.ndarray
        ∬∬ 1/|r − r'| dA dA' / (h_x h_y)² [1/m], the shape of X and Y broadcast.
    """
    X, Y = np.broadcast_arrays(np.asarray(X, dtype=float), np.asarray(Y, dtype=float))
    rho2 = X * X + Y * Y
    far = rho2 > (FAR_RATIO * max(hx, hy)) ** 2
    near = ~far
    out = np.empty(X.shape)
    xn, yn = X[near], Y[near]
    total = np.zeros(xn.shape)
    for ax, cx in _SECOND:
        for ay, cy in _SECOND:
            total += cx * cy * _phi(xn + ax * hx, yn + ay * hy)
    out[near] = total / (hx * hy) ** 2
    # 1/ρ + (h_x²/12) ∂²_x(1/ρ) + (h_y²/12) ∂²_y(1/ρ): the triangle autocorrelation's variance
    # is h²/6.
    xf, yf, r2 = X[far], Y[far], rho2[far]
    r = np.sqrt(r2)
    out[far] = (1.0 / r + (hx * hx * (2 * xf * xf - yf * yf)
                           + hy * hy * (2 * yf * yf - xf * xf)) / (12.0 * r2 * r2 * r))
    return out


def point_mean_inverse_distance(X, Y, a: float, b: float) -> np.ndarray:
    """Mean of 1/ρ at a point due to a unit load spread over an a × b rectangle [1/m].

    Parameters
    ----------
    X, Y : array_like
        Offsets of the point from the rectangle's centre [m].
    a, b : float
        The rectangle's sides along x and y [m].

    Returns
    -------
    numpy.ndarray
        The mean [1/m], shaped like ``X`` and ``Y`` broadcast.
    """
    X, Y = np.broadcast_arrays(np.asarray(X, dtype=float), np.asarray(Y, dtype=float))
    total = (_f(X + a / 2, Y + b / 2) - _f(X - a / 2, Y + b / 2) - _f(X + a / 2, Y - b / 2)
             + _f(X - a / 2, Y - b / 2))
    return total / (a * b)

"""The guided waves of the radial tables (:mod:`clmfit.soil.transfer_table`): the sum over
the poles of −(iA/4) H₀⁽²⁾(k r) on a uniform radial grid, for a block of frequencies at once.

Where |k r| ≥ :data:`clmfit.soil.transfer_terms.HANKEL_ASYMPTOTIC`, the large-argument
expansion H₀⁽²⁾(z) = √(2/(πz)) e^{−i(z − π/4)} Σ_m a_m (−i/z)^m (eight terms, error < 2e-8 at
|z| = 12, falling like |z|⁻⁸ beyond) is, for each pole and frequency, a sum over m of a
coefficient, −(iA/4) √(2/(πk)) e^{iπ/4} a_m (−i/k)^m, times r^{−m−1/2}, which does not depend
on the pole: the amplitudes of every frequency of the block are one real matrix product
(radii × 8 powers of r, times 8 × the block's coefficients as real and imaginary columns),
and each pole costs its phases e^{−ik r} (:func:`clmfit.soil.transfer_terms.phases`) and one
product with them. Below, scipy's H₀⁽²⁾.
"""

from __future__ import annotations

import math

import numpy as np

from clmfit.soil.transfer_terms import _HANKEL, HANKEL_ASYMPTOTIC, hankel2_0, phases

#: √(2/π) e^{iπ/4}, the expansion's constant factor.
_FACTOR = math.sqrt(2 / math.pi) * complex(math.cos(math.pi / 4), math.sin(math.pi / 4))


def pole_waves(poles, amplitudes, r0: float, h: float, count: int) -> np.ndarray:
    """Σ over the poles of −(iA/4) H₀⁽²⁾(k r_j), r_j = r0 + j·h, j < count, for each
    frequency of a block, shape (count, nb) [m/N].

    Parameters
    ----------
    poles : list of numpy.ndarray of complex, shape (nb,), or None
        Each pole's wavenumber at the block's frequencies (Re k > 0, Im k ≤ 0) [1/m]; None
        for a pole left out (a mode below its cut-off at every frequency of the block).
    amplitudes : list of numpy.ndarray of complex, shape (nb,)
        Each pole's A (:class:`clmfit.soil.transfer_terms.FieldTerms`) [m²/N].
    r0 : float
        First radius, > 0 [m].
    h : float
        Step of the radii [m].
    count : int
        Number of radii.

    Returns
    -------
    numpy.ndarray of complex, shape (count, nb)
        The waves [m/N].
    """
    r = r0 + h * np.arange(count)
    nb = next(np.size(k) for k in poles if k is not None)
    out = np.zeros((count, nb), dtype=complex)
    powers = None
    for k, A in zip(poles, amplitudes, strict=True):
        if k is None:
            continue
        k, A = np.asarray(k, dtype=complex), np.asarray(A, dtype=complex)
        start = min(count, int(np.searchsorted(r, HANKEL_ASYMPTOTIC / np.abs(k).min())))
        if start < count and powers is None:
            powers = _powers(r)
        # a mode below its cut-off at some of the frequencies (A = 0) adds nothing there
        present = np.flatnonzero(A)
        if present.size == nb:
            out += _waves(k, A, r, h, start, powers)
        elif present.size:
            out[:, present] += _waves(k[present], A[present], r, h, start, powers)
    return out


def _waves(k, A, r, h, start, powers) -> np.ndarray:
    """−(iA/4) H₀⁽²⁾(k r) of one pole at the frequencies of k, A, shape (r.size, k.size):
    scipy's before the radius index ``start``, the expansion from it (``powers``:
    :func:`_powers` of r).
    """
    out = np.empty((r.size, k.size), dtype=complex)
    scale = -0.25j * A
    if start:
        out[:start] = scale * hankel2_0(r[:start, None] * k[None, :])
    if start == r.size:
        return out
    # the coefficients of r^{−m−1/2}, as interleaved real and imaginary columns
    coef = (scale * _FACTOR / np.sqrt(k))[None, :] * (
        np.array(_HANKEL)[:, None] * (-1j / k)[None, :] ** np.arange(len(_HANKEL))[:, None])
    far = (powers[start:] @ coef.view(float)).view(complex)
    far *= phases(k, r[start], h, r.size - start).T
    out[start:] = far
    return out


def _powers(r) -> np.ndarray:
    """r^{−m−1/2}, m < len(_HANKEL), shape (r.size, 8)."""
    P = np.empty((r.size, len(_HANKEL)))
    P[:, 0] = 1.0 / np.sqrt(r)
    inv = 1.0 / r
    for m in range(1, len(_HANKEL)):
        P[:, m] = P[:, m - 1] * inv
    return P

"""Poles shared by several frequency responses: vector fitting (Gustavsen & Semlyen, 1999).

Vector fitting finds the poles of a rational approximation by repeated linear least squares.
With the current poles a_n it fits, for every response F_k at once,

    σ(s) F_k(s) ≈ Σ_n c_{k,n} φ_n(s) + poly_k(s),    σ(s) = 1 + Σ_n c̃_n φ_n(s),

linear in (c, poly, c̃); the zeros of σ are the next poles (the eigenvalues of A − b c̃ᵀ in the
real form of the partial fractions). Unstable poles are reflected into the left half-plane, so
the poles returned are stable. Responses share c̃, hence the poles; each gets its own residues
and polynomial (1, s, and s² where asked), which :mod:`clmfit.extended.fit` then refits under
the passivity constraints.

References
----------
B. Gustavsen and A. Semlyen, "Rational approximation of frequency domain responses by vector
fitting", IEEE Trans. Power Delivery 14(3), 1052–1061, 1999.
"""

from __future__ import annotations

import numpy as np

#: Relocation iterations (noise-free responses settle in a few).
ITERATIONS = 12
#: A pole whose |Im| is below this fraction of its |Re| counts as real.
REAL_POLE_RTOL = 1e-8


def starting_poles(omega_min: float, omega_max: float, order: int) -> np.ndarray:
    """Starting poles over the band: lightly damped pairs −β/100 ± iβ, β log-spaced from
    ``omega_min`` to ``omega_max`` [rad/s], and one real pole −√(ω_min ω_max) for an odd
    ``order``; one of each pair (Im > 0) is returned.

    Parameters
    ----------
    omega_min, omega_max : float
        The band [rad/s].
    order : int
        Number of poles (a pair counts two).

    Returns
    -------
    numpy.ndarray of complex
        The poles [rad/s].
    """
    pairs = order // 2
    beta = np.geomspace(omega_min, omega_max, pairs) if pairs > 1 else np.array(
        [np.sqrt(omega_min * omega_max)] * pairs)
    poles = list(-beta / 100 + 1j * beta)
    if order % 2:
        poles.append(complex(-np.sqrt(omega_min * omega_max), 0.0))
    return np.array(poles, dtype=complex)


def partial_fractions(s, poles) -> np.ndarray:
    """Real-form partial fractions φ_n(s): 1/(s − a) for a real pole, and
    1/(s − a) + 1/(s − a*), i/(s − a) − i/(s − a*) for a pair; shape (nf, order).

    Parameters
    ----------
    s : array_like of complex, shape (nf,)
        Laplace variable s = iω [rad/s].
    poles : array_like of complex
        The poles a [rad/s], one of each pair.

    Returns
    -------
    numpy.ndarray of complex, shape (nf, order)
        φ_n(s).
    """
    s = np.asarray(s, dtype=complex)[:, None]
    cols = []
    for a in poles:
        if a.imag == 0:
            cols.append(1 / (s - a.real))
        else:
            cols += [1 / (s - a) + 1 / (s - np.conj(a)), 1j / (s - a) - 1j / (s - np.conj(a))]
    return np.hstack(cols) if cols else np.zeros((s.shape[0], 0), dtype=complex)


def _companion(poles):
    """The real-form state matrix A and input vector b of the partial fractions."""
    blocks, b = [], []
    for a in poles:
        if a.imag == 0:
            blocks.append(np.array([[a.real]]))
            b.append(1.0)
        else:
            blocks.append(np.array([[a.real, a.imag], [-a.imag, a.real]]))
            b += [2.0, 0.0]
    n = sum(x.shape[0] for x in blocks)
    A = np.zeros((n, n))
    i = 0
    for x in blocks:
        A[i:i + x.shape[0], i:i + x.shape[0]] = x
        i += x.shape[0]
    return A, np.array(b)


def _as_poles(eigenvalues) -> np.ndarray:
    """Stable poles from eigenvalues: reflected into Re < 0, one of each pair kept."""
    out = []
    for z in eigenvalues:
        re = -abs(z.real) if z.real != 0 else -1e-12 * max(abs(z), 1.0)
        if abs(z.imag) <= REAL_POLE_RTOL * abs(z.real):
            out.append(complex(re, 0.0))
        elif z.imag > 0:
            out.append(complex(re, z.imag))
    return np.array(sorted(out, key=abs), dtype=complex)


def vector_fit_poles(s, F, weight, order: int, poly_degree, iterations: int = ITERATIONS):
    """Common stable poles of the responses F[:, k] (vector fitting).

    Parameters
    ----------
    s : array_like of complex, shape (nf,)
        Laplace variable iω [rad/s].
    F : array_like of complex, shape (nf, nk)
        The responses.
    weight : array_like, shape (nf,)
        Weight of each frequency in the least squares (e.g. 1/|F| for relative errors).
    order : int
        Number of poles (a complex pair counts two).
    poly_degree : sequence of int, length nk
        Degree of the polynomial part of each response (1 for k + d s, 2 with a mass).
    iterations : int
        Relocation iterations.

    Returns
    -------
    numpy.ndarray of complex
        Stable poles, real ones and one of each pair (Im > 0), by increasing |a| [rad/s].
    """
    s = np.asarray(s, dtype=complex)
    F = np.asarray(F, dtype=complex)
    w = np.asarray(weight, dtype=float)
    if order == 0:
        return np.zeros(0, dtype=complex)
    w_abs = np.abs(s)
    poles = starting_poles(w_abs.min(), w_abs.max(), order)
    for _ in range(iterations):
        phi = partial_fractions(s, poles)
        rows = []
        for k in range(F.shape[1]):
            poly = np.column_stack([s**q for q in range(poly_degree[k] + 1)])
            own = np.hstack([phi, poly]) * w[:, None]
            shared = -phi * (F[:, k] * w)[:, None]
            M = np.vstack([np.hstack([own, shared]).real, np.hstack([own, shared]).imag])
            # the rows of R that involve only the shared unknowns c̃ (fast vector fitting)
            Q, R = np.linalg.qr(M)
            rhs = Q.T @ np.concatenate([(F[:, k] * w).real, (F[:, k] * w).imag])
            p = own.shape[1]
            rows.append((R[p:, p:], rhs[p:]))
        A_sh = np.vstack([r for r, _ in rows])
        b_sh = np.concatenate([b for _, b in rows])
        scale = np.linalg.norm(A_sh, axis=0)
        scale[scale == 0] = 1.0
        ct = np.linalg.lstsq(A_sh / scale, b_sh, rcond=None)[0] / scale
        A, b = _companion(poles)
        poles = _as_poles(np.linalg.eigvals(A - np.outer(b, ct)))
    return poles

"""The extended CLM's least squares: the soil's Floquet impedance, the design and the
passivity rows, all linear in the coefficients once the poles are fixed.

Unknowns x = (m_f, then row by row of :attr:`ExtendedCLM.coefficients`): k_k, d_k and the
element amplitudes of each P_k. P(θ, ω) = A x on a (ω, θ) grid (:func:`design`), so the
weighted fit is a linear least-squares problem, and the passivity conditions are linear
inequalities G x ≥ 0 (:func:`passivity_rows`).
"""

from __future__ import annotations

import numpy as np

from clmfit.extended.model import ExtendedCLM, pole_basis, term_basis, theta_factors


def soil_impedance(X, j, theta) -> np.ndarray:
    """The soil's Floquet impedance 1/C(θ, ω), C = Σ_j X_j e^{ijθ} [N/m], shape (nf, nt).

    Parameters
    ----------
    X : array_like, shape (nf, nr)
        Soil compliances X_j(ω) [m/N].
    j : array_like of int, shape (nr,)
        Foundation index of each column.
    theta : array_like, shape (nt,)
        Floquet phases [rad].

    Returns
    -------
    numpy.ndarray of complex, shape (nf, nt)
        1/C [N/m].
    """
    C = np.asarray(X, dtype=complex) @ np.exp(1j * np.outer(j, theta))
    return 1.0 / C


def n_unknowns(K: int, poles) -> int:
    """Length of x: m_f and (K+1) rows of 2 + n_terms.

    Parameters
    ----------
    K : int
        Neighbours coupled: the terms P_0 … P_K.
    poles : array_like of complex
        The poles a [rad/s], one of each complex pair (Im a > 0).

    Returns
    -------
    int
        The number of unknowns.
    """
    return 1 + (K + 1) * (2 + pole_basis(np.ones(1), poles).shape[1])


def design(omega, theta, K: int, poles) -> np.ndarray:
    """A with P(θ, ω) = A x, rows ordered (ω, θ) as ``P.ravel()``, shape (nf·nt, n), complex.

    Parameters
    ----------
    omega : array_like, shape (nf,)
        Angular frequencies [rad/s].
    theta : array_like, shape (nt,)
        Phases [rad].
    K : int
        Neighbours coupled: the terms P_0 … P_K.
    poles : array_like of complex
        The poles a [rad/s], one of each complex pair (Im a > 0).

    Returns
    -------
    numpy.ndarray of complex, shape (nf·nt, n)
        The design matrix.
    """
    w, t = np.meshgrid(np.asarray(omega, dtype=float), np.asarray(theta, dtype=float),
                       indexing="ij")
    return design_points(w.ravel(), t.ravel(), K, poles)


def design_points(omega, theta, K: int, poles) -> np.ndarray:
    """A with P(θ_i, ω_i) = (A x)_i at points (ω_i, θ_i) of equal-length arrays, complex.

    Parameters
    ----------
    omega : array_like, shape (m,)
        Angular frequency of each point [rad/s].
    theta : array_like, shape (m,)
        Phase of each point [rad].
    K : int
        Neighbours coupled: the terms P_0 … P_K.
    poles : array_like of complex
        The poles a [rad/s], one of each complex pair (Im a > 0).

    Returns
    -------
    numpy.ndarray of complex, shape (m, n)
        The design matrix (:func:`n_unknowns` columns).
    """
    s = 1j * np.asarray(omega, dtype=float)
    B = term_basis(s, poles, mass=False)  # (m, 2 + nterm)
    g = theta_factors(theta, K)  # (m, K+1)
    terms = (g[:, :, None] * B[:, None, :]).reshape(s.size, g.shape[1] * B.shape[1])
    return np.column_stack([s**2, terms])


def model_from_x(x, K: int, poles) -> ExtendedCLM:
    """The chain of an unknown vector x (:func:`design`'s order).

    Parameters
    ----------
    x : array_like, shape (n,)
        m_f [kg], then the coefficients of P_0 … P_K (SI).
    K : int
        Neighbours coupled: the terms P_0 … P_K.
    poles : array_like of complex
        The poles a [rad/s], one of each complex pair (Im a > 0).

    Returns
    -------
    ExtendedCLM
        The chain.
    """
    x = np.asarray(x, dtype=float)
    return ExtendedCLM(float(x[0]), np.asarray(poles), x[1:].reshape(K + 1, -1))


def x_from_model(model: ExtendedCLM) -> np.ndarray:
    """Inverse of :func:`model_from_x`.

    Parameters
    ----------
    model : ExtendedCLM
        The chain (SI).

    Returns
    -------
    numpy.ndarray
        m_f [kg] followed by the coefficients, row by row.
    """
    return np.concatenate([[model.m_f], model.coefficients.ravel()])


#: Decades below and above the band where passivity is imposed (beyond them the limits ω → 0
#: and ω → ∞ of :func:`passivity_rows` hold it).
PASSIVITY_DECADES = 2
#: Frequencies per decade of the passivity grid.
PASSIVITY_PER_DECADE = 12


def passivity_omega(omega_band, poles, per_decade: int = PASSIVITY_PER_DECADE) -> np.ndarray:
    """Frequencies [rad/s] where passivity is imposed: log-spaced ``per_decade`` from
    :data:`PASSIVITY_DECADES` below to as many above the band, and each pole's natural
    frequency |a| and |a| ± Re a (where a lightly damped pair has its narrow resonance).

    Parameters
    ----------
    omega_band : array_like
        Frequencies of the fit's band [rad/s].
    poles : array_like of complex
        The poles a [rad/s].
    per_decade : int
        Frequencies per decade (default :data:`PASSIVITY_PER_DECADE`).

    Returns
    -------
    numpy.ndarray
        The frequencies, ascending and unique [rad/s].
    """
    span = 10.0**PASSIVITY_DECADES
    lo, hi = float(np.min(omega_band)) / span, float(np.max(omega_band)) * span
    grid = np.geomspace(lo, hi, int(np.ceil(per_decade * np.log10(hi / lo))) + 1)
    extra = [abs(a) + d * a.real for a in np.asarray(poles) for d in (-1.0, 0.0, 1.0)]
    extra = [e for e in extra if e > 0]
    return np.unique(np.concatenate([grid, extra]))


def _limit_weights(poles, which: str) -> np.ndarray:
    """Im P_k/ω of each coefficient of one row (k, d, terms) as ω → 0 or ω → ∞.

    At ω → 0: d, a Maxwell term s/(s+p) gives 1/p, B' gives 2α/ω_0², B'' nothing. At ω → ∞:
    d and 2α/ω_0² of each B'' (its dashpot in parallel); Maxwell terms and B' vanish.
    """
    out = [0.0, 1.0]
    for a in np.asarray(poles, dtype=complex):
        if a.imag == 0:
            out += [-1.0 / a.real if which == "low" else 0.0]
        else:
            c = -2 * a.real / abs(a) ** 2
            out += [c, 0.0] if which == "low" else [0.0, c]
    return np.array(out)


def passivity_rows(omega, theta, K: int, poles) -> tuple[np.ndarray, list[str]]:
    """Rows G with G x ≥ 0 meaning the chain is passive and stable on the grid.

    - Im P(θ, ω) ≥ 0 at every (ω, θ) of the grid (dissipated power ≥ 0 with e^{iωt});
    - P(θ, 0) ≥ 0 (static stiffness) and Im P/ω ≥ 0 in the limits ω → 0 and ω → ∞ at every θ
      of the grid (the damping at both ends of the frequency axis);
    - m_f ≥ 0 (the mass at infinity: with these, the impedance P/s is positive real).

    Parameters
    ----------
    omega : array_like
        Angular frequencies of the grid [rad/s].
    theta : array_like
        Phases of the grid [rad].
    K : int
        Neighbours coupled: the terms P_0 … P_K.
    poles : array_like of complex
        The poles a [rad/s], one of each complex pair (Im a > 0).

    Returns
    -------
    G : numpy.ndarray, shape (q, n)
    names : list of str, one per row
    """
    A = design(omega, theta, K, poles).imag
    g = theta_factors(theta, K)
    n = n_unknowns(K, poles)
    width = (n - 1) // (K + 1)
    static, low, high = (np.zeros((g.shape[0], n)) for _ in range(3))
    w_low, w_high = _limit_weights(poles, "low"), _limit_weights(poles, "high")
    for k in range(K + 1):
        c0 = 1 + k * width
        static[:, c0] = g[:, k]
        low[:, c0:c0 + width] = g[:, k, None] * w_low[None, :]
        high[:, c0:c0 + width] = g[:, k, None] * w_high[None, :]
    mass = np.zeros((1, n))
    mass[0, 0] = 1.0
    names = (["Im P >= 0"] * A.shape[0] + ["P(theta, 0) >= 0"] * g.shape[0]
             + ["Im P/omega >= 0 as omega -> 0"] * g.shape[0]
             + ["Im P/omega >= 0 as omega -> inf"] * g.shape[0] + ["m_f >= 0"])
    return np.vstack([A, static, low, high, mass]), names

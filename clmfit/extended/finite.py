"""Passivity of an extended CLM chain on a finite track with free ends.

Under n sleepers the chain's dynamic stiffness is the n × n matrix

    P_n(ω) = P_0(ω) I + Σ_{k=1..K} P_k(ω) L_k,

L_k the Laplacian of the pairs (j, j + k) on the track (:func:`clmfit.run.fe_extended.laplacian`,
the matrices the finite track is assembled from, in either form). It is symmetric, so the
power a displacement u e^{iωt} puts into the chain is ½ ω uᴴ Im P_n u: the chain is passive on
that track when Im P_n(ω) ⪰ 0 at every ω, P_n(0) ⪰ 0 and the damping matrices of the limits
ω → 0, ∞ are ⪰ 0 (m_f ≥ 0 as before). The rail, pads, sleepers, ballast and vehicle are
passive, so a track on a passive chain cannot gain energy: a sufficient condition for the
run to be stable, checked before it.

Passive as an infinite chain (:mod:`clmfit.extended.passivity`, the Floquet symbol ≥ 0) is not
enough: at the free ends a sleeper has fewer than two k-th neighbours, and the matrix can have
an eigenvalue below the symbol's range, a mode at the ends (one such chain, passive in θ, ran
to a contact force of 3.7e41 N). Whether a banded matrix (bandwidth K) has an eigenvalue below
the floor is decided exactly by a Cholesky factorisation, O(n K²) a frequency, after a
Gershgorin bound (never below the symbol's own cheap bound) has passed the frequencies it can;
the frequencies are those of :func:`clmfit.extended.passivity.check_frequencies` and the local
minima along ω of the least eigenvalue, refined by golden section.
"""

from __future__ import annotations

import numpy as np

from clmfit.extended.model import ExtendedCLM
from clmfit.extended.passivity import ROUND_OFF, _limit_damping, _refined, _scale, check_frequencies

#: Sleepers of the chain whose least eigenvalue guides the search along ω (the decision at each
#: frequency found is made on the track's own n): an end mode decays away from its end within
#: a few K sleepers, so a chain this long has the end modes of any longer one.
REFINE_SLEEPERS = 200


def banded(y, n: int) -> np.ndarray:
    """y_0 I + Σ_k y_k L_k for ``n`` foundations in lower banded storage
    (:func:`scipy.linalg.eig_banded`), shape (b + 1, n), b = min(K, n − 1).

    Parameters
    ----------
    y : array_like, shape (K+1,)
        One quantity for k = 0…K (any unit).
    n : int
        Number of foundations (sleepers).

    Returns
    -------
    numpy.ndarray, shape (K+1, n)
        The matrix in the lower banded storage of :func:`scipy.linalg.eigvals_banded`.
    """
    y = np.asarray(y, dtype=float)[:n]  # pairs (j, j + k) exist for k < n only
    j = np.arange(n)
    ab = np.zeros((y.size, n))
    ab[0] = y[0]
    for k in range(1, y.size):
        ab[0] += y[k] * ((j >= k).astype(float) + (j + k < n))
        ab[k, :n - k] = -y[k]
    return ab


def _gershgorin(ab) -> float:
    """A lower bound on the least eigenvalue of the banded matrix ``ab`` (Gershgorin)."""
    n = ab.shape[1]
    off = np.abs(ab[1:])
    radius = off.sum(axis=0)
    for k in range(1, ab.shape[0]):
        radius[k:] += off[k - 1, :n - k]
    return float(np.min(ab[0] - radius))


def below(Y, n: int, floor) -> np.ndarray:
    """Whether y_0 I + Σ_k y_k L_k has an eigenvalue below ``floor``, for each row y of Y:
    exactly, by a Cholesky factorisation of the matrix less ``floor`` I (O(n K²)), where its
    Gershgorin bound does not already decide.

    Parameters
    ----------
    Y : array_like, shape (m, K+1)
        Rows y = (y_0, …, y_K) of coefficients of the band matrix.
    n : int
        Sleepers of the track (the matrices are n × n).
    floor : float or array_like, shape (m,)
        The bound each row's least eigenvalue is compared with.

    Returns
    -------
    numpy.ndarray of bool, shape (m,)
        True where the least eigenvalue is below ``floor``.
    """
    from scipy.linalg import LinAlgError, cholesky_banded

    Y = np.atleast_2d(np.asarray(Y, dtype=float))
    floor = np.broadcast_to(np.asarray(floor, dtype=float), (len(Y),))
    out = np.zeros(len(Y), dtype=bool)
    for i, y in enumerate(Y):
        ab = banded(y, n)
        ab[0] -= floor[i]
        if _gershgorin(ab) < 0:  # else A − floor I ⪰ 0: no eigenvalue below the floor
            try:
                cholesky_banded(ab, lower=True)
            except LinAlgError:
                out[i] = True
    return out


def least_eigenvalue(y, n: int) -> tuple[float, int]:
    """The least eigenvalue of y_0 I + Σ_k y_k L_k and the sleeper (0-based) where its mode
    is largest (three steps of inverse iteration).

    Parameters
    ----------
    y : array_like, shape (K+1,)
        Coefficients y_0 … y_K of the band matrix.
    n : int
        Sleepers (the matrix is n × n).

    Returns
    -------
    value : float
        The least eigenvalue.
    sleeper : int
        Where its mode is largest (0-based).
    """
    from scipy.linalg import eigvals_banded, solveh_banded

    ab = banded(y, n)
    value = float(eigvals_banded(ab, lower=True, select="i", select_range=(0, 0))[0])
    shifted = ab.copy()
    shifted[0] -= value - max(1e-3 * abs(value), 1e-12 * float(_scale(y)[0]))
    x = np.ones(n)
    for _ in range(3):
        x = solveh_banded(shifted, x, lower=True)
        x /= np.max(np.abs(x))
    return value, int(np.argmax(np.abs(x)))


def _measure(Y, n: int) -> np.ndarray:
    """λ_min / S of each row's matrix on min(n, :data:`REFINE_SLEEPERS`) sleepers, or its
    Gershgorin bound where that is above −ROUND_OFF: where along ω to look.
    """
    from scipy.linalg import eigvals_banded

    Y = np.atleast_2d(np.asarray(Y, dtype=float))
    m = min(n, REFINE_SLEEPERS)
    s = _scale(Y)
    s = np.where(s > 0, s, 1.0)
    out = np.empty(len(Y))
    for i, y in enumerate(Y):
        ab = banded(y, m)
        out[i] = _gershgorin(ab) / s[i]
        if out[i] < -ROUND_OFF:
            out[i] = eigvals_banded(ab, lower=True, select="i", select_range=(0, 0))[0] / s[i]
    return out


def finite_violation(model: ExtendedCLM, n: int, band_rad_s) -> str | None:
    """What makes ``model`` not passive on a track of ``n`` sleepers with free ends, in words
    (the matrix, its least eigenvalue, the sleeper its mode is largest at, the frequency), or
    None (module docstring).

    Parameters
    ----------
    model : ExtendedCLM
        The chain (SI).
    n : int
        Sleepers of the finite track.
    band_rad_s : array_like of float
        The band [rad/s] the sampled ω axis covers (widened by decades on each side).

    Returns
    -------
    str or None
        The violation in words.
    """
    place = f"on {n} sleepers with free ends"

    def mode(y) -> tuple[str, str]:
        value, where = least_eigenvalue(y, n)
        return f"has an eigenvalue {value:.4g}", f"its mode largest at sleeper {where + 1} of {n}"

    for name, unit, y in (("static stiffness P_n(0)", "N/m", model.coefficients[:, 0]),
                          ("damping lim Im P_n/omega as omega -> 0", "N s/m",
                           _limit_damping(model, "low")[0]),
                          ("damping lim Im P_n/omega as omega -> inf", "N s/m",
                           _limit_damping(model, "high")[0])):
        if below(y, n, -ROUND_OFF * _scale(y))[0]:
            value, where = mode(y)
            return f"{place}: its {name} {value} {unit} < 0, {where}"
    omega = check_frequencies(model, band_rad_s)
    more = _refined(model, omega, _measure(model.terms(omega).imag, n),
                    lambda w: _measure(model.terms(w).imag, n))
    omega = np.concatenate([omega, more])
    Y = model.terms(omega).imag
    bad = np.flatnonzero(below(Y, n, -ROUND_OFF * _scale(Y)))
    if bad.size:
        i = bad[np.argmin(_measure(Y[bad], n))]
        value, where = mode(Y[i])
        return (f"{place}: Im P_n {value} N/m < 0 at f = {omega[i] / (2 * np.pi):.6g} Hz, "
                f"{where}")
    return None


def check_finite_passive(model: ExtendedCLM, n: int, source: str, band_rad_s) -> None:
    """Raise :class:`~clmfit.errors.InputError` (one line naming ``source``, the matrix and
    the frequency) unless ``model`` is passive on ``n`` sleepers (:func:`finite_violation`).

    Parameters
    ----------
    model : ExtendedCLM
        The chain (SI).
    n : int
        Sleepers of the finite track.
    source : str
        The chain's file or name, for the message.
    band_rad_s : array_like of float
        The band [rad/s] the sampled ω axis covers (widened by decades on each side).
    """
    from clmfit.errors import InputError

    why = finite_violation(model, n, band_rad_s)
    if why is not None:
        raise InputError(f"{source}: the extended CLM is passive as an infinite chain but not "
                         f"{why}: a run on it could gain energy without bound; expected a "
                         "chain passive on the finite track too")

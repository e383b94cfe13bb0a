"""The exact solver of :mod:`clmfit.lsq`: every independent active set as equalities, at once.

For a strictly convex problem minimise ‖A y − b‖² subject to C y ≥ d with a handful of
unknowns and constraints, the minimiser is the equality-constrained minimiser on some linearly
independent set of active rows. :func:`_exact` solves all of them as one batch of small KKT
systems on the QR factor of A (:func:`_best_subset`), keeps the feasible one of least cost and
certifies it by the signs of its multipliers; :func:`_polish` puts an interior-point answer on
the constraints it was heading for by the same solves. Everything here works in the scaled
units of :func:`clmfit.lsq.solve_constrained_lstsq`.
"""

from __future__ import annotations

import functools
import itertools

import numpy as np

#: A candidate is feasible when no scaled slack is below −FEASIBILITY_TOLERANCE × size.
FEASIBILITY_TOLERANCE = 1e-10
#: The exact answer is certified when no KKT multiplier (scaled) is below minus this.
MULTIPLIER_TOLERANCE = 1e-8

#: A constraint counts as active when its scaled value is below this.
ACTIVE_TOLERANCE = 1e-7
#: Constraints with a scaled slack below this are tried as active by the polish.
CANDIDATE_TOLERANCE = 5e-2
#: Most constraints the polish tries in combination (2**MAX_CANDIDATES subsets at most).
MAX_CANDIDATES = 6


def _exact(A, b, C, d, C_pattern, max_rows: int):
    """``(y, active)``, the certified minimiser of ‖A y − b‖² with C y ≥ d, else why not (str).

    Every linearly independent subset of the rows is solved as equalities (:func:`_best_subset`);
    the feasible candidate of least cost is the minimiser when A has full column rank, and
    its KKT multipliers, all ≥ 0, certify it. ``C_pattern`` holds the rows before scaling,
    which have the same independent subsets and are the same for every soil of a sweep. With
    more than ``max_rows`` rows it declines (the subsets grow as 2^q).
    """
    q, p = C.shape
    if q > max_rows:
        return f"{q} constraints, more than the {max_rows} it enumerates"
    R, c = _reduce(A, b)
    diag = np.abs(np.diag(R))
    if R.shape[0] < p or diag.min() <= 1e-10 * diag.max():
        return "the design matrix is rank-deficient"
    found = _best_subset(R, c, C, d, _independent_subsets(C_pattern))
    if found is None:
        return "no feasible active set"
    y, lam, rows = found
    if np.any(lam[rows] < -MULTIPLIER_TOLERANCE):
        return "the best feasible active set has a negative multiplier (not certified)"
    return y, _active(C, d, y)


def _polish(A, b, C, d, y):
    """The exact minimiser on the active set nearest the solver's answer ``y``.

    Every independent subset of the nearly active constraints (scaled slack below
    :data:`CANDIDATE_TOLERANCE`, at most :data:`MAX_CANDIDATES` of them) is tried as a set of
    equalities; the feasible solution with the lowest objective is kept if it is no worse than
    ``y``. An interior-point answer stops a little inside the feasible set; this puts it on the
    constraints it was heading for.
    """
    size = max(1.0, np.abs(y).max())
    slack = C @ y - d
    order = np.argsort(slack)
    candidates = order[slack[order] <= CANDIDATE_TOLERANCE * size][:MAX_CANDIDATES]
    sub = _independent_subsets(C[candidates])
    masks = np.zeros((len(sub), C.shape[0]), bool)
    masks[:, candidates] = sub
    found = _best_subset(A, b, C, d, masks)
    if found is not None:
        best = found[0]
        if np.sum((A @ best - b) ** 2) <= np.sum((A @ y - b) ** 2) * (1 + 1e-9) + 1e-15:
            return best, _active(C, d, best), True
    return y, np.flatnonzero(slack <= ACTIVE_TOLERANCE * size), False


def _active(C, d, y) -> np.ndarray:
    """Indices of the rows of C y ≥ d active at ``y`` (scaled slack below the tolerance)."""
    return np.flatnonzero(C @ y - d <= ACTIVE_TOLERANCE * max(1.0, np.abs(y).max()))


def _independent_subsets(C) -> np.ndarray:
    """Masks (n_subsets, q) of every subset of the rows of C that is linearly independent.

    The empty subset comes first. Cached on C's values: the unscaled rows of a fit are the
    same for every soil.
    """
    C = np.ascontiguousarray(C, dtype=float)
    return _independent_subsets_cached(C.shape, C.tobytes())


@functools.lru_cache(maxsize=64)
def _independent_subsets_cached(shape, data) -> np.ndarray:
    C = np.frombuffer(data).reshape(shape)
    q, p = shape
    masks = np.zeros((1, q), bool)  # the empty subset
    if q == 0:
        return masks
    masks = np.array([[i in s for i in range(q)] for k in range(min(q, p) + 1)
                      for s in itertools.combinations(range(q), k)], dtype=bool)
    sv = np.linalg.svd(masks[:, :, None] * C[None], compute_uv=False)
    rank = np.sum(sv > 1e-10 * max(np.abs(C).max(), 1.0), axis=1)
    masks = masks[rank == masks.sum(axis=1)]
    masks.flags.writeable = False
    return masks


def _reduce(A, b):
    """``(R, Qᵀb)`` with A = QR when A has more rows than columns, else ``(A, b)``.

    ‖A y − b‖² = ‖R y − Qᵀb‖² + const, so the small system has the same minimisers.
    """
    if A.shape[0] <= A.shape[1]:
        return A, b
    Q, R = np.linalg.qr(A)
    return R, Q.T @ b


def _best_subset(A, b, C, d, masks):
    """The feasible equality-constrained minimiser of least cost over the subsets ``masks``.

    For each mask, min ‖A y − b‖ subject to C_i y = d_i on the rows it holds solves the KKT
    system of the QR factor R (:func:`_reduce`, c = Qᵀb) in its augmented form, which keeps the
    conditioning of A rather than of AᵀA: with r = c − R y,

        r + R y = c,   Rᵀ r + Cᵀ λ = 0,   C_i y = d_i (i held),   λ_i = 0 (i free),

    all masks in one batched solve. The winner is then solved again through the null space of
    its rows (:func:`_equality_lstsq`), which holds them to round-off (a bound exactly).

    Returns
    -------
    tuple or None
        ``(y, λ, rows)``: the minimiser, the multipliers of every row (≥ 0 at a constrained
        minimum; zero on rows not held) and the held rows; None if no subset is feasible.
    """
    p, q = A.shape[1], C.shape[0]
    R, c = _reduce(A, b)
    k = R.shape[0]
    n = k + p + q
    K = np.zeros((len(masks), n, n))
    K[:, :k, :k] = np.eye(k)
    K[:, :k, k:k + p] = R
    K[:, k:k + p, :k] = R.T
    K[:, k:k + p, k + p:] = C.T
    K[:, k + p:, k:k + p] = masks[:, :, None] * C
    free = np.arange(k + p, n)
    K[:, free, free] = ~masks
    rhs = np.zeros((len(masks), n))
    rhs[:, :k] = c
    rhs[:, k + p:] = masks * d
    try:
        sol = np.linalg.solve(K, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return None
    ys, lams = sol[:, k:k + p], sol[:, k + p:]
    size = np.maximum(1.0, np.abs(ys).max(axis=1))
    feasible = np.all(ys @ C.T - d >= -FEASIBILITY_TOLERANCE * size[:, None], axis=1)
    feasible &= np.all(np.isfinite(sol), axis=1)
    if not feasible.any():
        return None
    cost = np.where(feasible, np.sum((ys @ R.T - c) ** 2, axis=1), np.inf)
    # several subsets can share the minimiser (a degenerate vertex); prefer the one whose
    # multipliers are all of the right sign, the certificate _exact asks for
    tied = np.flatnonzero(cost <= cost.min() * (1 + 1e-9) + 1e-15)
    worst_lam = np.min(np.where(masks[tied], lams[tied], np.inf), axis=1)
    best = int(tied[np.argmax(worst_lam)])
    rows = np.flatnonzero(masks[best])
    y = _equality_lstsq(R, c, C[rows], d[rows])
    if y is None or np.any(C @ y - d < -FEASIBILITY_TOLERANCE * max(1.0, np.abs(y).max())):
        y = ys[best]
    return y, lams[best], rows


def _equality_lstsq(A, b, E, e):
    """Minimise ‖A y − b‖ subject to E y = e through the null space of E; None if degenerate."""
    p = A.shape[1]
    if E.shape[0] == 0:
        return np.linalg.lstsq(A, b, rcond=None)[0]
    if E.shape[0] >= p:
        return None
    y0 = np.linalg.lstsq(E, e, rcond=None)[0]
    Z = null_space(E)
    if Z.shape[1] == 0:
        return None
    z = np.linalg.lstsq(A @ Z, b - A @ y0, rcond=None)[0]
    return y0 + Z @ z


def null_space(E) -> np.ndarray:
    """Orthonormal basis of the null space of E (columns); the identity when E has no rows.

    Parameters
    ----------
    E : array_like, shape (m, p)
        The equality-constraint matrix (a 1-D array is one row).

    Returns
    -------
    numpy.ndarray, shape (p, p - rank)
        Orthonormal columns spanning {x : E x = 0}.
    """
    E = np.atleast_2d(E)
    p = E.shape[1]
    if E.shape[0] == 0:
        return np.eye(p)
    _, s, vt = np.linalg.svd(E)
    rank = int(np.sum(s > 1e-12 * max(s.max(), 1.0)))
    return vt[rank:].T

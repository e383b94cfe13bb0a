"""Linear least squares under linear inequality constraints: exact active sets, and cvxpy.

The CLM and Lysmer fits are both problems of the form

    minimise ‖A x − b‖²  subject to  G x ≥ 0,  lo ≤ x ≤ hi,

small (a handful of unknowns, a handful of constraints) and solved many times with the same
shapes (one per soil in a sweep). The unknowns are scaled to order one first.

The problem is strictly convex when A has full column rank, so its minimiser is the minimiser
of the equality-constrained problem on its active set, and a set of linearly independent active
rows always suffices (conic Carathéodory). With q constraints on p unknowns there are at most
Σ_{k≤p} C(q, k) such sets (32 for the CLM fit): :data:`EXACT_SOLVER` solves every one of them
as one batch of small KKT systems on the QR factor of A, keeps the feasible one of least cost,
and answers only if its KKT multipliers have the right sign (a certificate of optimality);
otherwise cvxpy answers. cvxpy (Clarabel, then OSQP, then SCS) is also the reference the
tests compare the exact solver against; it is imported only when used, its problem is built
once per shape with ``Parameter`` objects and re-solved, and its answer is polished by the same
active-set solves over its nearly active constraints, so that exact data are fitted to
round-off rather than to the interior-point tolerance.
"""

from __future__ import annotations

import functools
import itertools
import warnings
from dataclasses import dataclass

import numpy as np

from clmfit.errors import InputError, SolverError

#: cvxpy solvers tried in this order; the first that answers is recorded.
DEFAULT_SOLVERS = ("CLARABEL", "OSQP", "SCS")
#: Name of the exact active-set solver, tried before :data:`DEFAULT_SOLVERS` by default.
EXACT_SOLVER = "exact active set"
#: Most inequality rows the exact solver enumerates the subsets of (more go to cvxpy).
MAX_EXACT_ROWS = 16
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

_PROBLEMS: dict = {}


@dataclass(frozen=True)
class LsqSolution:
    """The answer of :func:`solve_constrained_lstsq`.

    Attributes
    ----------
    x : numpy.ndarray
        The minimiser, in the caller's units.
    active : tuple of str
        Names of the constraints active at the minimiser.
    active_rows : numpy.ndarray
        The rows (in the caller's units) of the active constraints, shape (k, p).
    solver : str
        The solver that answered.
    status : str
        Its status (``optimal`` or ``optimal_inaccurate``), with ``+polished`` when the
        active-set polish was accepted.
    failed : tuple of str
        What each solver tried before ``solver`` answered said (empty when the first answered).
    """

    x: np.ndarray
    active: tuple
    active_rows: np.ndarray
    solver: str
    status: str
    failed: tuple = ()


def solve_constrained_lstsq(
    A, b, G, g_names, lower=None, upper=None, x_names=None, solvers=None
) -> LsqSolution:
    """Minimise ‖A x − b‖² subject to G x ≥ 0 and lower ≤ x ≤ upper.

    Parameters
    ----------
    A : array_like, shape (m, p)
        Design matrix (already weighted).
    b : array_like, shape (m,)
        Data (already weighted).
    G : array_like, shape (q, p)
        Rows of the homogeneous constraints G x ≥ 0.
    g_names : sequence of str, length q
        Names of those constraints, reported when active.
    lower, upper : array_like, shape (p,), optional
        Bounds on x; ±inf (or None) where there is none.
    x_names : sequence of str, optional
        Names of the unknowns, used to name active bounds.
    solvers : sequence of str, optional
        Solvers to try in order: :data:`EXACT_SOLVER` and cvxpy solver names (default the
        exact solver, then :data:`DEFAULT_SOLVERS`).

    Returns
    -------
    LsqSolution

    Raises
    ------
    InputError
        When the constraints and bounds admit no x.
    SolverError
        When no solver answers.
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    G = np.atleast_2d(np.asarray(G, dtype=float))
    p = A.shape[1]
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
        raise InputError("least squares: the design matrix or the data holds NaN or infinity; "
                         "expected finite numbers")
    x_names = list(x_names or [f"x{i}" for i in range(p)])
    lower = np.full(p, -np.inf) if lower is None else np.asarray(lower, dtype=float)
    upper = np.full(p, np.inf) if upper is None else np.asarray(upper, dtype=float)
    bad = np.flatnonzero(lower > upper)
    if bad.size:
        i = bad[0]
        raise InputError(
            f"bounds on {x_names[i]} are infeasible: lower {lower[i]:g} > upper {upper[i]:g}"
        )

    col = _norm(A)
    col[col == 0] = 1.0
    scale = 1.0 / col  # x = scale * y
    bnorm = float(_norm(b)) or 1.0
    As, bs = A * scale, b / bnorm
    Gs = G * scale
    Gs /= np.linalg.norm(Gs, axis=1, keepdims=True)
    has_lo, has_hi = np.isfinite(lower), np.isfinite(upper)
    lo_s, hi_s = lower / scale / bnorm, upper / scale / bnorm

    # all inequality rows in scaled units: C y >= d; the same rows unscaled in C_pattern
    eye = np.eye(p)
    C = np.vstack([Gs, eye[has_lo], -eye[has_hi]])
    C_pattern = np.vstack([G, eye[has_lo], -eye[has_hi]])
    d = np.concatenate([np.zeros(len(Gs)), lo_s[has_lo], -hi_s[has_hi]])
    names = (
        list(g_names)
        + [f"{x_names[i]} >= {lower[i]:g}" for i in np.flatnonzero(has_lo)]
        + [f"{x_names[i]} <= {upper[i]:g}" for i in np.flatnonzero(has_hi)]
    )

    errors = []

    bound_of = np.concatenate([np.flatnonzero(has_lo), np.flatnonzero(has_hi)])
    bound_value = np.concatenate([lower[has_lo], upper[has_hi]])

    def answer(ys, active, solver, status):
        x = ys * scale * bnorm
        held = active[active >= len(Gs)] - len(Gs)
        x[bound_of[held]] = bound_value[held]  # an active bound exactly, not to round-off
        return LsqSolution(
            x=x,
            active=tuple(names[i] for i in active),
            active_rows=(C[active] / scale) if active.size else np.zeros((0, p)),
            solver=solver, status=status, failed=tuple(errors),
        )

    for solver in solvers or (EXACT_SOLVER, *DEFAULT_SOLVERS):
        if solver == EXACT_SOLVER:
            found = _exact(As, bs, C, d, C_pattern)
            if isinstance(found, str):
                errors.append(f"{EXACT_SOLVER}: {found}")
                continue
            return answer(*found, solver, "optimal")
        found = _solve_cvxpy(solver, As, bs, C, d)
        if found == "infeasible":
            raise InputError(
                "the constraints and bounds admit no parameter set (infeasible): "
                + ", ".join(names[len(g_names):] or names)
            )
        if isinstance(found, str):
            errors.append(f"{solver}: {found}")
            continue
        ys, status = found
        ys, active, polished = _polish(As, bs, C, d, ys)
        return answer(ys, active, solver, status + ("+polished" if polished else ""))
    raise SolverError("no solver reached an answer: " + "; ".join(errors))


def _solve_cvxpy(solver, A, b, C, d):
    """``(y, status)`` from the cvxpy solver ``solver`` for scaled data, else why not (str).

    The string ``"infeasible"`` means the solver proved the constraints infeasible. The problem
    is built once per shape with ``Parameter`` objects and re-solved.
    """
    import cvxpy as cp

    if solver not in cp.installed_solvers():
        return "not installed"
    (m, p), q = A.shape, C.shape[0]
    key = (m, p, q)
    if key not in _PROBLEMS:
        y = cp.Variable(p)
        Ap, bp = cp.Parameter((m, p)), cp.Parameter(m)
        Cp, dp = cp.Parameter((q, p)), cp.Parameter(q)
        prob = cp.Problem(cp.Minimize(cp.sum_squares(Ap @ y - bp)), [Cp @ y >= dp])
        _PROBLEMS[key] = (prob, y, Ap, bp, Cp, dp)
    prob, y, Ap, bp, Cp, dp = _PROBLEMS[key]
    Ap.value, bp.value, Cp.value, dp.value = A, b, C, d
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            prob.solve(solver=solver)
    except (cp.error.SolverError, ValueError, ArithmeticError) as exc:
        return str(exc)
    status = str(prob.status)
    if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        return "infeasible"
    if status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) and y.value is not None:
        return np.asarray(y.value, dtype=float), status
    return f"status {status}"


def _norm(a) -> np.ndarray:
    """Euclidean norm of a vector or of each column, without overflow for |a| near 1e308."""
    n = np.linalg.norm(a, axis=0)
    if np.all(np.isfinite(n)):
        return n  # the plain norm whenever it is finite, so ordinary fits stay bit-identical
    big = np.abs(a).max(axis=0)
    safe = np.where(big > 0, big, 1.0)
    return big * np.linalg.norm(a / safe, axis=0)


def _exact(A, b, C, d, C_pattern):
    """``(y, active)``, the certified minimiser of ‖A y − b‖² with C y ≥ d, else why not (str).

    Every linearly independent subset of the rows is solved as equalities (:func:`_best_subset`);
    the feasible candidate of least cost is the minimiser when A has full column rank, and
    its KKT multipliers, all ≥ 0, certify it. ``C_pattern`` holds the rows before scaling,
    which have the same independent subsets and are the same for every soil of a sweep.
    """
    q, p = C.shape
    if q > MAX_EXACT_ROWS:
        return f"{q} constraints, more than the {MAX_EXACT_ROWS} it enumerates"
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
    """Orthonormal basis of the null space of E (columns); the identity when E has no rows."""
    E = np.atleast_2d(E)
    p = E.shape[1]
    if E.shape[0] == 0:
        return np.eye(p)
    _, s, vt = np.linalg.svd(E)
    rank = int(np.sum(s > 1e-12 * max(s.max(), 1.0)))
    return vt[rank:].T


def covariance(A, residual, active_rows=None) -> np.ndarray:
    """Linearised covariance of a least-squares estimate, restricted to the free directions.

    Parameters
    ----------
    A : array_like, shape (m, p)
        Weighted design matrix, in the units of x.
    residual : array_like, shape (m,)
        Weighted residual A x − b at the estimate.
    active_rows : array_like, shape (k, p), optional
        Active constraint rows; the estimate does not move across them.

    Returns
    -------
    numpy.ndarray, shape (p, p)
        s² Z (ZᵀAᵀAZ)⁻¹ Zᵀ with s² = ‖r‖² / (m − p + k) and Z the null space of the active rows.
    """
    A = np.asarray(A, dtype=float)
    m, p = A.shape
    rows = np.zeros((0, p)) if active_rows is None else np.atleast_2d(active_rows)
    Z = null_space(rows)
    dof = m - Z.shape[1]
    s2 = float(np.sum(np.asarray(residual) ** 2)) / max(dof, 1)
    col = np.linalg.norm(A @ Z, axis=0)
    col[col == 0] = 1.0
    AZ = (A @ Z) / col
    inner = np.linalg.pinv(AZ.T @ AZ) / np.outer(col, col)
    return s2 * Z @ inner @ Z.T

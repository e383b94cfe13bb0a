"""Linear least squares under linear inequality constraints, solved with cvxpy.

The CLM and Lysmer fits are both problems of the form

    minimise ‖A x − b‖²  subject to  G x ≥ 0,  lo ≤ x ≤ hi,

small (a handful of unknowns) and solved many times with the same shapes (one per soil in a
sweep). The problem is therefore built once per shape with cvxpy ``Parameter``s and re-solved.
The unknowns are scaled to order one before the solver sees them, and the solver's answer is
polished by solving the equality-constrained problem on its active set exactly, so that exact
data are fitted to round-off rather than to the interior-point tolerance.
"""

from __future__ import annotations

import itertools
import warnings
from dataclasses import dataclass

import numpy as np

from clmfit.errors import InputError, SolverError

#: Solvers tried in this order; the first that answers is recorded.
DEFAULT_SOLVERS = ("CLARABEL", "OSQP", "SCS")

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
        cvxpy solver names to try in order (default :data:`DEFAULT_SOLVERS`).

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
    import cvxpy as cp

    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    G = np.atleast_2d(np.asarray(G, dtype=float))
    m, p = A.shape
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

    # all inequality rows in scaled units: C y >= d
    C = np.vstack([Gs, np.eye(p)[has_lo], -np.eye(p)[has_hi]])
    d = np.concatenate([np.zeros(len(Gs)), lo_s[has_lo], -hi_s[has_hi]])
    names = (
        list(g_names)
        + [f"{x_names[i]} >= {lower[i]:g}" for i in np.flatnonzero(has_lo)]
        + [f"{x_names[i]} <= {upper[i]:g}" for i in np.flatnonzero(has_hi)]
    )

    key = (m, p, C.shape[0])
    if key not in _PROBLEMS:
        y = cp.Variable(p)
        Ap, bp = cp.Parameter((m, p)), cp.Parameter(m)
        Cp, dp = cp.Parameter(C.shape), cp.Parameter(C.shape[0])
        prob = cp.Problem(cp.Minimize(cp.sum_squares(Ap @ y - bp)), [Cp @ y >= dp])
        _PROBLEMS[key] = (prob, y, Ap, bp, Cp, dp)
    prob, y, Ap, bp, Cp, dp = _PROBLEMS[key]
    Ap.value, bp.value, Cp.value, dp.value = As, bs, C, d

    errors = []
    for solver in solvers or DEFAULT_SOLVERS:
        if solver not in cp.installed_solvers():
            errors.append(f"{solver}: not installed")
            continue
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                prob.solve(solver=solver)
        except (cp.error.SolverError, ValueError, ArithmeticError) as exc:
            errors.append(f"{solver}: {exc}")
            continue
        status = str(prob.status)
        if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            raise InputError(
                "the constraints and bounds admit no parameter set (infeasible): "
                + ", ".join(names[len(g_names):] or names)
            )
        if status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) and y.value is not None:
            ys = np.asarray(y.value, dtype=float)
            ys, active, polished = _polish(As, bs, C, d, ys)
            return LsqSolution(
                x=ys * scale * bnorm,
                active=tuple(names[i] for i in active),
                active_rows=(C[active] / scale) if active.size else np.zeros((0, p)),
                solver=solver,
                status=status + ("+polished" if polished else ""),
                failed=tuple(errors),
            )
        errors.append(f"{solver}: status {status}")
    raise SolverError("no solver reached an answer: " + "; ".join(errors))


def _norm(a) -> np.ndarray:
    """Euclidean norm of a vector or of each column, without overflow for |a| near 1e308."""
    n = np.linalg.norm(a, axis=0)
    if np.all(np.isfinite(n)):
        return n  # the plain norm whenever it is finite, so ordinary fits stay bit-identical
    big = np.abs(a).max(axis=0)
    safe = np.where(big > 0, big, 1.0)
    return big * np.linalg.norm(a / safe, axis=0)


def _polish(A, b, C, d, y):
    """The exact minimiser on the active set nearest the solver's answer ``y``.

    Every subset of the nearly active constraints (scaled slack below
    :data:`CANDIDATE_TOLERANCE`, at most :data:`MAX_CANDIDATES` of them) is tried as a set of
    equalities; the feasible solution with the lowest objective is kept if it is no worse than
    ``y``. An interior-point answer stops a little inside the feasible set; this puts it on the
    constraints it was heading for.
    """
    size = max(1.0, np.abs(y).max())
    slack = C @ y - d
    order = np.argsort(slack)
    candidates = order[slack[order] <= CANDIDATE_TOLERANCE * size][:MAX_CANDIDATES]
    best, best_obj = None, np.sum((A @ y - b) ** 2) * (1 + 1e-9) + 1e-15
    for k in range(candidates.size + 1):
        for subset in itertools.combinations(candidates, k):
            rows = np.array(subset, dtype=int)
            y_new = _equality_lstsq(A, b, C[rows], d[rows])
            if y_new is None or np.any(C @ y_new - d < -1e-10 * size):
                continue
            obj = np.sum((A @ y_new - b) ** 2)
            if obj <= best_obj:
                best, best_obj = y_new, obj
    if best is None:
        return y, np.flatnonzero(slack <= ACTIVE_TOLERANCE * size), False
    size = max(1.0, np.abs(best).max())
    return best, np.flatnonzero(C @ best - d <= ACTIVE_TOLERANCE * size), True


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

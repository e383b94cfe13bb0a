"""Static condensation of the internal dofs of a track (the extended CLM's, which fall apart
into small groups): the Schur complement on the others and the products that recover them.
Plain numpy, run once per simulation (:func:`clmfit.run.stepping.prepare`).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def _inverse_by_parts(a) -> sp.csr_matrix:
    """A⁻¹ of a sparse matrix that falls apart into small independent groups of dofs (its
    connected components), inverted group by group, the groups of one size at once.
    """
    from scipy.sparse.csgraph import connected_components

    a = sp.csr_matrix(a)
    _, label = connected_components(a, directed=False)
    order = np.argsort(label, kind="stable")
    sizes = np.bincount(label)
    start = np.concatenate([[0], np.cumsum(sizes)])
    rows, cols, vals = [], [], []
    for size in np.unique(sizes):
        groups = np.nonzero(sizes == size)[0]
        idx = order[start[groups][:, None] + np.arange(size)[None, :]]  # (g, size)
        r = np.repeat(idx, size, axis=1)
        c = np.tile(idx, (1, size))
        blocks = np.asarray(a[r.ravel(), c.ravel()]).reshape(len(idx), size, size)
        inv = np.linalg.inv(blocks)
        if not np.all(np.isfinite(inv)):
            raise np.linalg.LinAlgError("singular block of internal dofs")
        rows.append(r.ravel())
        cols.append(c.ravel())
        vals.append(inv.ravel())
    n = a.shape[0]
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(n, n))


def condense(a, q: np.ndarray) -> tuple:
    """Eliminate the dofs ``q`` of a sparse matrix whose q–q part falls apart into small
    groups (the internal dofs of an extended CLM cell: in the states form each pole's own state
    at each sleeper, in the network form each term's dofs, which join only their cell's
    foundations and the ground).

    With t the other dofs, A x = b is solved as x_t = S⁻¹ (b_t − G b_q) and
    x_q = A_qq⁻¹ b_q − H x_t, where G = A_tq A_qq⁻¹, H = A_qq⁻¹ A_qt and S = A_tt − G A_qt
    (the Schur complement, banded like the track without its internal dofs; H = Gᵀ when A is
    symmetric).

    Parameters
    ----------
    a : scipy.sparse matrix
        The square matrix A.
    q : numpy.ndarray of int
        The dofs to eliminate.

    Returns
    -------
    (S, −G, A_qq⁻¹, −H) : tuple of scipy.sparse.csr_matrix
        Each in the numbering of ``a`` (shape of ``a``): S with a unit diagonal on the dofs q,
        −G from q into t, A_qq⁻¹ from q into q and −H from t into q.

    Raises
    ------
    numpy.linalg.LinAlgError
        A group of A_qq is singular.
    """
    a = sp.csr_matrix(a)
    n = a.shape[0]
    q = np.asarray(q, dtype=np.int64)
    t = np.setdiff1d(np.arange(n), q)
    h = _inverse_by_parts(a[q][:, q])
    atq, aqt = a[t][:, q], a[q][:, t]
    g = (atq @ h).tocsr()
    s_tt = (a[t][:, t] - g @ aqt).tocoo()
    pt = sp.csr_matrix((np.ones(len(t)), (t, np.arange(len(t)))), shape=(n, len(t)))
    pq = sp.csr_matrix((np.ones(len(q)), (q, np.arange(len(q)))), shape=(n, len(q)))
    s = (pt @ s_tt @ pt.T + pq @ pq.T).tocsr()
    return (s, (-(pt @ g @ pq.T)).tocsr(), (pq @ h @ pq.T).tocsr(),
            (-(pq @ (h @ aqt) @ pt.T)).tocsr())

"""The sparse patch operator of the tabulated transfer functions (:mod:`.transfer_table`).

Row by row (one receiver each) the weights that turn grid values of a radial function into its
mean over the loaded patch: a product Gauss–Legendre rule over the patch, each point read from
the grid by Lagrange interpolation of degree 7.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse

from clmfit.soil.geometry import gauss_legendre
from clmfit.soil.transfer_terms import rule_order

#: Nodes of the Lagrange stencil (degree 7).
STENCIL = 8
#: Most entries (points × stencil) handled at once while building the matrix.
BLOCK_ENTRIES = 2**21


def lagrange_weights(nodes: np.ndarray, r: np.ndarray, uniform=None):
    """First node index s and weights L_m, m < STENCIL, of the interpolation at ``r``
    from nodes s … s + STENCIL − 1 (r in the middle interval where the grid allows).

    ``uniform`` = (u, h): the nodes from index u on have the step h (which saves the
    nodes' look-ups when every stencil is there).

    Parameters
    ----------
    nodes : numpy.ndarray, shape (nn,)
        Increasing grid nodes [m].
    r : numpy.ndarray
        The points to interpolate at [m].
    uniform : tuple of (int, float), optional
        (u, h): the nodes from index u on are uniform with step h [m].

    Returns
    -------
    s : numpy.ndarray of int, shape r.shape
    weights : numpy.ndarray, shape r.shape + (STENCIL,)
    """
    last = nodes.size - STENCIL
    done = False
    if uniform is not None and uniform[0] < nodes.size:
        u, h = uniform
        t = (r - nodes[u]) / h  # in steps from node u
        s = np.clip(np.floor(t).astype(np.intp) + (u - STENCIL // 2 + 1), 0, last)
        if s.min() >= u:
            t -= s - u
            d = [t - n for n in range(STENCIL)]
            inverse = _UNIFORM_INVERSE
            done = True
    if not done:
        s = np.clip(np.searchsorted(nodes, r) - STENCIL // 2, 0, last)
        d = [r - nodes[s + n] for n in range(STENCIL)]
        inverse = np.moveaxis(_inverse_denominators(nodes)[s], -1, 0)
    weights = np.empty((*r.shape, STENCIL))
    left = np.ones(r.shape)
    for m in range(STENCIL):  # L_m = Π_{n<m} d_n Π_{n>m} d_n / Π_{n≠m} (x_m − x_n)
        weights[..., m] = left
        left = left * d[m]
    right = np.ones(r.shape)
    for m in range(STENCIL - 1, -1, -1):
        weights[..., m] *= right * inverse[m]
        right = right * d[m]
    return s, weights


def _inverse_denominators(nodes: np.ndarray) -> np.ndarray:
    """1/Π_{n≠m} (x_{s+m} − x_{s+n}) of every stencil s and node m, shape (stencils, STENCIL)."""
    x = np.lib.stride_tricks.sliding_window_view(nodes, STENCIL)
    den = np.ones(x.shape)
    for m in range(STENCIL):
        for n in range(STENCIL):
            if n != m:
                den[:, m] *= x[:, m] - x[:, n]
    return 1.0 / den


#: _inverse_denominators of unit-spaced nodes.
_UNIFORM_INVERSE = _inverse_denominators(np.arange(float(STENCIL)))[0]


def patch_operator(x, y, a, b, nodes, k_max, uniform=None, keep=0.0):
    """The sparse matrix S, row d·nx + i the weights of the grid values whose sum is the patch
    mean at (x_i, y_d), the rule's patch mean of 1/(2πr) at each (x_i, y_d), and the rule
    itself for the rows nearer than ``keep``.

    Each row has its own product Gauss–Legendre rule (:func:`row_rules`).

    Parameters
    ----------
    x, y : numpy.ndarray
        Offsets along the track and distances [m].
    a, b : float
        Patch sides [m].
    nodes : numpy.ndarray
        The radial grid (:func:`clmfit.soil.transfer_table.radial_grid`) [m].
    k_max : float
        |k_R| at the highest frequency [1/m].
    uniform : tuple, optional
        Where the nodes are uniform (:func:`lagrange_weights`).
    keep : float
        Rows with a point nearer than this are returned with their points [m].

    Returns
    -------
    S : scipy.sparse.csr_matrix, shape (nd·nx, nodes.size)
    inverse : numpy.ndarray, shape (nd·nx,)
        [1/m].
    near : list of tuple
        (rows, their points' distances r (rows × points) [m], the points' weights), one for
        each rule.
    """
    X = np.tile(np.asarray(x, dtype=float), len(y))
    Y = np.repeat(np.asarray(y, dtype=float), len(x))
    n_a, n_b = row_rules(X, Y, a, b, k_max)
    order, blocks, inverse, near = [], [], [], []
    for na, nb in sorted(set(zip(n_a.tolist(), n_b.tolist(), strict=True))):
        rows = np.flatnonzero((n_a == na) & (n_b == nb))
        ta, wa = gauss_legendre(na)
        tb, wb = gauss_legendre(nb)
        xa, yb = 0.5 * a * ta, 0.5 * b * tb
        w = 0.25 * (wa[:, None] * wb[None, :]).ravel()
        step = max(1, BLOCK_ENTRIES // (w.size * STENCIL))
        for lo in range(0, rows.size, step):
            part = rows[lo:lo + step]
            r = np.hypot(X[part, None, None] - xa[None, :, None],
                         Y[part, None, None] - yb[None, None, :]).reshape(part.size, w.size)
            inverse.append((w / (2 * np.pi * r)).sum(axis=1))
            kept = r.min(axis=1) < keep
            near.append((part[kept], r[kept], w))
            blocks.append(_rows(r, w, nodes, uniform))
            order.append(part)
    S = sparse.vstack(blocks, format="csr") if len(blocks) > 1 else blocks[0]
    order = np.concatenate(order)
    back = np.empty_like(order)
    back[order] = np.arange(order.size)
    return S[back], np.concatenate(inverse)[back], near


def row_rules(X, Y, a, b, k_max):
    """Nodes (n_a, n_b) of each row's rule along and across the track.

    Over the patch, the field seen from (X, Y) varies like e^{−ik r} with ∂r/∂ξ ≤ (|X| +
    a/2)/r_min, a curvature k/r_min and an amplitude changing on the scale r_min: the rule
    of :func:`clmfit.soil.transfer_terms.patch_rule` for the wavenumber k (|X| + a/2)/r_min
    + √(k/r_min) + 2/r_min (and no more than for k itself), r_min the nearest point.

    Parameters
    ----------
    X, Y : numpy.ndarray
        Offset of each row from the patch centre, along and across the track [m].
    a, b : float
        Length and width of the patch [m].
    k_max : float
        Largest wavenumber of the field [1/m].

    Returns
    -------
    n_a, n_b : numpy.ndarray of int
        Nodes of the rule along and across the track.
    """
    r_min = np.hypot(np.maximum(np.abs(X) - 0.5 * a, 0.0), Y - 0.5 * b)
    extra = np.sqrt(k_max / r_min) + 2.0 / r_min
    k_a = np.minimum(k_max * (np.abs(X) + 0.5 * a) / r_min + extra, k_max)
    k_b = np.minimum(k_max * (Y + 0.5 * b) / r_min + extra, k_max)
    return rule_order(k_a, a), rule_order(k_b, b)


def _rows(r, w, nodes, uniform):
    """CSR rows: Σ_p w_p × (the interpolation of the grid at r[:, p])."""
    s, L = lagrange_weights(nodes, r, uniform)
    first = s.min(axis=1)
    width = int((s.max(axis=1) - first).max()) + STENCIL
    offset = (s - first[:, None])[..., None] + np.arange(STENCIL)
    flat = (np.arange(r.shape[0])[:, None, None] * width + offset).ravel()
    data = np.bincount(flat, (w[None, :, None] * L).ravel(), r.shape[0] * width)
    cols = np.minimum(first[:, None] + np.arange(width), nodes.size - 1)
    return sparse.csr_matrix((data, cols.ravel(), np.arange(r.shape[0] + 1) * width),
                             shape=(r.shape[0], nodes.size))

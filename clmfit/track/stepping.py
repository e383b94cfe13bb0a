"""Compiled time stepping of :func:`clmfit.track.simulate.simulate` (numba, when installed).

The same implicit Newmark scheme as the reference loop in :mod:`clmfit.track.simulate`, with the
same contact treatment, written as one compiled loop, so that no Python runs per step, and
reformulated so that a step is a few passes along the track that vectorise:

- the three-level recurrence A Δu₊ = B Δu + D Δu₋ + F is stepped as
  Δu₊ = 2Δu − Δu₋ + A⁻¹(−4K Δu − (4/dt) C (Δu − Δu₋) + F), using B = 2A − 4K − 4C/dt and
  D = −A + 4C/dt: one product with K and one with the much sparser C instead of two products
  with the denser B and D;
- A (symmetric positive definite) is block tridiagonal with one block per sleeper bay, and only
  three unknowns of a block couple to the next one. Its block LDLᵀ elimination
  (:func:`block_factor`) turns a solve into products with the inverted Schur complements for
  all blocks at once, plus two short recurrences on the coupled unknowns: a banded Cholesky
  back-substitution is instead one long chain of dependent scalar operations;
- vectors are stored block-major (entry p of every block contiguous), so every product is a
  loop along the track, and the interior blocks, identical to a few ulps, share one set of
  coefficients.

The results agree with the reference loop to round-off (``tests/test_simulate_fast.py``).
numba is imported, and the kernels compiled (or loaded from numba's on-disk cache), only when
a compiled run starts (:func:`jit`); without numba, :func:`available` is False and the
reference loop runs.
"""

from __future__ import annotations

import importlib.util
import time

import numpy as np
import scipy.sparse as sp

from clmfit.errors import SolverError
from clmfit.track.contact import solve_contact
from clmfit.track.fe import hermite

#: The kernels, compiled by :func:`jit`: name → whether products and sums may fuse (LLVM's
#: ``contract``, nothing else of fast-math; half the operations in the long loops).
_KERNELS = {"_hermite": False, "_contact": False, "_apply": True, "_sweep": True,
            "_block_solve": False, "_unit_column": False, "_steps": False}
_hermite = hermite
_contact = solve_contact
_compiled = False


def available() -> bool:
    """True when the compiled stepping can run (numba is installed)."""
    return importlib.util.find_spec("numba") is not None


def jit() -> None:
    """Compile the kernels (or load them from numba's cache) and bind them in this module.

    Raises
    ------
    ImportError
        numba is not installed.
    """
    global _compiled
    if _compiled:
        return
    import numba

    g = globals()
    for name, fma in _KERNELS.items():
        g[name] = numba.njit(cache=True, fastmath={"contract"} if fma else False)(g[name])
    _compiled = True


class BlockTridiagonal:
    """The track part of a banded symmetric matrix as a block-tridiagonal matrix, one block per bay.

    Numbered along the track, the degrees of freedom of sleeper bay k are k m … k m + m − 1
    (m per bay; the last sleeper node is padded to a full block), and only the rows ``R`` of
    block k couple to the columns ``Cs`` of block k + 1 (the rail's last node to the next
    sleeper node, and the foundation chain).

    Parameters
    ----------
    a : scipy.sparse matrix
        Symmetric, shape (nt, nt).
    m : int
        Block size (degrees of freedom per bay).
    pad : float
        Diagonal of the padding rows.

    Attributes
    ----------
    diag : numpy.ndarray, shape (nb, m, m)
        Diagonal blocks.
    coupling : numpy.ndarray, shape (nb, r, c)
        ``coupling[k] = a[block k − 1 rows R, block k columns Cs]`` (zero for k = 0).
    rows, cols : numpy.ndarray of int
        R and Cs.
    """

    def __init__(self, a, m: int, pad: float = 1.0):
        a = sp.coo_matrix(a)
        nt = a.shape[0]
        self.m = m
        self.nt = nt
        self.nb = -(-nt // m)
        kr, kc = a.row // m, a.col // m
        if np.any(np.abs(kr - kc) > 1):
            raise ValueError("matrix is not block tridiagonal with this block size")
        up = kc == kr + 1
        self.rows = np.unique(a.row[up] % m)
        self.cols = np.unique(a.col[up] % m)
        r_pos = np.searchsorted(self.rows, a.row[up] % m)
        c_pos = np.searchsorted(self.cols, a.col[up] % m)
        self.diag = np.zeros((self.nb, m, m))
        same = kr == kc
        np.add.at(self.diag, (kr[same], a.row[same] % m, a.col[same] % m), a.data[same])
        extra = np.arange(nt, self.nb * m)
        self.diag[extra // m, extra % m, extra % m] = pad
        self.coupling = np.zeros((self.nb, len(self.rows), len(self.cols)))
        np.add.at(self.coupling, (kc[up], r_pos, c_pos), a.data[up])

    def index(self, dofs) -> np.ndarray:
        """Positions of track degrees of freedom in a block-major vector (see :func:`_apply`):
        dof k m + p is at p nb + k."""
        dofs = np.asarray(dofs, dtype=np.int64)
        return (dofs % self.m) * self.nb + dofs // self.m


#: Relative tolerance under which two blocks' coefficients count as equal (a few ulps): the
#: interior of a long track then shares one set of coefficients.
SAME_BLOCK_RTOL = 4 * np.finfo(float).eps


#: Source rows summed in one pass over the interior (amortises the loop set-up per row).
GROUP = 4


def _operator_pairs(j, i, shift, vals) -> tuple:
    """A block-banded operator out[i, k] += c(k) v[j, k + shift] in the form :func:`_apply` takes.

    Parameters
    ----------
    j, i, shift : sequence of int
        Source row, destination row and block shift (−1, 0, 1) of each pair.
    vals : numpy.ndarray, shape (n_pairs, nb)
        c(k) of each pair at each destination block k (entries at blocks without a source are
        never read).

    Returns
    -------
    tuple
        (interior, edges). The blocks k_u ≤ k < k_t around the middle of the track whose
        coefficients all agree with the middle block's to :data:`SAME_BLOCK_RTOL` share them:
        ``interior`` = (k_u, k_t, out rows (g,), source rows (g, GROUP), shifts (g, GROUP),
        coefficients (g, GROUP)), the pairs of one out row taken :data:`GROUP` at a time
        (padded with zero coefficients). The other blocks keep their own: ``edges`` = (blocks
        (e,), source rows, out rows, shifts (n_pairs,), coefficients (n_pairs, e)).
    """
    j, i, shift = (np.asarray(v, dtype=np.int64) for v in (j, i, shift))
    vals = np.array(vals, dtype=float)
    nb = vals.shape[1]
    mid = nb // 2
    scale = np.abs(vals).max(axis=1, keepdims=True)
    same = np.all(np.abs(vals - vals[:, mid:mid + 1]) <= SAME_BLOCK_RTOL * scale, axis=0)
    k_u = mid
    while k_u > 1 and same[k_u - 1]:  # blocks 0 and nb − 1 lack a neighbour: always edges
        k_u -= 1
    k_t = mid + 1
    while k_t < nb - 1 and same[k_t]:
        k_t += 1
    if k_t - k_u < 2:
        k_u = k_t = nb  # too short a track for an interior: every block is an edge
    rows, srcs, shifts, coefs = [], [], [], []
    for row in np.unique(i):
        mine = np.nonzero(i == row)[0]
        for g in range(0, len(mine), GROUP):
            take = mine[g:g + GROUP]
            pad = GROUP - len(take)
            rows.append(row)
            srcs.append(np.concatenate([j[take], np.full(pad, j[take[0]])]))
            shifts.append(np.concatenate([shift[take], np.zeros(pad, dtype=np.int64)]))
            c = np.zeros((GROUP, nb))
            c[: len(take)] = vals[take]
            c[: len(take)][(shift[take] == -1), 0] = 0.0  # no source block there
            c[: len(take)][(shift[take] == 1), nb - 1] = 0.0
            coefs.append(c)
    g = len(rows)
    c = np.array(coefs, dtype=float).reshape(g, GROUP, nb)
    interior = (k_u, k_t, np.array(rows, dtype=np.int64),
                np.array(srcs, dtype=np.int64).reshape(g, GROUP),
                np.array(shifts, dtype=np.int64).reshape(g, GROUP), c[:, :, mid].copy())
    edges = (np.concatenate([np.arange(min(k_u, nb)), np.arange(k_t, nb)]).astype(np.int64),
             np.ascontiguousarray(np.concatenate([c[:, :, :min(k_u, nb)], c[:, :, k_t:]],
                                                 axis=2).transpose(2, 0, 1)))
    return interior, edges


def _matrix_pairs(a: BlockTridiagonal) -> tuple:
    """The product with ``a`` (diagonal blocks and couplings) as :func:`_operator_pairs`."""
    nb = a.nb
    js, is_, shifts, vals = [], [], [], []
    nz = np.nonzero(np.any(a.diag != 0.0, axis=0))
    for i, j in zip(*nz, strict=True):
        js.append(j), is_.append(i), shifts.append(0), vals.append(a.diag[:, i, j])
    for q, rq in enumerate(a.rows):
        for p, cp in enumerate(a.cols):
            e = a.coupling[:, q, p]
            if not np.any(e):
                continue
            # Eᵀ v_{k−1}[R] into block k, and E v_{k+1}[Cs] into block k
            js.append(rq), is_.append(cp), shifts.append(-1), vals.append(e)
            js.append(cp), is_.append(rq), shifts.append(1), vals.append(np.append(e[1:], 0.0))
    return _operator_pairs(js, is_, shifts, np.array(vals).reshape(len(js), nb))


def block_factor(a: BlockTridiagonal) -> tuple:
    """Block LDLᵀ elimination of an SPD block-tridiagonal matrix, for :func:`_block_solve`.

    The Schur complements S_0 = A_00, S_k = A_kk − E_kᵀ S_{k−1}⁻¹ E_k (E_k the coupling of
    blocks k − 1 and k, rows R × columns Cs) are inverted explicitly. A solve is then products
    with S_k⁻¹ that run along the track, for all blocks at once (they vectorise), and two short
    recurrences on the few coupled unknowns of each block:

    - forward, z_k = S_k⁻¹ b_k − S_k⁻¹[:, Cs] E_kᵀ z_{k−1}[R],
    - backward, x_k = z_k − S_k⁻¹[:, R] E_{k+1} x_{k+1}[Cs].

    Away from the track's ends S_k converges to a constant within a few blocks, so the interior
    shares one set of coefficients (:func:`_operator_pairs`).

    Returns
    -------
    tuple
        (S⁻¹, forward, backward, R, Cs): the products with S⁻¹ as :func:`_operator_pairs`, the
        two recurrences as :func:`_sweep` takes them (``forward[k]`` = S_k⁻¹[:, Cs] E_kᵀ,
        ``backward[k]`` = S_k⁻¹[:, R] E_{k+1}), R and Cs padded to three rows.

    Raises
    ------
    numpy.linalg.LinAlgError
        A Schur complement is not positive definite.
    """
    nb, m = a.nb, a.m
    rr, cc = a.rows, a.cols
    inv = np.empty((nb, m, m))
    fwd = np.zeros((nb, m, len(rr)))  # S_k⁻¹[:, Cs] E_kᵀ
    bwd = np.zeros((nb, m, len(cc)))  # S_k⁻¹[:, R] E_{k+1}
    s_prev = None
    k = 0
    while k < nb:
        s = a.diag[k].copy()
        if k > 0:
            e = a.coupling[k]
            s[np.ix_(cc, cc)] -= e.T @ s_prev[np.ix_(rr, rr)] @ e
        li = np.linalg.inv(np.linalg.cholesky(s))  # cholesky raises when not definite
        s_inv = li.T @ li
        inv[k] = s_inv
        if k > 0:
            fwd[k] = s_inv[:, cc] @ a.coupling[k].T
            bwd[k - 1] = s_prev[:, rr] @ a.coupling[k]
        end = k + 1
        if k > 0 and np.all(np.abs(s_inv - s_prev) <= SAME_BLOCK_RTOL * np.abs(s_inv).max()):
            # the recursion has converged: the following blocks with the same entries share it
            while (end < nb and np.array_equal(a.diag[end], a.diag[k])
                   and np.array_equal(a.coupling[end], a.coupling[k])):
                end += 1
            inv[k + 1:end] = s_inv
            fwd[k + 1:end] = fwd[k]
            bwd[k:end - 1] = s_inv[:, rr] @ a.coupling[k]
        s_prev = s_inv
        k = end
    i, j = np.nonzero(np.ones((m, m)))
    dense = _operator_pairs(j, i, np.zeros(m * m), inv[:, i, j].T)
    rest_r = np.setdiff1d(np.arange(m), rr)
    rest_c = np.setdiff1d(np.arange(m), cc)
    return dense, _three(fwd), _three(bwd), _padded(rr, rest_r), _padded(cc, rest_c)


def _three(coef: np.ndarray) -> np.ndarray:
    """A sweep's coefficients (nb, m, n ≤ 3) padded with zeros to three coupled unknowns."""
    n = coef.shape[2]
    if n > 3:
        raise ValueError(f"{n} coupled unknowns per block; at most 3 are supported")
    out = np.zeros((*coef.shape[:2], 3))
    out[:, :, :n] = coef
    return out


def _padded(rows: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """The coupled rows padded to three with rows of ``rest`` (whose coefficients are zero)."""
    return np.concatenate([rows, rest[: 3 - len(rows)]]).astype(np.int64)


def _apply(op, v, out, k0, k1):
    """out[i, k] += c(k) v[j, k + shift] for every pair of ``op`` (see :func:`_operator_pairs`)
    and the out blocks k0 ≤ k < k1.

    Vectors are block-major, shape (m, nb): entry p of every block in one contiguous row, so
    over the interior, where the coefficients do not change, each group of pairs is one loop
    along the track.
    """
    (k_u, k_t, g_out, g_src, g_shift, g_coef), (blocks, e_coef) = op
    nb = v.shape[1]
    a, b = max(k_u, k0), min(k_t, k1)
    for g in range(len(g_out)):
        # slices indexed from 0: the loop vectorises (no index checks)
        o = out[g_out[g], a:b]
        s0, s1, s2, s3 = g_shift[g, 0], g_shift[g, 1], g_shift[g, 2], g_shift[g, 3]
        w0 = v[g_src[g, 0], a + s0:b + s0]
        w1 = v[g_src[g, 1], a + s1:b + s1]
        w2 = v[g_src[g, 2], a + s2:b + s2]
        w3 = v[g_src[g, 3], a + s3:b + s3]
        c0, c1, c2, c3 = g_coef[g, 0], g_coef[g, 1], g_coef[g, 2], g_coef[g, 3]
        for k in range(b - a):
            o[k] += c0 * w0[k] + c1 * w1[k] + c2 * w2[k] + c3 * w3[k]
    for b in range(len(blocks)):
        k = blocks[b]
        if k < k0 or k >= k1:
            continue
        c = e_coef[b]
        for g in range(len(g_out)):
            acc = 0.0
            for q in range(4):  # a source outside the track has a zero coefficient
                kk = min(max(k + g_shift[g, q], 0), nb - 1)
                acc += c[g, q] * v[g_src[g, q], kk]
            out[g_out[g], k] += acc


def _sweep(coef, rows, x, k0, k1, step):
    """x[:, k] −= coef[k] x[rows, k − step] for k from k0 to k1 (exclusive), in this order.

    The three coupled values of the previous block are carried in registers: this recurrence is
    the one sequential part of a solve, and the other rows' updates fill the time it waits.
    """
    m = x.shape[0]
    r0, r1, r2 = rows[0], rows[1], rows[2]
    p0, p1, p2 = x[r0, k0 - step], x[r1, k0 - step], x[r2, k0 - step]
    for k in range(k0, k1, step):
        c = coef[k]
        for i in range(m):
            x[i, k] -= c[i, 0] * p0 + c[i, 1] * p1 + c[i, 2] * p2
        p0, p1, p2 = x[r0, k], x[r1, k], x[r2, k]


def _block_solve(factor, b, x, k0, k1):
    """x = A⁻¹ b for the factor of :func:`block_factor`; b, x block-major (m, nb), distinct.

    Only the blocks k0 ≤ k < k1 are computed (all of them: k0 = 0, k1 = nb), x being zero
    outside: exact when b vanishes outside and x is negligible there.
    """
    dense, fwd, bwd, rows, cols = factor
    x[:, k0:k1] = 0.0
    _apply(dense, b, x, k0, k1)
    _sweep(fwd, rows, x, k0 + 1, k1, 1)
    _sweep(bwd, cols, x, k1 - 2, k0 - 1, -1)


#: Blocks either side of a unit load's own in the first try of :func:`_unit_column`.
UNIT_HALF_WIDTH = 16
#: Relative size under which a column of A⁻¹ counts as vanished (below its rounding).
UNIT_TAIL = 1e-18


def _unit_column(factor, dof, unit, col, m, nb):
    """Column ``dof`` of A⁻¹ into ``col`` (block-major, zero outside the returned window).

    A⁻¹'s columns decay fast along the track (the inertia term 4M/dt² dominates A), so the
    solve runs over a window of blocks around the load, widened until the column has fallen
    below :data:`UNIT_TAIL` of its peak at both ends of the window: what is left out is below
    the column's own rounding.

    Returns
    -------
    numpy.ndarray of int
        The window (first block, last block + 1).
    """
    kj = dof % nb
    unit[dof] = 1.0
    u2, c2 = unit.reshape((m, nb)), col.reshape((m, nb))
    half = UNIT_HALF_WIDTH
    while True:
        k0, k1 = max(kj - half, 0), min(kj + half + 1, nb)
        c2[:, :] = 0.0
        _block_solve(factor, u2, c2, k0, k1)
        peak = np.abs(c2[:, k0:k1]).max()
        ends = 0.0
        if k0 > 0:
            ends = max(ends, np.abs(c2[:, k0]).max())
        if k1 < nb:
            ends = max(ends, np.abs(c2[:, k1 - 1]).max())
        if ends <= UNIT_TAIL * peak or (k0 == 0 and k1 == nb):
            break
        half *= 2
    unit[dof] = 0.0
    out = np.empty(2, dtype=np.int64)
    out[0], out[1] = k0, k1
    return out


def _steps(i0, i1, state, past_dofs, past_n, past_f, cols, col_dofs, win, stiff, damp, factor,
           veh, rail_w, rail_t, le, last_element, x, r, u_s, iw, static_dofs, static_load, c_h,
           rec, hist, w_wheel, force, frame_every, frame_dofs, frames, counters, fstate):
    """Steps i0 to i1 − 1 of the run (see the module docstring); every array is updated in place.

    Vectors hold the track block-major and padded to whole blocks (see
    :meth:`BlockTridiagonal.index`, which every dof index here already went through), then the
    vehicle (z_c, z_b, z_w); ``stiff`` and ``damp`` are −4K and −(4/dt) C as
    :func:`_apply` takes them, ``factor`` is A's from :func:`block_factor`, ``veh`` =
    (−4K_v, −(4/dt) C_v, A_v⁻¹) of the vehicle.
    ``state[(i − 1) % 2]`` holds Δu_{i−1} and ``state[i % 2]`` Δu_{i−2}, overwritten by Δu_i.
    ``past_*`` hold the contact (dofs, shape functions, force) at the two previous steps, row 1
    the latest. ``cols[k]`` is column ``col_dofs[k]`` of A⁻¹ for the current element's four
    dofs, zero outside the blocks ``win[k, 0]`` to ``win[k, 1]``. ``counters`` = (current
    element, most Newton iterations, steps without contact, frames stored); ``fstate[0]`` is
    the last penetration, Newton's first guess.
    """
    nb = factor[1].shape[0]
    m = (len(u_s) - 3) // nb
    kv, cv, av_inv = veh
    n = state.shape[1]
    ntp = n - 3  # the padded track
    work = np.empty(n)
    sol = np.empty(n)
    dw = np.empty(n)
    unit = np.zeros(ntp)
    dofs = np.empty(4, dtype=np.int64)
    h_e = np.empty((4, 4))
    w_lo = min(win[0, 0], win[1, 0], win[2, 0], win[3, 0])
    w_hi = max(win[0, 1], win[1, 1], win[2, 1], win[3, 1])
    e_cur = counters[0]
    if e_cur >= 0:
        dofs[:] = col_dofs
        for a in range(4):
            for b in range(4):
                h_e[a, b] = cols[b, dofs[a]]
    for i in range(i0, i1):
        e = min(max(int(x[i] // le), 0), last_element)
        if e != e_cur:
            if e_cur >= 0 and e == e_cur + 1:  # the shared node's two columns are kept
                cols[0, :] = cols[2]
                cols[1, :] = cols[3]
                win[0, :] = win[2]
                win[1, :] = win[3]
                k0 = 2
            else:
                k0 = 0
            col_dofs[0], col_dofs[1] = rail_w[e], rail_t[e]
            col_dofs[2], col_dofs[3] = rail_w[e + 1], rail_t[e + 1]
            for k in range(k0, 4):
                win[k] = _unit_column(factor, col_dofs[k], unit, cols[k], m, nb)
            w_lo = min(win[0, 0], win[1, 0], win[2, 0], win[3, 0])
            w_hi = max(win[0, 1], win[1, 1], win[2, 1], win[3, 1])
            dofs[:] = col_dofs
            for a in range(4):
                for b in range(4):
                    h_e[a, b] = cols[b, dofs[a]]
            e_cur = e
        nvec = _hermite((x[i] - e * le) / le, le)
        now = state[(i - 1) % 2]
        old = state[i % 2]
        # right-hand side −4K Δu − (4/dt) C (Δu − Δu₋) + F (K, C scaled in the arrays)
        for j in range(n):
            work[j] = 0.0
            dw[j] = now[j] - old[j]
        _apply(stiff, now[:ntp].reshape((m, nb)), work[:ntp].reshape((m, nb)), 0, nb)
        _apply(damp, dw[:ntp].reshape((m, nb)), work[:ntp].reshape((m, nb)), 0, nb)
        for a in range(3):
            for b in range(3):
                work[ntp + a] += kv[a, b] * now[ntp + b] + cv[a, b] * dw[ntp + b]
        for k in range(4):
            work[static_dofs[k]] -= 4.0 * static_load[k]
            work[past_dofs[1, k]] += 2.0 * past_f[1] * past_n[1, k]
            work[past_dofs[0, k]] += past_f[0] * past_n[0, k]
        work[iw] += 4.0 * static_load[4] - 2.0 * past_f[1] - past_f[0]
        _block_solve(factor, work[:ntp].reshape((m, nb)), sol[:ntp].reshape((m, nb)), 0, nb)
        for a in range(3):
            s = 0.0
            for b in range(3):
                s += av_inv[a, b] * work[ntp + b]
            sol[ntp + a] = s
        # Δu* = 2Δu − Δu₋ + sol at the contact; the free penetration and the flexibility
        d_star = u_s[iw] + 2.0 * now[iw] - old[iw] + sol[iw] + r[i]
        h = av_inv[2, 2]
        for a in range(4):
            da = dofs[a]
            d_star -= nvec[a] * (u_s[da] + 2.0 * now[da] - old[da] + sol[da])
            for b in range(4):
                h += nvec[a] * h_e[a, b] * nvec[b]
        fstate[0], f, it = _contact(c_h, d_star, h, fstate[0])
        counters[1] = max(counters[1], it)
        if not f > 0.0:
            counters[2] += 1
            f = 0.0
        # Δu_i = Δu* − f (g_w − Σ N_k A⁻¹e_k), written over Δu_{i−2}
        for j in range(ntp):
            old[j] = 2.0 * now[j] - old[j] + sol[j]
        c0, c1, c2, c3 = f * nvec[0], f * nvec[1], f * nvec[2], f * nvec[3]
        for p in range(m):  # the columns vanish outside their window (see _unit_column)
            for j in range(p * nb + w_lo, p * nb + w_hi):
                old[j] += c0 * cols[0, j] + c1 * cols[1, j] + c2 * cols[2, j] + c3 * cols[3, j]
        for a in range(3):
            old[ntp + a] = 2.0 * now[ntp + a] - old[ntp + a] + sol[ntp + a] - f * av_inv[a, 2]
        past_dofs[0, :] = past_dofs[1]
        past_n[0, :] = past_n[1]
        past_f[0] = past_f[1]
        past_dofs[1, :] = dofs
        past_n[1, :] = nvec
        past_f[1] = f
        for k in range(len(rec)):
            hist[i, k] = old[rec[k]]
        w = 0.0
        for a in range(4):
            w += nvec[a] * (u_s[dofs[a]] + old[dofs[a]])
        w_wheel[i] = w
        force[i] = f
        if frame_every > 0 and i % frame_every == 0:
            slot = counters[3]
            for k in range(len(frame_dofs)):
                frames[slot, k] = old[frame_dofs[k]]
            counters[3] = slot + 1
    counters[0] = e_cur


#: Steps per call of the compiled loop (between two calls of the progress callback).
CHUNK = 500


def _to_blocks(v: np.ndarray, blocks: BlockTridiagonal) -> np.ndarray:
    """A track-then-vehicle vector, its track part block-major and padded (see
    :meth:`BlockTridiagonal.index`)."""
    nt = blocks.nt
    out = np.zeros(blocks.nb * blocks.m + len(v) - nt)
    out[blocks.index(np.arange(nt))] = v[:nt]
    out[blocks.nb * blocks.m:] = v[nt:]
    return out


def prepare(a, k, c, nt: int, m: int, dt: float) -> tuple:
    """What :func:`march` needs of the matrices: A = K + 2C/dt + 4M/dt² eliminated by blocks,
    −4K and −(4/dt) C as products, the vehicle's own blocks.

    Parameters
    ----------
    a, k, c : scipy.sparse matrix
        A, K and C of the track (the first ``nt`` dofs, numbered along the track, ``m`` per
        sleeper bay) and the vehicle (the last three, coupled to the track only by contact).
    nt, m : int
        Degrees of freedom of the track and of one bay.
    dt : float
        Time step [s].

    Returns
    -------
    tuple
        (blocks, factor, stiffness, damping, vehicle): the :class:`BlockTridiagonal` of A, its
        :func:`block_factor`, −4K and −(4/dt) C as :func:`_apply` takes them, and
        (−4K_v, −(4/dt) C_v, A_v⁻¹) of the vehicle.

    Raises
    ------
    SolverError
        A is not positive definite.
    """
    a, k, c = (sp.csr_matrix(v) for v in (a, k, c))
    blocks = BlockTridiagonal(a[:nt, :nt], m)
    try:
        factor = block_factor(blocks)
    except np.linalg.LinAlgError as err:
        raise SolverError("the effective Newmark matrix is not positive definite: check masses, "
                          "stiffnesses and the passivity of the foundation damping") from err
    stiff = _matrix_pairs(BlockTridiagonal(-4.0 * k[:nt, :nt], m, pad=0.0))
    damp = _matrix_pairs(BlockTridiagonal((-4.0 / dt) * c[:nt, :nt], m, pad=0.0))
    veh = (-4.0 * k[nt:, nt:].toarray(), (-4.0 / dt) * c[nt:, nt:].toarray(),
           np.linalg.inv(a[nt:, nt:].toarray()))
    return blocks, factor, stiff, damp, veh


def march(run):
    """The compiled time stepping of a run set up by :func:`clmfit.track.simulate.simulate`.

    Parameters
    ----------
    run : clmfit.track.simulate._Marching

    Returns
    -------
    (hist, w_wheel, force, frames, max_it, lost, load_s)
        As :func:`clmfit.track.simulate._march_reference`, and the wall time of loading (or
        compiling) the kernels in this call [s].
    """
    t_load = time.perf_counter()
    jit()
    load_s = time.perf_counter() - t_load
    fe = run.fe
    nt = fe.n_dof
    n_steps = run.n_steps
    blocks, factor, stiff, damp, veh = run.solver
    m = blocks.m
    ntp = blocks.nb * m

    def dof(d):  # a global dof number into the block-major vector
        d = np.asarray(d, dtype=np.int64)
        return np.where(d >= nt, d - nt + ntp, blocks.index(np.minimum(d, nt - 1)))

    state = np.zeros((2, ntp + 3))
    state[1] = _to_blocks(run.du_back, blocks)  # step 1: Δu_0 in row 0, Δu_{-1} in row 1
    (d_back, n_back, f_back), (d_s, n_s, w_load) = run.past
    past_dofs = np.array([dof(d_back), dof(d_s)], dtype=np.int64)
    past_n = np.array([n_back, n_s])
    past_f = np.array([f_back, w_load], dtype=float)
    static_load = np.append(w_load * n_s, w_load)
    frame_steps = run.frame_times()
    frame_dofs = np.concatenate(run.frame_dofs).astype(np.int64)
    frames = np.zeros((len(frame_steps), len(frame_dofs)))
    hist = np.zeros((n_steps + 1, len(run.rec)))
    w_wheel = np.empty(n_steps + 1)
    force = np.empty(n_steps + 1)
    w_wheel[0] = fe.rail_deflection(run.u_s[:nt], run.x[0])
    force[0] = w_load
    counters = np.array([-1, 0, 0, 1 if len(frame_steps) else 0], dtype=np.int64)
    fstate = np.array([run.delta0])
    cols = np.zeros((4, ntp))
    col_dofs = np.zeros(4, dtype=np.int64)
    win = np.zeros((4, 2), dtype=np.int64)
    fixed = (stiff, damp, factor, veh, dof(fe.rail_w), dof(fe.rail_theta), fe.element_length,
             run.last_element, run.x, run.r, _to_blocks(run.u_s, blocks), ntp + 2, dof(d_s),
             static_load, run.c_h, dof(run.rec), hist, w_wheel, force, run.frame_every,
             dof(frame_dofs), frames, counters, fstate)
    t_load = time.perf_counter()
    _steps(1, 1, state, past_dofs, past_n, past_f, cols, col_dofs, win, *fixed)  # no step: loads
    load_s += time.perf_counter() - t_load
    for i0 in range(1, n_steps + 1, CHUNK):
        i1 = min(i0 + CHUNK, n_steps + 1)
        _steps(i0, i1, state, past_dofs, past_n, past_f, cols, col_dofs, win, *fixed)
        if run.progress is not None:
            run.progress(i1 - i0)
    du = np.zeros((len(frame_steps), run.n))
    du[:, frame_dofs] = frames
    return (hist, w_wheel, force, run.frames(du, frame_steps), int(counters[1]),
            int(counters[2]), load_s)

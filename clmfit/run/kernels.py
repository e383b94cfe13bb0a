"""The compiled kernels of the time stepping (numba): products, solves, steps.

Longer than 400 lines because numba's compiled kernels call each other through this module's
globals (:func:`jit` binds them here), so they live in one module.

The loops of :func:`clmfit.run.stepping.march`, written so that numba compiles them
(:func:`jit`) and so that they vectorise: :func:`_apply` (a block-banded product, see
:func:`clmfit.run.blocks._operator_pairs`), :func:`_sweep` and :func:`_block_solve` (a solve
with the factor of :func:`clmfit.run.blocks.block_factor`), :func:`_unit_column` (a column
of A⁻¹ over a window around the load) and :func:`_steps` (the Newmark steps with the Hertz
contact). Uncompiled they are plain Python on numpy arrays, with the same results.

:func:`jit` replaces each kernel in this module by its compiled version (numba's on-disk
cache makes this a fraction of a second after the first compilation); the kernels look each
other up here, so always call them through this module (``kernels._steps``), not through a
name imported before :func:`jit`.
"""

from __future__ import annotations

import functools
import os
import sys

import numpy as np

from clmfit.run.contact import solve_contact
from clmfit.run.fe import hermite

#: The kernels, compiled by :func:`jit`: name → whether products and sums may fuse (LLVM's
#: ``contract``, nothing else of fast-math; half the operations in the long loops).
_KERNELS = {"_hermite": False, "_contact": False, "_contacts": False, "_apply": True,
            "_apply_varying": True,
            "_sweep": True, "_band_sweeps": True, "_dense_blocks": True,
            "_block_solve": False, "_solve_kept": False,
            "_unit_column": False, "_move_column": False, "_clear_blocks": False,
            "_block_peak": False, "_steps": False}
#: Kernels inlined where they are called (no call boundary: the factor's many arrays are not
#: passed, and counted, once more per solve).
_INLINE = ("_block_solve", "_solve_kept")
#: The kernel :func:`clmfit.run.stepping.march` calls: the only one compiled with numba's
#: wrapper that takes Python objects (a third of a small kernel's compilation, and 1 s for the
#: step's arguments); none gets the C-callable one (``cfunc`` use, which nothing makes). Python
#: calls the others through :func:`python_kernel`.
ENTRY = "_steps"
_hermite = hermite
_contact = solve_contact
_compiled = False
#: Time of compiling the kernels into numba's empty cache in one process [s]: 9–10 s for a
#: CLM run on the two-core reference machine, idle (24 s of CPU before the solve's optional
#: parts were pruned, see :func:`_block_solve`; 37 s before the kernels were written for
#: compile time, see :func:`_steps`), more wall time while other work shares it
#: (``benchmarks/bench_first_run.py``, ``benchmarks/compile_table.py``). Once per source and
#: machine: every installation of the same sources then loads them from the user cache folder
#: (:mod:`clmfit.run.kernel_cache`; an empty ``NUMBA_CACHE_DIR`` compiles them again).
COMPILE_S = 10
#: The same with a helper process compiling part of the kernels on the second core
#: (:mod:`clmfit.run.compile_helper`) [s]: 6–7 s for a CLM run, idle.
COMPILE_PARALLEL_S = 7
#: Environment variable: ``0`` compiles the kernels in one process, without the helper of
#: :mod:`clmfit.run.compile_helper`.
HELPER_ENV = "CLMFIT_COMPILE_HELPER"


def jit(notice: bool = True) -> None:
    """Compile the kernels (or load them from numba's cache) and bind them in this module
    (numba is imported here, not with the module: the commands without a run do not pay for it).

    Parameters
    ----------
    notice : bool
        Whether to print the one-line notice on stderr when the kernels are not cached
        (False: :mod:`clmfit.run.compile_helper`'s helper process).
    """
    global _compiled
    if _compiled:
        return
    import numba

    from clmfit.run.kernel_cache import install

    install()  # the user cache folder every installation of these sources shares
    g = globals()
    for name, fma in _KERNELS.items():
        g[name] = numba.njit(cache=True, fastmath={"contract"} if fma else False,
                             inline="always" if name in _INLINE else "never",
                             no_cpython_wrapper=name != ENTRY, no_cfunc_wrapper=True)(g[name])
    _compiled = True
    if notice and not cached(g["_steps"]):
        print(f"clmfit: compiling the time-stepping kernels once, about {compile_seconds()} s "
              "(later runs load them from numba's cache)", file=sys.stderr, flush=True)


def compile_seconds() -> int:
    """The time the compile notice states [s]: :data:`COMPILE_PARALLEL_S` where a helper
    process may compile on a second core (:mod:`clmfit.run.compile_helper`), else
    :data:`COMPILE_S`.

    Returns
    -------
    int
        The time.
    """
    two = cores() >= 2 and os.environ.get(HELPER_ENV) != "0"
    return COMPILE_PARALLEL_S if two else COMPILE_S


def cores() -> int:
    """Processor cores this process may run on.

    Returns
    -------
    int
        The count (at least 1).
    """
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # (not on every system)
        return os.cpu_count() or 1


def python_kernel(name: str):
    """Kernel ``name`` of :data:`_KERNELS`, callable from Python: once :func:`jit` has run, a
    compiled copy (compiled when first called, not cached: numba's cache does not tell it from
    the kernel the step calls, which Python cannot call, see :data:`ENTRY`; the kernels it calls
    are the step's); before, the plain Python function.

    Parameters
    ----------
    name : str
        The kernel's name (``"_block_solve"``, ``"_contacts"``, …).

    Returns
    -------
    callable
        The kernel.
    """
    return _python_copy(name) if _compiled else globals()[name]


@functools.cache
def _python_copy(name):
    import numba

    fma = _KERNELS[name]
    return numba.njit(fastmath={"contract"} if fma else False)(globals()[name].py_func)


def cached(dispatcher) -> bool:
    """Whether numba's on-disk cache holds a compiled version of ``dispatcher`` for this
    machine and this source (False: its first call compiles it).

    Reads numba's cache index (not a public interface): any failure to read it counts as
    cached, so that a change in numba costs the notice, never a run.

    Parameters
    ----------
    dispatcher : numba.core.registry.CPUDispatcher
        A function compiled with ``numba.njit(cache=True)``.

    Returns
    -------
    bool
        Whether it is cached.
    """
    try:
        from numba.core.registry import cpu_target

        magic = cpu_target.target_context.codegen().magic_tuple()
        index = dispatcher._cache._cache_file._load_index()
        return any(key[1] == magic for key in index)
    except Exception:  # only the notice depends on it
        return True


def _apply(op, v, out, k0, k1):
    """out[i, k] += c(k) v[j, k + shift] for every pair of ``op`` (see
    :func:`clmfit.run.blocks._operator_pairs`)
    and the out blocks k0 ≤ k < k1.

    Vectors are block-major, shape (m, nb): entry p of every block in one contiguous row, so
    over the interior, where the coefficients do not change, each group of pairs is one loop
    along the track; so it is where they change but every source lies on the track.
    """
    (k_u, k_t, g_out, g_src, g_shift, g_coef), (vr, c_lo, c_hi), (blocks, e_coef, e_src) = op
    # (no min or max on integers in the kernels: each compiles a numba function of its own)
    a, b = k_u if k_u > k0 else k0, k_t if k_t < k1 else k1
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
    # (a call costs reference counts of its arrays: only where there are such blocks, i.e.
    # where vr[0] to vr[1] meets k0 to k1: the lesser end above the greater start)
    if vr[1] > vr[0] and vr[1] > k0 and k1 > vr[0] and k1 > k0:
        _apply_varying(g_out, g_src, g_shift, c_lo, vr[0], vr[1], v, out, k0, k1)
    if vr[3] > vr[2] and vr[3] > k0 and k1 > vr[2] and k1 > k0:
        _apply_varying(g_out, g_src, g_shift, c_hi, vr[2], vr[3], v, out, k0, k1)
    if len(blocks):  # the vectors flattened (two views: only where there are such blocks)
        vf, of, nb = v.reshape(v.size), out.reshape(out.size), v.shape[1]
        for b in range(len(blocks)):
            k = blocks[b]
            if k < k0 or k >= k1:
                continue
            for g in range(len(g_out)):  # a source outside the track has a zero coefficient
                of[g_out[g] * nb + k] += (e_coef[b, g, 0] * vf[e_src[b, g, 0]]
                                          + e_coef[b, g, 1] * vf[e_src[b, g, 1]]
                                          + e_coef[b, g, 2] * vf[e_src[b, g, 2]]
                                          + e_coef[b, g, 3] * vf[e_src[b, g, 3]])


def _apply_varying(g_out, g_src, g_shift, coef, lo, hi, v, out, k0, k1):
    """:func:`_apply` over the blocks lo ≤ k < hi (and k0 ≤ k < k1), each with its own
    coefficients ``coef[:, :, k − lo]`` (the interior's loop with a coefficient per block; the
    interior keeps its own copy, as a call per group would cost more than its blocks).
    """
    a, b = lo if lo > k0 else k0, hi if hi < k1 else k1
    if b <= a:
        return
    for g in range(len(g_out)):
        o = out[g_out[g], a:b]
        s0, s1, s2, s3 = g_shift[g, 0], g_shift[g, 1], g_shift[g, 2], g_shift[g, 3]
        w0 = v[g_src[g, 0], a + s0:b + s0]
        w1 = v[g_src[g, 1], a + s1:b + s1]
        w2 = v[g_src[g, 2], a + s2:b + s2]
        w3 = v[g_src[g, 3], a + s3:b + s3]
        c = coef[g]
        c0, c1, c2, c3 = c[0, a - lo:b - lo], c[1, a - lo:b - lo], c[2, a - lo:b - lo], \
            c[3, a - lo:b - lo]
        for k in range(b - a):
            o[k] += c0[k] * w0[k] + c1[k] * w1[k] + c2[k] * w2[k] + c3[k] * w3[k]


def _sweep(coef, rows, x, k0, k1, step):
    """x[:, k] −= coef[k] x[rows, k − step] for k from k0 to k1 (exclusive), in this order.

    The three coupled rows (the rail's node and the foundation, or the rail's node and a
    padding row) are carried in registers: this recurrence is the one sequential part of a
    solve, and the other rows' updates fill the time it waits. (A chain coupled to more
    neighbours takes :func:`_band_sweeps`.)
    """
    m = x.shape[0]
    r0, r1, r2 = rows[0], rows[1], rows[2]
    p0, p1, p2 = x[r0, k0 - step], x[r1, k0 - step], x[r2, k0 - step]
    for k in range(k0, k1, step):
        c = coef[k]
        for i in range(m):
            x[i, k] -= c[i, 0] * p0 + c[i, 1] * p1 + c[i, 2] * p2
        p0, p1, p2 = x[r0, k], x[r1, k], x[r2, k]


def _block_solve(factor, inv, eliminated, band, b, x, k0, k1):
    """x = A⁻¹ b for the factor of :func:`~clmfit.run.blocks.block_factor` (or
    :func:`~clmfit.run.band_blocks.band_factor`); b, x block-major (m, nb), distinct.

    Only the blocks k0 ≤ k < k1 are computed (all of them: k0 = 0, k1 = nb), x being zero
    outside: exact when b vanishes outside and x is negligible there. With condensed dofs q,
    b's other rows are overwritten by b_t − G b_q (unchanged where b_q = 0).

    ``inv``, ``eliminated`` and ``band`` are the factor's (None: products rather than dense
    blocks, no condensed dofs, a block-tridiagonal factor), passed on as arguments down from
    :func:`_steps`: numba prunes a branch on an argument that is None, so a track compiles
    only the solve it takes (a CLM track neither the dense blocks, nor the condensed dofs'
    products, nor the banded recurrences: 40 % of the compilation).
    """
    if eliminated is None:
        _solve_kept(factor, inv, band, b, x, k0, k1)
        return
    # condensed (see clmfit.run.condense.condense): b_t − G b_q first, in place (G maps the
    # rows q into the others, so b_q is still there for x_q below)
    _apply(eliminated.g_op, b, b, k0, k1)
    _solve_kept(factor, inv, band, b, x, k0, k1)
    # x_q = A_qq⁻¹ b_q − H x_t (the rows q, which the solve left at zero)
    _apply(eliminated.h_op, b, x, k0, k1)
    _apply(eliminated.gt_op, x, x, k0, k1)


def _solve_kept(factor, inv, band, b, x, k0, k1):
    """:func:`_block_solve` of the kept rows (all but the condensed ones, left at zero)."""
    _clear_blocks(x, k0, k1)
    if inv is None:
        _apply(factor.dense, b, x, k0, k1)
    else:
        _dense_blocks(inv, factor.keep, b, x, k0, k1)
    if band is None:
        # (a literal step: one variant of _sweep for each direction, as fast as hand-written)
        _sweep(factor.fwd, factor.rows, x, k0 + 1, k1, 1)
        _sweep(factor.bwd, factor.cols, x, k1 - 2, k0 - 1, -1)
    else:
        _band_sweeps(band, factor.keep, x, k0, k1)


def _band_sweeps(band, keep, x, k0, k1):
    """The two recurrences of a :func:`~clmfit.run.band_blocks.band_factor` solve, on x = S⁻¹ b
    (block-major, the blocks k0 ≤ k < k1, zero outside):
    forward x_k −= S_k⁻¹[:, P] t_k, t_k = Σ_d W_{k,k−d}[P, R] x_{k−d}[R],
    backward x_k −= S_k⁻¹[:, R] u_k, u_k = Σ_d W_{k+d,k}[P, R]ᵀ x_{k+d}[P]
    (see :func:`~clmfit.run.band_blocks._band_sweep_data` for the shapes).

    Only the rows the recurrences read (R forward, P backward) are updated as they run, with
    t and u held in registers: this is the sequential part of a solve. The other rows follow
    in one pass along the track for all blocks at once (it vectorises).
    """
    near, far, gp_r, sr_p = band.near, band.far, band.gp_r, band.sr_p
    m_r, n_p = band.m_r, band.n_p
    gpv, srv, prow, rcol, rest_f, rest_b = (band.gpv, band.srv, band.prow, band.rcol,
                                            band.rest_f, band.rest_b)
    t, u, fr = band.t, band.u, band.fr
    nd = far.shape[1] + 1 if near.shape[0] > 0 else 1
    f = fr[0]
    q0, q1, q2 = prow[0], prow[1], prow[2]
    r0, r1, r2, r3, r4 = rcol[0], rcol[1], rcol[2], rcol[3], rcol[4]
    for k in range(k0, k1):
        t0 = t1 = t2 = tf = 0.0
        if k > k0:
            c = near[k]
            j = k - 1
            x0, x1, x2, x3, x4 = x[r0, j], x[r1, j], x[r2, j], x[r3, j], x[r4, j]
            # the chain: foundation to foundation
            for d in range(nd if nd < k - k0 else k - k0, 1, -1):
                e = far[k, d - 2]
                tf += e[0] * x[q0, k - d] + e[1] * x[q1, k - d] + e[2] * x[q2, k - d]
            # x_k[R] −= (S⁻¹[R, P] W) x_{k−1}[R] + S⁻¹[R, f] t_f: one product on the path
            # from block to block (t itself is only for the other rows), summed as a tree
            # (the parentheses: the chain's latency is the sweep's cost)
            mk, g = m_r[k], gp_r[k]
            x[r0, k] -= ((mk[0, 0] * x0 + mk[0, 1] * x1) + (mk[0, 2] * x2 + mk[0, 3] * x3)
                         + (mk[0, 4] * x4 + g[0, f] * tf))
            x[r1, k] -= ((mk[1, 0] * x0 + mk[1, 1] * x1) + (mk[1, 2] * x2 + mk[1, 3] * x3)
                         + (mk[1, 4] * x4 + g[1, f] * tf))
            x[r2, k] -= ((mk[2, 0] * x0 + mk[2, 1] * x1) + (mk[2, 2] * x2 + mk[2, 3] * x3)
                         + (mk[2, 4] * x4 + g[2, f] * tf))
            x[r3, k] -= ((mk[3, 0] * x0 + mk[3, 1] * x1) + (mk[3, 2] * x2 + mk[3, 3] * x3)
                         + (mk[3, 4] * x4 + g[3, f] * tf))
            x[r4, k] -= ((mk[4, 0] * x0 + mk[4, 1] * x1) + (mk[4, 2] * x2 + mk[4, 3] * x3)
                         + (mk[4, 4] * x4 + g[4, f] * tf))
            t0 = c[0, 0] * x0 + c[0, 1] * x1 + c[0, 2] * x2 + c[0, 3] * x3 + c[0, 4] * x4
            t1 = c[1, 0] * x0 + c[1, 1] * x1 + c[1, 2] * x2 + c[1, 3] * x3 + c[1, 4] * x4
            t2 = c[2, 0] * x0 + c[2, 1] * x1 + c[2, 2] * x2 + c[2, 3] * x3 + c[2, 4] * x4
            if f == 0:
                t0 += tf
            elif f == 1:
                t1 += tf
            else:
                t2 += tf
        t[0, k], t[1, k], t[2, k] = t0, t1, t2
    for k in range(k1 - 1, k0 - 1, -1):
        u0 = u1 = u2 = u3 = u4 = 0.0
        if k < k1 - 1:
            c = near[k + 1]
            j = k + 1
            p0, p1, p2 = x[q0, j], x[q1, j], x[q2, j]
            uf0 = uf1 = uf2 = 0.0
            for d in range(nd if nd < k1 - 1 - k else k1 - 1 - k, 1, -1):
                e = far[k + d, d - 2]
                pf = x[prow[f], k + d]
                uf0 += e[0] * pf
                uf1 += e[1] * pf
                uf2 += e[2] * pf
            # x_k[P] −= (S⁻¹[P, R] Wᵀ) x_{k+1}[P] + S⁻¹[P, :3] u_f, as forward
            nk, g = n_p[k], sr_p[k]
            x[q0, k] -= ((nk[0, 0] * p0 + nk[0, 1] * p1)
                         + (nk[0, 2] * p2 + (g[0, 0] * uf0 + g[0, 1] * uf1 + g[0, 2] * uf2)))
            x[q1, k] -= ((nk[1, 0] * p0 + nk[1, 1] * p1)
                         + (nk[1, 2] * p2 + (g[1, 0] * uf0 + g[1, 1] * uf1 + g[1, 2] * uf2)))
            x[q2, k] -= ((nk[2, 0] * p0 + nk[2, 1] * p1)
                         + (nk[2, 2] * p2 + (g[2, 0] * uf0 + g[2, 1] * uf1 + g[2, 2] * uf2)))
            u0 = c[0, 0] * p0 + c[1, 0] * p1 + c[2, 0] * p2 + uf0
            u1 = c[0, 1] * p0 + c[1, 1] * p1 + c[2, 1] * p2 + uf1
            u2 = c[0, 2] * p0 + c[1, 2] * p1 + c[2, 2] * p2 + uf2
            u3 = c[0, 3] * p0 + c[1, 3] * p1 + c[2, 3] * p2
            u4 = c[0, 4] * p0 + c[1, 4] * p1 + c[2, 4] * p2
        u[0, k], u[1, k], u[2, k], u[3, k], u[4, k] = u0, u1, u2, u3, u4
    # the other rows: x[rest_f] −= S⁻¹[rest_f, P] t, x[rest_b] −= S⁻¹[rest_b, R] u
    for i in range(len(rest_f)):
        o = x[rest_f[i]]
        a0, a1, a2 = gpv[0, i], gpv[1, i], gpv[2, i]
        for k in range(k0, k1):
            o[k] -= a0[k] * t[0, k] + a1[k] * t[1, k] + a2[k] * t[2, k]
    for i in range(len(rest_b)):
        o = x[rest_b[i]]
        b0, b1, b2, b3, b4 = srv[0, i], srv[1, i], srv[2, i], srv[3, i], srv[4, i]
        for k in range(k0, k1):
            o[k] -= (b0[k] * u[0, k] + b1[k] * u[1, k] + b2[k] * u[2, k] + b3[k] * u[3, k]
                     + b4[k] * u[4, k])


def _dense_blocks(inv, keep, b, x, k0, k1):
    """x[keep, k] += inv[k] b[keep, k] for the blocks k0 ≤ k < k1 (block-major b, x); inv[k]
    is symmetric, so its row j times b[keep[j], k] summed over j (contiguous, vectorises).
    """
    m = len(keep)
    acc = np.empty(m)
    for k in range(k0, k1):
        for i in range(m):
            acc[i] = 0.0
        s = inv[k]
        for j in range(m):
            c = b[keep[j], k]
            row = s[j]
            for i in range(m):
                acc[i] += row[i] * c
        for i in range(m):
            x[keep[i], k] += acc[i]


#: Blocks either side of a unit load's own in the first try of :func:`_unit_column`.
UNIT_HALF_WIDTH = 16
#: Blocks added to the last column's half-width for the first try, and at least to each
#: widening of :func:`_unit_column`.
UNIT_MARGIN = 4
#: Relative size under which a column of A⁻¹ counts as vanished (below its rounding).
UNIT_TAIL = 1e-18


def _unit_column(factor, inv, eliminated, band, dof, unit, col, m, nb, old):
    """Column ``dof`` of A⁻¹ into ``col`` (block-major, zero outside the returned window).

    A⁻¹'s columns decay fast along the track (the inertia term 4M/dt² dominates A), so the
    solve runs over a window of blocks around the load (first as wide as ``old`` and
    :data:`UNIT_MARGIN` blocks more, at least :data:`UNIT_HALF_WIDTH` blocks either side),
    widened by half until the column has fallen below :data:`UNIT_TAIL` of its peak at both ends
    of the window: what is left out is below the column's own rounding. The window returned is
    then trimmed to the blocks where the column is above that (the products over it, every
    step, cost in proportion). ``old`` is the window ``col`` held before (zero elsewhere): only
    it is cleared, so the cost does not grow with the track's length. ``inv``,
    ``eliminated`` and ``band`` are the factor's (see :func:`_block_solve`).

    Returns
    -------
    numpy.ndarray of int
        The window (first block, last block + 1).
    """
    kj = dof % nb
    u2, c2 = unit.reshape((m, nb)), col.reshape((m, nb))
    _clear_blocks(c2, old[0], old[1])
    # the last column's width, a good guess (it was trimmed: a few blocks more)
    half = (old[1] - old[0]) // 2 + UNIT_MARGIN
    if half < UNIT_HALF_WIDTH:
        half = UNIT_HALF_WIDTH
    while True:
        k0, k1 = kj - half if kj > half else 0, kj + half + 1 if kj + half + 1 < nb else nb
        unit[dof] = 1.0
        _block_solve(factor, inv, eliminated, band, u2, c2, k0, k1)  # clears the window it writes
        _clear_blocks(u2, k0, k1)  # the condensed solve wrote b_t − G b_q over it
        peak = _block_peak(c2, k0, k1)
        ends = 0.0
        if k0 > 0:
            ends = max(ends, _block_peak(c2, k0, k0 + 1))
        if k1 < nb:
            ends = max(ends, _block_peak(c2, k1 - 1, k1))
        if ends <= UNIT_TAIL * peak or (k0 == 0 and k1 == nb):
            break
        half += half // 2 if half // 2 > UNIT_MARGIN else UNIT_MARGIN
    tail = UNIT_TAIL * peak
    a, b = k0, k1
    while a < kj and _block_peak(c2, a, a + 1) <= tail:
        a += 1
    while b > kj + 1 and _block_peak(c2, b - 1, b) <= tail:
        b -= 1
    _clear_blocks(c2, k0, a)
    _clear_blocks(c2, b, k1)
    out = np.empty(2, dtype=np.int64)
    out[0], out[1] = a, b
    return out


def _move_column(src, dst, src_win, dst_win, m, nb):
    """``dst`` = ``src`` for block-major columns that vanish outside their windows."""
    for p in range(m):
        o = p * nb
        for k in range(o + dst_win[0], o + dst_win[1]):
            dst[k] = 0.0
        for k in range(o + src_win[0], o + src_win[1]):
            dst[k] = src[k]


def _clear_blocks(x, k0, k1):
    """x[:, k0:k1] = 0 for a block-major x (a loop: see :func:`_steps` on slice assignment)."""
    for i in range(x.shape[0]):
        for k in range(k0, k1):
            x[i, k] = 0.0


def _block_peak(x, k0, k1):
    """max |x[:, k0:k1]| for a block-major x (0 for no block)."""
    peak = 0.0
    for i in range(x.shape[0]):
        for k in range(k0, k1):
            peak = max(peak, abs(x[i, k]))
    return peak


def _steps(i0, i1, mv, ops, path, out, inv, eliminated, band):
    """Steps i0 to i1 − 1 of the run (see the module docstring); ``mv``
    (:class:`~clmfit.run.kernel_data.Moving`) and ``out``
    (:class:`~clmfit.run.kernel_data.Records`) are updated in place, ``ops``
    (:class:`~clmfit.run.kernel_data.Operators`) and ``path``
    (:class:`~clmfit.run.kernel_data.Path`) are what the run does not change;
    ``inv``, ``eliminated`` and ``band`` are the factor's, passed as arguments (see
    :func:`_block_solve`; ``ops.factor`` need not hold them).

    Vectors hold the track block-major and padded to whole blocks (see
    :meth:`clmfit.run.blocks.BlockTridiagonal.index`, which every dof index here already went
    through), then the vehicles' groups of coupled dofs (z_c, z_b, z_w of each independent
    half-bogie, or the bodies, bogies and wheelsets of a vehicle or an articulated set). One
    loop, not helpers: numba counts a reference to every array of a named tuple each time an
    inlined helper takes it (the factor's are about 70) and flattens it into scalar arguments
    for a helper it calls, which cost 10–40 % of a step (measured, 100 sleepers).

    Written for numba's compile time too (it is what a first run waits for): arrays are copied
    by loops, not by slice assignment (numba compiles a formatted shape-mismatch error for
    each, seconds), and no literal integer is passed to a kernel (numba compiles a variant of
    the kernel, and of every kernel it calls, for each literal: ``k_first``), but for the
    sweeps' step (a runtime step slows the recurrence; :func:`_sweep` is small).
    """
    # every field taken out once (each taking counts a reference to every array it holds)
    state, past_dofs, past_n, past_f = mv.du, mv.past_dofs, mv.past_n, mv.past_f
    cols, col_dofs, win, e_cur, delta = mv.cols, mv.col_dofs, mv.win, mv.e_cur, mv.delta
    stiff, damp, factor = ops.stiff, ops.damp, ops.factor
    veh = (ops.kv, ops.cv, ops.av_inv)
    g_start, g_size, a_group, a_local = ops.g_start, ops.g_size, ops.a_group, ops.a_local
    rail_w, rail_t, le, phi, last_element = (path.rail_w, path.rail_t, path.le, path.phi,
                                             path.last_element)
    x, offsets, r, u_s, iw, f_const, c_h = (path.x, path.offsets, path.r, path.u_s, path.iw,
                                            path.f_const, path.c_h)
    rec, hist, w_wheel, force = out.rec, out.hist, out.w_wheel, out.force
    soil_top, soil_below, elong = out.soil_top, out.soil_below, out.elong
    frame_every, frame_dofs, frames, counters = (out.frame_every, out.frame_dofs, out.frames,
                                                 out.counters)
    nb = factor.fwd.shape[0]
    na = len(offsets)
    kv, cv, av_inv = veh
    n = state.shape[1]
    ng = len(g_size)
    ntp = n - (g_start[ng - 1] + g_size[ng - 1])  # the padded track
    m = ntp // nb
    k_first = np.int64(0)  # not a literal 0 (see the docstring)
    # (np.empty of one shape a kind, zeros by a loop: each np.zeros, min, max or int() of
    # another type compiles a numba function of its own, 0.02-0.14 s)
    work = np.empty(n)
    sol = np.empty(n)
    dw = np.empty(n)
    unit = np.empty(ntp)
    for j in range(ntp):
        unit[j] = 0.0
    h = np.empty((na, na))  # (every entry written before the contacts read it)
    d_star = np.empty(na)
    f = np.empty(na)
    nvec = np.empty((na, 4))
    w_lo = np.empty(na, dtype=np.int64)
    w_hi = np.empty(na, dtype=np.int64)
    for i in range(i0, i1):
        for a in range(na):
            xa = x[i] - offsets[a]
            e = np.int64(xa // le)
            if e < 0:
                e = 0
            if e > last_element:
                e = last_element
            if e != e_cur[a]:
                if e_cur[a] >= 0 and e == e_cur[a] + 1:  # the shared node's columns are kept
                    for k in range(2):
                        _move_column(cols[a, k + 2], cols[a, k], win[a, k + 2], win[a, k], m, nb)
                        win[a, k, 0], win[a, k, 1] = win[a, k + 2, 0], win[a, k + 2, 1]
                    k0 = 2
                else:
                    k0 = 0
                col_dofs[a, 0], col_dofs[a, 1] = rail_w[e], rail_t[e]
                col_dofs[a, 2], col_dofs[a, 3] = rail_w[e + 1], rail_t[e + 1]
                for k in range(k0, 4):
                    span = _unit_column(factor, inv, eliminated, band, col_dofs[a, k],
                                        unit, cols[a, k], m, nb, win[a, k])
                    win[a, k, 0], win[a, k, 1] = span[0], span[1]
                e_cur[a] = e
            lo, hi = win[a, 0, 0], win[a, 0, 1]  # the blocks of a's four columns
            for k in range(1, 4):
                if win[a, k, 0] < lo:
                    lo = win[a, k, 0]
                if win[a, k, 1] > hi:
                    hi = win[a, k, 1]
            w_lo[a], w_hi[a] = lo, hi
            shape = _hermite((xa - e * le) / le, le, phi)
            for k in range(4):
                nvec[a, k] = shape[k]
        now = state[(i - 1) % 2]
        old = state[i % 2]
        # right-hand side −4K Δu − (4/dt) C (Δu − Δu₋) + F (K, C scaled in the arrays)
        for j in range(n):
            work[j] = f_const[j]
            dw[j] = now[j] - old[j]
        _apply(stiff, now[:ntp].reshape((m, nb)), work[:ntp].reshape((m, nb)), k_first, nb)
        _apply(damp, dw[:ntp].reshape((m, nb)), work[:ntp].reshape((m, nb)), k_first, nb)
        for g in range(ng):
            v0 = ntp + g_start[g]
            for p in range(g_size[g]):
                for q in range(g_size[g]):
                    work[v0 + p] += kv[g, p, q] * now[v0 + q] + cv[g, p, q] * dw[v0 + q]
        for a in range(na):
            for k in range(4):
                work[past_dofs[1, a, k]] += 2.0 * past_f[1, a] * past_n[1, a, k]
                work[past_dofs[0, a, k]] += past_f[0, a] * past_n[0, a, k]
            work[iw[a]] -= 2.0 * past_f[1, a] + past_f[0, a]
        _block_solve(factor, inv, eliminated, band, work[:ntp].reshape((m, nb)),
                     sol[:ntp].reshape((m, nb)), k_first, nb)
        for g in range(ng):
            v0 = ntp + g_start[g]
            for p in range(g_size[g]):
                s = 0.0
                for q in range(g_size[g]):
                    s += av_inv[g, p, q] * work[v0 + q]
                sol[v0 + p] = s
        # Δu* = 2Δu − Δu₋ + sol at the contacts; the free penetrations and the flexibilities
        for a in range(na):
            ia = iw[a]
            d = u_s[ia] + 2.0 * now[ia] - old[ia] + sol[ia] + r[i, a]
            for k in range(4):
                dk = col_dofs[a, k]
                d -= nvec[a, k] * (u_s[dk] + 2.0 * now[dk] - old[dk] + sol[dk])
            d_star[a] = d
            blk = col_dofs[a, 0] % nb  # a's element spans blocks blk and blk + 1
            for b in range(na):  # N_a · A⁻¹[dofs_a, dofs_b] · N_b (zero beyond b's window)
                acc = 0.0
                if b == a or not (blk + 1 < w_lo[b] or blk >= w_hi[b]):
                    for k in range(4):
                        dk = col_dofs[a, k]
                        for q in range(4):
                            acc += nvec[a, k] * cols[b, q, dk] * nvec[b, q]
                if a_group[b] == a_group[a]:  # the wheelsets of one vehicle group couple
                    acc += av_inv[a_group[a], a_local[a], a_local[b]]
                h[a, b] = acc
        for a in range(na):
            f[a] = past_f[1, a]
        most = _contacts(c_h, d_star, h, delta, f)
        if most > counters[0]:
            counters[0] = most
        lost = False
        for a in range(na):
            if not f[a] > 0.0:
                lost = True
                f[a] = 0.0
        if lost:
            counters[1] += 1
        # Δu_i = Δu* − Σ_a f_a (g_w,a − Σ_k N_ak A⁻¹e_ak), written over Δu_{i−2}
        for j in range(ntp):
            old[j] = 2.0 * now[j] - old[j] + sol[j]
        for a in range(na):
            c0, c1, c2, c3 = (f[a] * nvec[a, 0], f[a] * nvec[a, 1], f[a] * nvec[a, 2],
                              f[a] * nvec[a, 3])
            ca = cols[a]
            for p in range(m):  # the columns vanish outside their window (see _unit_column)
                for j in range(p * nb + w_lo[a], p * nb + w_hi[a]):
                    old[j] += c0 * ca[0, j] + c1 * ca[1, j] + c2 * ca[2, j] + c3 * ca[3, j]
        for j in range(ntp, n):
            old[j] = 2.0 * now[j] - old[j] + sol[j]
        for a in range(na):
            g, wa = a_group[a], a_local[a]
            v0 = ntp + g_start[g]
            for p in range(g_size[g]):
                old[v0 + p] -= f[a] * av_inv[g, p, wa]
        for a in range(na):
            for k in range(4):
                past_dofs[0, a, k], past_n[0, a, k] = past_dofs[1, a, k], past_n[1, a, k]
                past_dofs[1, a, k], past_n[1, a, k] = col_dofs[a, k], nvec[a, k]
            past_f[0, a], past_f[1, a] = past_f[1, a], f[a]
        for k in range(len(rec)):
            hist[i, k] = old[rec[k]]
        w = 0.0
        for k in range(4):
            w += nvec[0, k] * (u_s[col_dofs[0, k]] + old[col_dofs[0, k]])
        w_wheel[i] = w
        for a in range(na):
            force[i, a] = f[a]
        row = i % elong.shape[0]  # (a ring of the last steps for a compact record)
        for k in range(len(soil_top)):
            below = soil_below[k]
            elong[row, k] = old[soil_top[k]] - (old[below] if below >= 0 else 0.0)
        if frame_every > 0 and i % frame_every == 0:
            slot = counters[2]
            for k in range(len(frame_dofs)):
                frames[slot, k] = old[frame_dofs[k]]
            counters[2] = slot + 1


#: Relative change of the contact forces under which the coupled contacts count as solved.
CONTACT_RTOL = 1e-12
#: Most sweeps over the wheels in one step.
MAX_SWEEPS = 50


def _contacts(c_h, d_star, h, delta, f):
    """The contact forces of several wheels that feel each other through the track.

    Solves δ_a = δ*_a − Σ_b h_ab F(δ_b), F = C_H δ^{3/2} (0 for δ ≤ 0), by sweeps over the
    wheels, each a scalar :func:`~clmfit.run.contact.solve_contact` with the other wheels'
    latest forces (nonlinear Gauss–Seidel: h is symmetric positive definite, so the sweeps
    descend a strictly convex function and converge; one sweep is exact for one wheel, and
    the couplings through the track's A⁻¹, which decays within metres, are small).

    Parameters
    ----------
    c_h : float
        Hertz constant [N/m^1.5].
    d_star : numpy.ndarray, shape (na,)
        Free penetrations [m].
    h : numpy.ndarray, shape (na, na)
        Flexibilities [m/N].
    delta : numpy.ndarray, shape (na,)
        First guesses of δ [m]; overwritten with the solution.
    f : numpy.ndarray, shape (na,)
        The forces [N]: first guesses in, the solution out.

    Returns
    -------
    int
        Most Newton iterations of one scalar solve.
    """
    na = len(d_star)
    most = 0
    for _ in range(MAX_SWEEPS):
        change = 0.0
        peak = 1.0
        for a in range(na):
            d_eff = d_star[a]
            for b in range(na):
                if b != a:
                    d_eff -= h[a, b] * f[b]
            delta[a], fa, it = _contact(c_h, d_eff, h[a, a], delta[a])
            if it > most:
                most = it
            change = max(change, abs(fa - f[a]))
            f[a] = fa
            peak = max(peak, fa)
        if na == 1 or change <= CONTACT_RTOL * peak:
            break
    return most

"""Compiled time stepping of :func:`clmfit.run.integrate.integrate` (numba, when installed).

The same implicit Newmark scheme as the reference loop in :mod:`clmfit.run.integrate`, with the
same contact treatment, written as one compiled loop, so that no Python runs per step, and
reformulated so that a step is a few passes along the track that vectorise:

- the three-level recurrence A Δu₊ = B Δu + D Δu₋ + F is stepped as
  Δu₊ = 2Δu − Δu₋ + A⁻¹(−4K Δu − (4/dt) C (Δu − Δu₋) + F), using B = 2A − 4K − 4C/dt and
  D = −A + 4C/dt: one product with K and one with the much sparser C instead of two products
  with the denser B and D;
- A (symmetric positive definite) is block tridiagonal with one block per sleeper bay, and
  only three unknowns of a block couple to the next one. Its block LDLᵀ elimination
  (:func:`block_factor`) turns a solve into products with the inverted Schur complements for
  all blocks at once, plus two short recurrences on the coupled unknowns: a banded Cholesky
  back-substitution is instead one long chain of dependent scalar operations;
- on a ``clm-extended`` track (:mod:`clmfit.run.fe_extended`), whose matrices are not
  symmetric (the states form) or indefinite (the network form), the cells' internal dofs and
  the rail's nodes between sleepers, which join only their own bay's dofs in small groups, are
  first condensed out of A (:func:`~clmfit.run.condense.condense`). What is left is
  symmetric, four dofs per bay (the rail's sleeper node, the sleeper, the foundation), and
  couples bays up to K apart: the blocks stay one bay and are eliminated as a banded matrix
  (:func:`~clmfit.run.band_blocks.band_factor`), whose recurrences run on the rail's node and
  the foundation; each solve recovers the condensed dofs by two sparse products;
- vectors are stored block-major (entry p of every block contiguous), so every product is a
  loop along the track, and the interior blocks, identical to a few ulps, share one set of
  coefficients.

The results agree with the reference loop to round-off (``tests/test_simulate_fast.py``).
numba is imported, and the kernels compiled (or loaded from numba's on-disk cache), only when
a compiled run starts (:func:`jit`); without numba, :func:`available` is False and the
reference loop runs.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from clmfit.errors import SolverError
from clmfit.run import kernels
from clmfit.run.band_blocks import band_factor
from clmfit.run.blocks import (
    BlockLayout,
    BlockTridiagonal,
    block_factor,
    is_symmetric,
    sparse_pairs,
)
from clmfit.run.condense import condense
from clmfit.run.kernels import available, jit
from clmfit.run.newmark import CHECK_PARAMETERS, STEP_EQUATIONS

__all__ = ["CHUNK", "BlockTridiagonal", "available", "block_factor", "jit", "march", "prepare"]


#: Steps per call of the compiled loop (between two calls of the progress callback).
CHUNK = 500


def _to_blocks(v: np.ndarray, blocks: BlockTridiagonal) -> np.ndarray:
    """A track-then-vehicle vector, its track part block-major and padded (see
    :meth:`BlockTridiagonal.index`).
    """
    nt = blocks.nt
    out = np.zeros(blocks.nb * blocks.m + len(v) - nt)
    out[blocks.index(np.arange(nt))] = v[:nt]
    out[blocks.nb * blocks.m:] = v[nt:]
    return out


def _vehicle_block(mat, nt: int, v: int) -> np.ndarray:
    """The 3 × 3 block of axle ``v``'s vehicle (its dofs follow the track's ``nt``)."""
    i = nt + 3 * v
    return mat[i:i + 3, i:i + 3].toarray()


def _same_in_every_block(dofs, nt: int, m: int) -> bool:
    """Whether ``dofs`` are exactly the track dofs at some positions of every block of ``m``
    (what the condensed solve takes; otherwise nothing is condensed).
    """
    if dofs is None or not len(dofs):
        return False
    where = np.zeros(nt, dtype=bool)
    where[np.asarray(dofs, dtype=np.int64)] = True
    positions = np.zeros(m, dtype=bool)
    positions[np.arange(nt)[where] % m] = True
    return bool(np.array_equal(where, positions[np.arange(nt) % m]))


def prepare(a, k, c, nt: int, m: int, dt: float, definite: bool = True,
            eliminate=None, band: int = 1) -> tuple:
    """What :func:`march` needs of the matrices: A = K + 2C/dt + 4M/dt² eliminated by blocks,
    −4K and −(4/dt) C as products, the vehicle's own blocks.

    Parameters
    ----------
    a, k, c : scipy.sparse matrix
        A, K and C of the track (the first ``nt`` dofs, numbered along the track, ``m`` per
        sleeper bay) and the vehicles (three dofs per axle after the track's, coupled to the
        track only by contact).
    nt, m : int
        Degrees of freedom of the track and of one bay.
    dt : float
        Time step [s].
    definite : bool
        Whether A must be positive definite (False: symmetric indefinite is factorised too,
        see :func:`~clmfit.run.blocks.block_factor`). K, C and A need not be symmetric
        where ``eliminate`` leaves a symmetric A on the other dofs (the states form of a
        ``clm-extended`` track, :mod:`clmfit.run.fe_extended`).
    eliminate : numpy.ndarray of int, optional
        Track dofs eliminated from A before the block elimination and recovered after it in
        every solve (:func:`~clmfit.run.condense.condense`): the internal dofs of a
        ``clm-extended`` track, the same positions in every bay (if they are not the same in
        every block, nothing is condensed).
    band : int
        How many blocks apart the blocks of A couple: 1 (block tridiagonal,
        :func:`~clmfit.run.blocks.block_factor`), or K for the one-bay blocks of a chain
        coupled to K neighbours (:func:`~clmfit.run.band_blocks.band_factor`).

    Returns
    -------
    tuple
        (blocks, factor, stiffness, damping, vehicle): the :class:`BlockTridiagonal` of A (a
        :class:`~clmfit.run.blocks.BlockLayout` when ``band`` > 1), its factor, −4K and
        −(4/dt) C as :func:`clmfit.run.kernels._apply` takes them, and (−4K_v, −(4/dt) C_v,
        A_v⁻¹) of the vehicles, each of shape (axles, 3, 3).

    Raises
    ------
    SolverError
        A is not positive definite (``definite``), not invertible by blocks, or not symmetric
        on the dofs it keeps.
    """
    a, k, c = (sp.csr_matrix(v) for v in (a, k, c))
    a_t, keep, eliminated = a[:nt, :nt], None, None
    nb = BlockLayout(nt, m).nb
    try:
        condensed = _same_in_every_block(eliminate, nt, m)
        if condensed:
            a_t, *ops = condense(a_t, eliminate)
            keep = np.setdiff1d(np.arange(m), np.asarray(eliminate) % m)
            eliminated = (*(sparse_pairs(o, m, nb, band) for o in ops), np.ones(1))
        if not is_symmetric(a_t):
            raise SolverError(f"{STEP_EQUATIONS} are not symmetric once the foundation's "
                              "internal states are eliminated (they are for any chain of "
                              "moderate values): check the foundation's coefficients and "
                              "poles; values many orders of magnitude apart lose the symmetry "
                              "to round-off")
        if condensed:
            a_t = 0.5 * (a_t + a_t.T)  # symmetric to the last ulp
        if band > 1:
            blocks = BlockLayout(nt, m)
            factor = band_factor(a_t, m, band, definite, keep, eliminated)
        else:
            blocks = BlockTridiagonal(a_t, m)
            factor = block_factor(blocks, definite, keep, eliminated)
    except np.linalg.LinAlgError as err:
        what = "cannot be solved (not positive definite)" if definite else "cannot be solved"
        raise SolverError(f"{STEP_EQUATIONS} {what}: {CHECK_PARAMETERS}") from err
    stiff = sparse_pairs(-4.0 * k[:nt, :nt], m, nb, band)
    damp = sparse_pairs((-4.0 / dt) * c[:nt, :nt], m, nb, band)
    na = (a.shape[0] - nt) // 3
    veh = tuple(np.array([blk(v) for v in range(na)]) for blk in (
        lambda v: -4.0 * _vehicle_block(k, nt, v),
        lambda v: (-4.0 / dt) * _vehicle_block(c, nt, v),
        lambda v: np.linalg.inv(_vehicle_block(a, nt, v))))
    return blocks, factor, stiff, damp, veh


def march(run):
    """The compiled time stepping of a run set up by :func:`clmfit.run.integrate.integrate`.

    Parameters
    ----------
    run : clmfit.run.newmark._Marching

    Returns
    -------
    (hist, w_wheel, force, elong, frames, max_it, lost, load_s)
        As :func:`clmfit.run.newmark._march_reference`, and the wall time of loading (or
        compiling) the kernels in this call [s].
    """
    t_load = time.perf_counter()
    jit()
    load_s = time.perf_counter() - t_load
    fe = run.fe
    nt = fe.n_dof
    n_steps = run.n_steps
    na = run.n_axles
    blocks, factor, stiff, damp, veh = run.solver
    m = blocks.m
    ntp = blocks.nb * m

    def dof(d):  # a global dof number into the block-major vector (−1 stays −1)
        d = np.asarray(d, dtype=np.int64)
        inside = np.where(d >= nt, d - nt + ntp, blocks.index(np.clip(d, 0, nt - 1)))
        return np.where(d < 0, -1, inside)

    state = np.zeros((2, ntp + 3 * na))
    state[1] = _to_blocks(run.du_back, blocks)  # step 1: Δu_0 in row 0, Δu_{-1} in row 1
    past_dofs = np.array([dof(p[0]) for p in run.past], dtype=np.int64)
    past_n = np.array([p[1] for p in run.past])
    past_f = np.array([p[2] for p in run.past], dtype=float)
    frame_steps = run.frame_times()
    frame_dofs = np.concatenate(run.frame_dofs).astype(np.int64)
    frames = np.zeros((len(frame_steps), len(frame_dofs)))
    hist = np.zeros((n_steps + 1, len(run.rec)))
    w_wheel = np.empty(n_steps + 1)
    force = np.empty((n_steps + 1, na))
    top, below = fe.ballast_dofs(run.soil_sleepers)
    elong = np.zeros((n_steps + 1, len(top)))
    w_wheel[0] = fe.rail_deflection(run.u_s[:nt], run.x[0])
    force[0] = past_f[1]
    counters = np.array([0, 0, 1 if len(frame_steps) else 0], dtype=np.int64)
    delta = np.array(run.delta0, dtype=float)
    cols = np.zeros((na, 4, ntp))
    col_dofs = np.zeros((na, 4), dtype=np.int64)
    win = np.zeros((na, 4, 2), dtype=np.int64)
    e_cur = np.full(na, -1, dtype=np.int64)
    fixed = (stiff, damp, factor, veh, dof(fe.rail_w), dof(fe.rail_theta), fe.element_length,
             fe.phi, run.last_element, run.x, np.asarray(run.offsets, dtype=float),
             np.ascontiguousarray(run.r), _to_blocks(run.u_s, blocks), dof(run.iw),
             _to_blocks(run.f_const, blocks), run.c_h, dof(run.rec), hist, w_wheel, force,
             dof(top), dof(below), elong, run.frame_every, dof(frame_dofs), frames, counters,
             delta)
    t_load = time.perf_counter()
    # no step: loads the kernels
    kernels._steps(1, 1, state, past_dofs, past_n, past_f, cols, col_dofs, win, e_cur, *fixed)
    load_s += time.perf_counter() - t_load
    for i0 in range(1, n_steps + 1, CHUNK):
        i1 = min(i0 + CHUNK, n_steps + 1)
        kernels._steps(i0, i1, state, past_dofs, past_n, past_f, cols, col_dofs, win, e_cur,
                       *fixed)
        if run.progress is not None:
            run.progress(i1 - i0)
    du = np.zeros((len(frame_steps), run.n))
    du[:, frame_dofs] = frames
    return (hist, w_wheel, force, elong, run.frames(du, frame_steps), int(counters[0]),
            int(counters[1]), load_s)

"""Welded foundations: every foundation of the row rigid, all of them interacting.

Option ``--welded`` of a rigid row (:class:`clmfit.soil.FoundationRow` ``welded=True``): the
2n + 1 foundations are massless rigid bodies on the soil, each free to settle and to pitch
(rotate about the axis across the track; rolling is not excited, the row being symmetric
across it). Foundation 0 carries the unit force, the others no force and no moment, and every
foundation's contact pressure responds to the field of all the others (the default "free"
foundations see foundation 0's field only and scatter nothing). X_j is the settlement of
foundation j's centre.

The problem is solved on the coarsest sub-patch mesh (:mod:`clmfit.soil.sub_patches`): the
symmetry across the track keeps half of each footprint's forces, the symmetry of the row
(j → −j mirrored) the foundations j ≥ 0, so there are (n + 1)(M_x M_y / 2 + 2) unknowns per
frequency. What is added to the (extrapolated) free result is the difference welded − free on
that mesh, so its discretisation error is O(h) of that difference only.
"""

from __future__ import annotations

import functools

import numpy as np

from clmfit.errors import SolverError
from clmfit.soil.rect_static import pair_mean_inverse_distance


@functools.lru_cache(maxsize=8)
def welded_lattice(a: float, b: float, mx: int, my: int, spacing: float, n: int):
    """Offsets (d·s + i h_x, l h_y), d = −n…2n, |i| < mx, |l| < my: their distances [m] and
    the static means of 1/ρ [1/m] (cached), and the gathers building the system.

    Returns
    -------
    rho, static : numpy.ndarray, shape (3n + 1, 2mx − 1, 2my − 1)
    direct, mirror : numpy.ndarray of int, shape (n + 1, q, n + 1, q)
        Flat indices into those arrays of K(x_i − x_j + c_p − c_q) and K(x_i + x_j + c_p +
        c_q) for receiver (i, p) and source (j, q), q over the half footprint y > 0; the
        second array holds the y-mirrored source.
    cx : numpy.ndarray, shape (q,)
        The sub-patches' x relative to their foundation's centre [m].
    """
    hx, hy = a / mx, b / my
    d = np.arange(-n, 2 * n + 1)[:, None, None] * spacing
    X = d + np.arange(-(mx - 1), mx)[None, :, None] * hx
    Y = np.arange(-(my - 1), my)[None, None, :] * hy
    X, Y = np.broadcast_arrays(X, Y)
    rho, static = np.hypot(X, Y), pair_mean_inverse_distance(X, Y, hx, hy)
    qx, qy = (v.ravel() for v in np.meshgrid(np.arange(mx), np.arange(my // 2), indexing="ij"))
    j = np.arange(n + 1)
    shape = (2 * mx - 1, 2 * my - 1)

    def index(dd, ix, ly):
        return np.ravel_multi_index((dd + n, ix + mx - 1, ly + my - 1), (3 * n + 1, *shape))

    i_, p_, jj, q_ = np.meshgrid(j, np.arange(qx.size), j, np.arange(qx.size), indexing="ij")
    ix_direct = qx[p_] - qx[q_]
    ix_mirror = qx[p_] + qx[q_] + 1 - mx
    ly_minus = qy[p_] - qy[q_]
    ly_plus = qy[p_] + qy[q_] + 1
    direct = np.stack([index(i_ - jj, ix_direct, ly_minus), index(i_ - jj, ix_direct, ly_plus)])
    mirror = np.stack([index(i_ + jj, ix_mirror, ly_minus), index(i_ + jj, ix_mirror, ly_plus)])
    cx = (qx + 0.5) * hx - 0.5 * a
    out = (rho, static, direct, mirror, cx)
    for v in out:
        v.setflags(write=False)
    return out


def welded_correction(a, b, mx, my, spacing, n, c, table) -> np.ndarray:
    """X_j(welded) − X_j(free) on the mesh mx × my, j = 0…n, per frequency [m/N].

    Parameters
    ----------
    a, b : float
        Footprint sides [m].
    mx, my : int
        The mesh (even).
    spacing : float
        Pitch [m].
    n : int
        Foundations each side.
    c : numpy.ndarray, shape (nf,)
        (1 − ν)/G* [m²/N].
    table : callable
        The smooth field g_s(ρ), shape (nf, *ρ.shape) (:class:`clmfit.soil.radial.RadialTable`).

    Returns
    -------
    numpy.ndarray of complex, shape (nf, n + 1)
        The correction [m/N].
    """
    rho, static, direct, mirror, cx = welded_lattice(a, b, mx, my, spacing, n)
    D = (c[:, None, None, None] * static[None] / (2 * np.pi) + table(rho)).reshape(c.size, -1)
    A = D[:, direct].sum(axis=1)
    A[:, :, :, 1:] += D[:, mirror[:, :, :, 1:]].sum(axis=1)
    free, welded = _free(A, cx), _welded(A, cx)
    return welded - free


#: Most scattering iterations of :func:`_welded`, and the relative change that ends them.
MAX_ITERATIONS = 60
ITERATION_TOL = 1e-12


def _bordered(A00, cx):
    """Inverse of the free rigid body's system [[A00, −1, −x], [2·1ᵀ, 0, 0], [2xᵀ, 0, 0]]:
    forces, settlement and pitch from (−incident displacement, force, moment).
    """
    nf, q, _ = A00.shape
    B = np.zeros((nf, q + 2, q + 2), dtype=complex)
    B[:, :q, :q] = A00
    B[:, :q, q] = -1.0
    B[:, :q, q + 1] = -cx
    B[:, q, :q] = 2.0
    B[:, q + 1, :q] = 2.0 * cx
    return np.linalg.inv(B)


def _free(A, cx):
    """X_j of the free foundations: foundation 0's rigid pressure weighting the field at j
    (its pitch is zero by symmetry, so equal displacements of the half sub-patches suffice).
    """
    nf, q = A.shape[0], cx.size
    f = np.linalg.solve(A[:, 0, :, 0, :], np.ones((nf, q, 1)))[..., 0]
    f /= 2.0 * f.sum(axis=1, keepdims=True)
    return 2.0 * np.einsum("fp,fjpq,fq->fj", f, A[:, :, :, 0, :], f)


def _welded(A, cx):
    """X_j of the welded row: every foundation a free rigid body in the field of all the
    others, foundation 0 loaded; solved by iterating the scattering (each foundation's
    response to the others' field, Jacobi), which converges geometrically as the interaction
    of self-equilibrated pressures is weak (a few iterations to 1e-12).
    """
    nf, m, q = A.shape[0], A.shape[1], cx.size
    inv = _bordered(A[:, 0, :, 0, :], cx)
    # The coupling between different foundations (foundation i's own mirror i → −i included).
    coupling = A.copy()
    for i in range(m):
        coupling[:, i, :, i, :] = A[:, i, :, i, :] - A[:, 0, :, 0, :]
    coupling = coupling.reshape(nf, m * q, m * q)
    load = np.zeros((nf, m, q + 2), dtype=complex)
    load[:, 0, q] = 1.0
    state = np.einsum("fab,fib->fia", inv, load)
    for _ in range(MAX_ITERATIONS):
        incident = (coupling @ state[:, :, :q].reshape(nf, m * q, 1)).reshape(nf, m, q)
        rhs = load.copy()
        rhs[:, :, :q] = -incident
        new = np.einsum("fab,fib->fia", inv, rhs)
        change = np.max(np.abs(new[:, :, q] - state[:, :, q])) / np.max(np.abs(new[:, 0, q]))
        state = new
        if change < ITERATION_TOL:
            return state[:, :, q]
    raise SolverError("the welded foundations' interaction did not converge in "
                      f"{MAX_ITERATIONS} iterations (foundations too close for the scattering "
                      "series); give a larger pitch or leave out --welded")

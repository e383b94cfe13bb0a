"""Uniform sub-patch meshes of a footprint: their lattices of offsets, the static means on them,
the interpolation of a smooth field between meshes, and Richardson's extrapolation over them.

A footprint a × b cut into M_x × M_y equal sub-patches (both even, so that its four-fold
symmetry keeps a quarter of them) has sub-patch offsets on the lattice (i h_x, l h_y); the
offsets from foundation 0 to foundation j are (x_j + i h_x, l h_y). Everything here depends
on the geometry only and is cached (:mod:`clmfit.soil.rigid` uses it per frequency).
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass

import numpy as np

from clmfit.soil.rect_static import pair_mean_inverse_distance

#: Sub-patches of the coarsest of the three meshes (each next one has four times as many).
DEFAULT_CELLS = 16

#: Orders of the error terms removed by the two Richardson steps (see the module docstring).
RICHARDSON_ORDERS = (1.0, 1.5)


def richardson(values, orders=RICHARDSON_ORDERS):
    """Extrapolate values on meshes h, h/2, h/4, … to h → 0, removing the error terms
    h^orders[0], h^orders[1], … in turn.

    Parameters
    ----------
    values : sequence of numpy.ndarray
        The results on the successively halved meshes (one more than ``orders``).
    orders : sequence of float
        The orders of the leading error terms.

    Returns
    -------
    numpy.ndarray
        The extrapolated value, shaped like one of ``values``.
    """
    values = list(values)
    for p in orders[:len(values) - 1]:
        w = 2.0**p
        values = [(w * fine - coarse) / (w - 1.0) for coarse, fine in itertools.pairwise(values)]
    return values[0]


def mesh_shape(a: float, b: float, cells: int = DEFAULT_CELLS) -> tuple[int, int]:
    """(M_x, M_y), both even and ≥ 2, for sub-patches as near square as ``cells`` allows.

    Parameters
    ----------
    a, b : float
        Footprint sides along and across the track [m].
    cells : int
        About how many sub-patches.

    Returns
    -------
    tuple of int
        (M_x, M_y).
    """
    h = math.sqrt(a * b / cells)
    return (max(2, 2 * round(a / (2 * h))), max(2, 2 * round(b / (2 * h))))


@dataclass(frozen=True)
class Lattice:
    """The frequency-independent parts of one mesh of the footprints of a row.

    Attributes
    ----------
    mx, my : int
        Sub-patches along and across the track.
    hx, hy : float
        Their sides [m].
    self_rho, self_static : numpy.ndarray, shape (mx, my)
        Distance [m] and mean of 1/ρ [1/m] at offsets (i h_x, l h_y), i, l ≥ 0.
    fold : numpy.ndarray of int, shape (4, q, q)
        Index into the flattened (mx, my) offsets of sub-patch p (quarter) and the four mirror
        images of sub-patch q.
    row_rho, row_static : numpy.ndarray, shape (n, 2mx − 1, my)
        The same at offsets (x_j + i h_x, l h_y), j = 1…n, i = −(mx − 1)…mx − 1, l ≥ 0.
    uniform : numpy.ndarray, shape (2mx − 1, my)
        Autocorrelation of the uniform pressure, folded onto l ≥ 0.
    """

    mx: int
    my: int
    hx: float
    hy: float
    self_rho: np.ndarray
    self_static: np.ndarray
    fold: np.ndarray
    row_rho: np.ndarray
    row_static: np.ndarray
    uniform: np.ndarray


@functools.lru_cache(maxsize=16)
def lattice(a: float, b: float, mx: int, my: int, spacing: float, n: int) -> Lattice:
    """The :class:`Lattice` of an M_x × M_y mesh (cached).

    Parameters
    ----------
    a, b : float
        Footprint sides [m].
    mx, my : int
        Sub-patches along and across (even).
    spacing : float
        Pitch of the row [m].
    n : int
        Foundations each side.

    Returns
    -------
    Lattice
        The sub-patch centres and the offsets between them (shared: do not modify).
    """
    hx, hy = a / mx, b / my
    i = np.arange(mx)[:, None] * hx
    l_ = np.arange(my)[None, :] * hy
    self_rho = np.hypot(i, l_)
    self_static = pair_mean_inverse_distance(i, l_, hx, hy)
    # Quarter: sub-patches (mx/2 + s, my/2 + t); images mirror s → −1 − s about the centre.
    sx, sy = np.meshgrid(np.arange(mx // 2, mx), np.arange(my // 2, my), indexing="ij")
    px, py = sx.ravel(), sy.ravel()
    fold = []
    for qx in (px, mx - 1 - px):
        for qy in (py, my - 1 - py):
            fold.append(np.abs(px[:, None] - qx[None, :]) * my
                        + np.abs(py[:, None] - qy[None, :]))
    di = np.arange(-(mx - 1), mx) * hx
    X = np.arange(1, n + 1)[:, None, None] * spacing + di[None, :, None]
    Y = np.broadcast_to(np.arange(my)[None, None, :] * hy, (*X.shape[:2], my))
    X = np.broadcast_to(X, Y.shape)
    uniform = np.outer(mx - np.abs(np.arange(-(mx - 1), mx)), my - np.arange(my)) / (mx * my) ** 2
    uniform[:, 1:] *= 2.0
    arrays = [self_rho, self_static, np.stack(fold), np.hypot(X, Y),
              pair_mean_inverse_distance(X, Y, hx, hy), uniform]
    for v in arrays:
        v.setflags(write=False)
    return Lattice(mx, my, hx, hy, *arrays)


def autocorrelation(p) -> np.ndarray:
    """Σ_q p_q p_{q+(i,l)} of centrally symmetric lattice forces, folded onto l ≥ 0.

    Parameters
    ----------
    p : numpy.ndarray, shape (nf, mx, my)

    Returns
    -------
    numpy.ndarray, shape (nf, 2mx − 1, my)
    """
    _nf, mx, my = p.shape
    shape = (2 * mx - 1, 2 * my - 1)
    spectrum = np.fft.fft2(p, s=shape)
    # p is symmetric, so the autocorrelation is the self-convolution.
    A = np.fft.ifft2(spectrum * spectrum)
    out = A[:, :, my - 1:].copy()
    out[:, :, 1:] += A[:, :, my - 2::-1]
    return out


def lagrange_matrix(fine, coarse) -> np.ndarray:
    """Cubic Lagrange interpolation from uniform nodes ``coarse`` to the points ``fine``.

    Parameters
    ----------
    fine : numpy.ndarray, shape (nf,)
        Points inside [coarse[1], coarse[-2]].
    coarse : numpy.ndarray, shape (nc,)
        Uniform nodes.

    Returns
    -------
    numpy.ndarray, shape (nf, nc)
        Row p holds the weights of the four nodes around fine[p].
    """
    h = coarse[1] - coarse[0]
    start = np.clip(np.floor((fine - coarse[0]) / h).astype(int) - 1, 0, coarse.size - 4)
    L = np.zeros((fine.size, coarse.size))
    for k in range(4):
        w = np.ones(fine.size)
        for m in range(4):
            if m != k:
                w *= (fine - coarse[start + m]) / (coarse[start + k] - coarse[start + m])
        L[np.arange(fine.size), start + k] = w
    return L


@dataclass(frozen=True)
class RowGrid:
    """Offsets (x_j + i H_x, l H_y) on the coarsest mesh's lattice, extended by a node or two,
    and the cubic interpolation from them to the finest mesh's offsets (the smooth field
    varies over a shear wavelength, much more than H).

    Attributes
    ----------
    rho : numpy.ndarray, shape (n, 2mx + 3, my + 3)
        Distances [m].
    lx : numpy.ndarray, shape (2Mx − 1, 2mx + 3)
        Interpolation along the track, from the coarse to the finest offsets i h_x.
    ly : numpy.ndarray, shape (My, my + 3)
        Across the track, to the finest offsets l h_y ≥ 0 (coarse ones from −H_y).
    """

    rho: np.ndarray
    lx: np.ndarray
    ly: np.ndarray


@functools.lru_cache(maxsize=16)
def row_grid(a: float, b: float, mx: int, my: int, refine: int, spacing: float,
             n: int) -> RowGrid:
    """The :class:`RowGrid` from the mesh mx × my to the mesh ``refine`` times finer (cached).

    Parameters
    ----------
    a, b : float
        Footprint sides [m].
    mx, my : int
        The coarsest mesh.
    refine : int
        How much finer the finest mesh is.
    spacing : float
        Pitch [m].
    n : int
        Foundations each side.

    Returns
    -------
    RowGrid
        The distances and weights (shared: do not modify).
    """
    hx, hy = a / mx, b / my
    ic = np.arange(-(mx + 1), mx + 2) * hx
    lc = np.arange(-1, my + 2) * hy
    X = np.arange(1, n + 1)[:, None, None] * spacing + ic[None, :, None]
    rho = np.hypot(X, lc[None, None, :])
    fx, fy = refine * mx, refine * my
    lx = lagrange_matrix(np.arange(-(fx - 1), fx) * (a / fx), ic)
    ly = lagrange_matrix(np.arange(fy) * (b / fy), lc)
    for v in (rho, lx, ly):
        v.setflags(write=False)
    return RowGrid(rho, lx, ly)


def fold_i(mx):
    """Weights folding i = −(mx−1)…mx−1 onto i ≥ 0 (1 at 0, 2 beyond), shape (mx, 1).

    Parameters
    ----------
    mx : int
        Sub-patches on each side along the track, the centre included.

    Returns
    -------
    numpy.ndarray, shape (mx, 1)
        The weights.
    """
    w = np.full((mx, 1), 2.0)
    w[0] = 1.0
    return w

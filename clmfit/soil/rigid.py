"""Rigid foundations and point receivers: corrections to the uniform-pressure spectra.

Each footprint (a along the track, b across) is cut into M_x × M_y equal sub-patches (both
even) carrying piecewise-constant pressure. The mean displacement over sub-patch p per unit
force on sub-patch q, at centre offset (X, Y), is

    D(X, Y) = c/(2π) · mean(1/ρ) + g_s(|(X, Y)|),

the static part averaged in closed form (:mod:`clmfit.soil.rect_static`), the smooth rest g_s
(:mod:`clmfit.soil.radial`) taken at the centres' distance.

**Rigid foundation 0** under a unit force: equal displacement Δ on every sub-patch (Galerkin:
the sub-patch means are equal), so its forces solve C f = 1, Δ = 1/Σf; the four-fold symmetry of
the footprint keeps a quarter of the unknowns. **Foundation j "free"** (the default): a
massless rigid body carrying no net force, in the field of foundation 0's contact pressure; by
reciprocity its vertical displacement is that field weighted by its own rigid contact pressure,
X_j = pᵀ C_{j0} p (its rocking, free too, does not move its centre: the translation and rocking
pressures are orthogonal by symmetry). The other foundations do not scatter the field (each
loaded foundation is seen alone). So X_j = Σ A(i, l) D(x_j + i h_x, l h_y), A the
autocorrelation of p on the sub-patch lattice.

Only the difference from the uniform pressure is computed here, on the lattice, and added to
the exact uniform-pressure spectra of :mod:`clmfit.soil.solver`: X_j = X_j^uniform +
Σ (A − A_u) D, so the lattice's midpoint errors in g_s enter only through A − A_u.

**Edge singularity.** The rigid contact pressure grows like d^{−1/2} towards the edges; with
piecewise-constant pressure on a uniform mesh of size h the compliance then converges like h¹
only (its error C h + D h^{3/2} + …, the rates measured in tests/test_soil_rigid.py). The
result is Richardson-extrapolated twice from the meshes h, h/2 and h/4: R(h) = 2X(h/2) − X(h)
removes the h¹ term, then (2^{3/2} R(h/2) − R(h))/(2^{3/2} − 1) the h^{3/2} term.

**Centre receiver** (flexible foundations): the displacement at the centre of foundation j
instead of its mean, X_j = X_j^uniform + c/(2π)(point − pair means of 1/ρ) + (the same for
g_s on the lattice). A rigid foundation moves as a whole: its centre moves as its mean.
"""

from __future__ import annotations

import numpy as np

from clmfit.soil.foundations import is_welded, model_of
from clmfit.soil.rect_static import point_mean_inverse_distance
from clmfit.soil.sub_patches import (
    DEFAULT_CELLS,
    Lattice,
    RowGrid,
    autocorrelation,
    fold_i,
    lattice,
    mesh_shape,
    richardson,
    row_grid,
)
from clmfit.soil.welded import welded_correction, welded_lattice

#: What the header's ``footprint_method`` says.
FOOTPRINT_METHOD = ("piecewise-constant pressure on uniform sub-patches (closed-form static "
                    "means, tabulated smooth field), on 3 meshes halving h, Richardson "
                    "extrapolated (orders 1 and 1.5), added to the uniform-pressure result")

def rigid_pressure(lat: Lattice, c, smooth_self) -> tuple[np.ndarray, np.ndarray]:
    """Forces on the sub-patches of rigid foundation 0 under a unit force, per frequency.

    Parameters
    ----------
    lat : Lattice
        The mesh.
    c : numpy.ndarray, shape (nf,)
        Static coefficient (1 − ν)/G* [m²/N].
    smooth_self : numpy.ndarray, shape (nf, mx, my)
        g_s at the self offsets [m/N].

    Returns
    -------
    p : numpy.ndarray, shape (nf, mx, my)
        The forces, summing to 1 [N].
    compliance : numpy.ndarray, shape (nf,)
        The rigid displacement per newton [m/N].
    """
    D = (c[:, None, None] * lat.self_static[None] / (2 * np.pi) + smooth_self).reshape(c.size, -1)
    C = D[:, lat.fold].sum(axis=1)
    f = np.linalg.solve(C, np.ones(C.shape[:2])[..., None])[..., 0]
    total = 4.0 * f.sum(axis=1)
    q = (f / total[:, None]).reshape(c.size, lat.mx // 2, lat.my // 2)
    top = np.concatenate([q[:, :, ::-1], q], axis=2)
    return np.concatenate([top[:, ::-1], top], axis=1), 1.0 / total


def rigid_correction(lat: Lattice, c, smooth_self) -> tuple[np.ndarray, np.ndarray]:
    """X_j(rigid, free) − X_j(uniform pressure, mean) on one mesh, but for the smooth field's
    part at j ≥ 1 (:func:`row_sums`, which needs the returned autocorrelation difference).

    Parameters
    ----------
    lat : Lattice
        The mesh.
    c : numpy.ndarray, shape (nf,)
        (1 − ν)/G* [m²/N].
    smooth_self : numpy.ndarray, shape (nf, mx, my)
        g_s at the self offsets [m/N].

    Returns
    -------
    correction : numpy.ndarray, shape (nf, n + 1)
        j = 0: the whole difference; j ≥ 1: its static part [m/N].
    delta : numpy.ndarray, shape (nf, 2mx − 1, my)
        Autocorrelation of the rigid pressure less that of the uniform one, folded onto l ≥ 0.
    """
    p, compliance = rigid_pressure(lat, c, smooth_self)
    delta = autocorrelation(p) - lat.uniform[None]
    D_self = c[:, None, None] * lat.self_static[None] / (2 * np.pi) + smooth_self
    mx = lat.mx
    uniform_self = np.einsum("il,fil->f", lat.uniform[mx - 1:] * fold_i(mx), D_self)
    static = (delta.reshape(c.size, -1) @ lat.row_static.reshape(lat.row_static.shape[0], -1).T
              * (c[:, None] / (2 * np.pi)))
    return np.concatenate([(compliance - uniform_self)[:, None], static], axis=1), delta


def row_sums(meshes, weights, deltas, grid: RowGrid, smooth_grid) -> np.ndarray:
    """The smooth field's part at j ≥ 1, Σ_m w_m Σ ΔA_m g_s, through the finest lattice.

    Each mesh's ΔA sits on every 2nd or 4th offset of the finest mesh; their combination is
    carried to the coarse grid by the transposed interpolation, where g_s is known.

    Parameters
    ----------
    meshes : sequence of Lattice
        Coarsest to finest.
    weights : sequence of float
        Richardson weights of the meshes.
    deltas : sequence of numpy.ndarray, shape (nf, 2mx − 1, my)
        Each mesh's autocorrelation difference.
    grid : RowGrid
        The coarse offsets and the interpolation.
    smooth_grid : numpy.ndarray, shape (nf, n, 2mx + 3, my + 3)
        g_s at ``grid.rho`` [m/N].

    Returns
    -------
    numpy.ndarray of complex, shape (nf, n)
        The part at j = 1…n [m/N].
    """
    fine = meshes[-1]
    combined = np.zeros((deltas[0].shape[0], 2 * fine.mx - 1, fine.my), dtype=complex)
    for lat, w, d in zip(meshes, weights, deltas, strict=True):
        step = fine.mx // lat.mx
        combined[:, fine.mx - 1 - step * (lat.mx - 1)::step, ::step] += w * d
    coarse = (grid.lx.T @ combined) @ grid.ly
    return np.einsum("fab,fjab->fj", coarse, smooth_grid)


def centre_correction(lat: Lattice, a: float, b: float, c, smooth_centre, smooth_row,
                      smooth_self, x) -> np.ndarray:
    """X_j(centre point) − X_j(mean) of the uniform pressure, j = 0…n, per frequency.

    Parameters
    ----------
    lat : Lattice
        The mesh (its sub-patch centres carry the smooth part).
    a, b : float
        Footprint sides [m].
    c : numpy.ndarray, shape (nf,)
        (1 − ν)/G* [m²/N].
    smooth_centre : numpy.ndarray, shape (nf, n + 1, mx, my)
        g_s from each sub-patch centre to the centre of foundation j [m/N].
    smooth_row, smooth_self : numpy.ndarray
        As in :func:`rigid_correction`.
    x : numpy.ndarray, shape (n + 1,)
        Positions of the foundations [m].

    Returns
    -------
    numpy.ndarray of complex, shape (nf, n + 1)
        The correction [m/N].
    """
    mx = lat.mx
    static_pt = point_mean_inverse_distance(x, 0.0, a, b)
    static_mean = np.concatenate([[np.sum(lat.uniform[mx - 1:] * fold_i(mx)
                                          * lat.self_static)],
                                  np.einsum("il,jil->j", lat.uniform, lat.row_static)])
    point = smooth_centre.mean(axis=(2, 3))
    mean = np.concatenate([np.einsum("il,fil->f", lat.uniform[mx - 1:] * fold_i(mx),
                                     smooth_self)[:, None],
                           np.einsum("il,fjil->fj", lat.uniform, smooth_row)], axis=1)
    return c[:, None] * (static_pt - static_mean)[None] / (2 * np.pi) + point - mean


#: Tolerance of the smooth field's table, relative to the static field of the footprint: it
#: enters the result through A − A_u only (a few per cent of it).
RADIAL_TOL = 1e-4

#: Largest sub-patch step times the shear wavenumber where the smooth field at the row's
#: offsets is interpolated (cubic) from that mesh's lattice: about 18 nodes per wavelength,
#: an error below 2e-4 of X_j at 100 Hz (measured against the finest offsets and a table
#: of 40 nodes per wavelength).
ROW_GRID_KH = 0.35

#: Initial panels of the smooth field's integral, in periods 2π/ρ_max of J₀(kρ_max): four
#: periods for 15 Kronrod nodes keep the panel error below that tolerance (the adaptive rule
#: splits the panels that miss it; measured: the spectra change by < 1e-8 from 1 to 5 periods).
RADIAL_PANEL_PERIODS = 4.0


def footprint_correction(profile, geometry, omega, k_end, chunk: int = 10,
                         cells: int = DEFAULT_CELLS) -> np.ndarray:
    """X_j − X_j(uniform pressure, mean) for the foundation model and receiver of ``geometry``.

    Parameters
    ----------
    profile : SoilProfile
        The soil.
    geometry : FoundationGeometry
        The row; a :class:`clmfit.soil.foundations.FoundationRow` says rigid or flexible and
        which receiver.
    omega : numpy.ndarray, shape (nf,)
        Circular frequencies [rad/s].
    k_end : numpy.ndarray, shape (nf,)
        Where the remainder integrals stop [1/m].
    chunk : int
        Frequencies tabulated together.
    cells : int
        Sub-patches of the coarser mesh.

    Returns
    -------
    numpy.ndarray, shape (nf, n + 1)
        The correction [m/N], Richardson-extrapolated from the meshes h, h/2 and h/4.
    """
    from clmfit.soil.radial import radial_table

    a, b, n, s = geometry.patch_x_m, geometry.patch_y_m, int(geometry.n), geometry.spacing_m
    mx, my = mesh_shape(a, b, cells)
    meshes = [lattice(a, b, m * mx, m * my, s, n) for m in (1, 2, 4)]
    x = geometry.x_m
    rigid = model_of(geometry)[0] == "rigid"
    out = np.empty((omega.size, n + 1), dtype=complex)
    fine = meshes[-1]
    # The farthest offset any mesh or row grid needs (the finest mesh's and the coarsest
    # grid's are the largest).
    rho_max = max(float(fine.row_rho.max()),
                  float(row_grid(a, b, mx, my, fine.mx // mx, s, n).rho.max()))
    welded = is_welded(geometry)
    if welded:
        rho_max = max(rho_max, float(welded_lattice(a, b, mx, my, s, n)[0].max()))
    weights = richardson([np.eye(len(meshes))[m] for m in range(len(meshes))])
    for start in range(0, omega.size, chunk):
        sl = slice(start, start + chunk)
        table = radial_table(profile, omega[sl], k_end[sl], rho_max, min(a, b), RADIAL_TOL,
                             panel_periods=RADIAL_PANEL_PERIODS)
        # The coarser meshes' offsets are every 2nd and 4th of the finest mesh's.
        fine_self = table(fine.self_rho)
        if rigid:
            parts, deltas = zip(*(rigid_correction(lat, table.c, fine_self[
                :, ::fine.mx // lat.mx, ::fine.mx // lat.mx]) for lat in meshes), strict=True)
            out[sl] = richardson(parts)
            # g_s on the coarsest mesh whose step resolves the shear wavelength (H·k_s ≤ 0.35).
            src = next((lat for lat in meshes
                        if max(lat.hx, lat.hy) * float(table.kappa.max()) <= ROW_GRID_KH), fine)
            grid = row_grid(a, b, src.mx, src.my, fine.mx // src.mx, s, n)
            out[sl, 1:] += row_sums(meshes, weights, deltas, grid, table(grid.rho))
            if welded:
                out[sl] += welded_correction(a, b, mx, my, s, n, table.c, table)
            continue
        fine_row = table(fine.row_rho)
        parts = []
        for lat in meshes:
            step = fine.mx // lat.mx
            i = fine.mx - 1 + step * np.arange(-(lat.mx - 1), lat.mx)
            parts.append(centre_correction(lat, a, b, table.c, table(_centre_rho(lat, x)),
                                           fine_row[:, :, i][..., ::step],
                                           fine_self[:, ::step, ::step], x))
        out[sl] = richardson(parts)
    return out


def _centre_rho(lat: Lattice, x) -> np.ndarray:
    """Distances (n + 1, mx, my) from each sub-patch centre of foundation 0 to the centre of
    foundation j [m].
    """
    cx = (np.arange(lat.mx) + 0.5) * lat.hx - 0.5 * lat.mx * lat.hx
    cy = (np.arange(lat.my) + 0.5) * lat.hy - 0.5 * lat.my * lat.hy
    return np.hypot(x[:, None, None] - cx[None, :, None], cy[None, None, :])

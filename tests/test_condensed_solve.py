"""The compiled solve of a ``clm-extended`` track with its internal dofs condensed out
(:func:`clmfit.run.condense.condense`), against independent solves.

Reference: scipy's sparse LU (SuperLU) of the same effective Newmark matrix, and the
reference loop of :func:`clmfit.run.integrate.integrate` (banded LU of the whole matrix), so
only round-off separates them. The solves against SuperLU run the kernels' code as plain
Python (conftest.plain_kernel: no uncached compiled copy for the test); the step compiled
from that code is checked against the reference loop (test_compiled_equals_reference_*).
The tolerances are a decade or more above what was measured (noted at each check), far
below any physical effect.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from conftest import plain_kernel

from clmfit.run import stepping
from clmfit.run.blocks import sparse_pairs
from clmfit.run.fe import assemble_track
from clmfit.run.integrate import block_band, block_size, condensed_dofs, integrate
from clmfit.run.vehicle import VehicleParameters
from clmfit.track.parameters import TrackParameters

DT = 1e-4


@pytest.fixture(scope="module")
def layered():
    """The layered soil's chain (K = 4, order 8: 4 internal dofs per sleeper in the states
    form, 40 in the network form; elements of negative value) under a 30-sleeper track."""
    import clmfit

    model = clmfit.fit_clm_extended(
        clmfit.load_spectra("datasets/layered_soft_over_stiff.csv")).model
    return assemble_track(TrackParameters(), "clm-extended", model, 30, 2)


def _block_major(blocks, v):
    out = np.zeros(blocks.nb * blocks.m)
    out[blocks.index(np.arange(len(v)))] = v
    return out


@pytest.mark.parametrize("form", ["states", "network"])
@pytest.mark.parametrize("per_bay", [1, 2, 4])
def test_condensed_block_solve_equals_sparse_lu(layered, form, per_bay):
    """The banded elimination (one block per bay, coupled K = 4 blocks apart) of either form,
    with one to four rail elements per bay, against SuperLU."""
    stepping.jit()
    fe = assemble_track(layered.track, "clm-extended", layered.soil, 30, per_bay,
                        realisation=form)
    a = (fe.K + (2 / DT) * fe.C + (4 / DT**2) * fe.M).tocsc()
    blocks, factor, *_ = stepping.prepare(a, fe.K, fe.C, fe.n_dof, block_size(fe), DT, False,
                                          condensed_dofs(fe), block_band(fe))
    # the internal dofs and the rail's nodes between sleepers were eliminated: the rail's
    # sleeper node, the sleeper and the foundation are left
    assert len(factor[6]) == 4 and blocks.m == 2 * per_bay + 2 + fe.internal_dof.shape[1]
    assert factor[8][0].shape[0] == blocks.nb  # by the banded elimination
    b = np.random.default_rng(2).standard_normal(fe.n_dof)
    x = np.zeros(blocks.nb * blocks.m)
    shape = (blocks.m, blocks.nb)
    block_solve = plain_kernel("_block_solve")
    block_solve(factor, factor.inv, factor.eliminated, factor.band,
                _block_major(blocks, b).reshape(shape), x.reshape(shape), 0, blocks.nb)
    ref = spla.splu(a).solve(b)
    # measured 4e-15
    assert np.abs(x[blocks.index(np.arange(fe.n_dof))] - ref).max() <= 1e-12 * np.abs(ref).max()


@pytest.mark.parametrize("node", [50 * 2, 50 * 2 + 1])  # a sleeper's rail node, the next
def test_windowed_band_solve_is_the_column_of_the_inverse(layered, node):
    """A column of A⁻¹ over a window of blocks (what the contact's flexibility takes, see
    kernels._unit_column) against SuperLU's: within the rounding of the column's peak,
    inside the window, the tail left out being below it (the window is widened until so)."""
    stepping.jit()
    fe = assemble_track(layered.track, "clm-extended", layered.soil, 100, 2)
    a = (fe.K + (2 / DT) * fe.C + (4 / DT**2) * fe.M).tocsc()
    blocks, factor, *_ = stepping.prepare(a, fe.K, fe.C, fe.n_dof, block_size(fe), DT, False,
                                          condensed_dofs(fe), block_band(fe))
    m, nb = blocks.m, blocks.nb
    dof = fe.rail_w[node]  # kept, or condensed (between sleepers)
    unit, col = np.zeros(m * nb), np.zeros(m * nb)
    unit_column = plain_kernel("_unit_column")
    win = unit_column(factor, factor.inv, factor.eliminated, factor.band,
                      blocks.index([dof])[0], unit, col, m, nb,
                      np.zeros(2, dtype=np.int64))
    e = np.zeros(fe.n_dof)
    e[dof] = 1.0
    ref = spla.splu(a).solve(e)
    got = col[blocks.index(np.arange(fe.n_dof))]
    assert not unit.any()  # the unit vector is left as it came
    assert 0 < win[0] and win[1] < nb  # a window inside the 100 sleepers
    assert np.abs(got - ref).max() <= 1e-13 * np.abs(ref).max()  # measured 4e-15


def test_sparse_pairs_is_the_product_of_a_non_symmetric_matrix():
    stepping.jit()
    rng = np.random.default_rng(3)
    n, m = 47, 6  # a padded last block
    band = sp.random(n, n, density=0.3, random_state=4, format="coo")
    keep = np.abs(band.row // m - band.col // m) <= 1
    mat = sp.coo_matrix((band.data[keep], (band.row[keep], band.col[keep])), shape=(n, n))
    nb = -(-n // m)
    v = rng.standard_normal(n)
    blocks = stepping.BlockTridiagonal(sp.eye(n), m)
    out = np.zeros(nb * m)
    apply = plain_kernel("_apply")
    apply(sparse_pairs(mat, m, nb), _block_major(blocks, v).reshape(m, nb),
          out.reshape(m, nb), 0, nb)
    ref = mat @ v
    assert np.abs(out[blocks.index(np.arange(n))] - ref).max() <= 1e-14 * np.abs(ref).max()


def test_compiled_equals_reference_on_the_layered_chain(layered):
    fe = layered
    xr = fe.x_sleepers[15]
    ref, fast = (integrate(fe, VehicleParameters(), 300 / 3.6, DT, xr - 2.0, xr + 2.0,
                          method=m) for m in ("numpy", "compiled"))
    for name in ("rail_ref", "sleeper_ref", "foundation_ref", "rail_wheel", "contact_force"):
        a, b = getattr(ref, name), getattr(fast, name)
        # measured 1e-13 of the peak (the contact force 4e-13)
        assert np.abs(a - b).max() <= 1e-11 * np.abs(a).max(), name


def test_only_dofs_at_the_same_place_in_every_block_are_condensed():
    # the condensed solve takes the eliminated dofs at the same positions of every block
    assert stepping._same_in_every_block(np.array([1, 4, 7, 10]), 12, 3)
    assert not stepping._same_in_every_block(np.array([1, 4, 8, 10]), 12, 3)
    assert not stepping._same_in_every_block(np.array([1, 4]), 12, 3)
    assert not stepping._same_in_every_block(np.zeros(0, dtype=int), 12, 3)

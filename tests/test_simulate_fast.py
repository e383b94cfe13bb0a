"""The compiled time stepping (:mod:`clmfit.run.stepping`) against the reference loop.

Both run the same Newmark scheme and contact solve; they differ only in the order of floating
point operations (block elimination instead of banded Cholesky, the step written as a second
difference, fused products), so they agree to round-off. Over the few hundred steps here the
differences stay below 1e-12 of each history's peak (measured: ~1e-13); the tolerance leaves a
decade of margin for other BLAS kernels and processors.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import plain_kernel

from clmfit.errors import InputError, SolverError
from clmfit.run import stepping
from clmfit.run.blocks import sparse_pairs
from clmfit.run.fe import assemble_track
from clmfit.run.integrate import (
    BandedCholesky,
    block_band,
    block_size,
    condensed_dofs,
    integrate,
)
from clmfit.run.irregularity import Irregularity
from clmfit.run.vehicle import VehicleParameters
from clmfit.track.parameters import TrackParameters
from clmfit.track.soil_scaling import TABLE1_MANUAL

ROUND_OFF = 1e-11
HISTORIES = ("rail_ref", "sleeper_ref", "foundation_ref", "rail_wheel", "contact_force",
             "z_vehicle", "frames_rail", "frames_foundation")


def _both(foundation, ne, n_sleepers=24, speed=300 / 3.6, **kw):
    fe = assemble_track(TrackParameters(), foundation, TABLE1_MANUAL, n_sleepers, ne)
    xr = fe.x_sleepers[n_sleepers // 2]
    runs = [integrate(fe, VehicleParameters(), speed, 1e-4, xr - 2.5, xr + 2.5, method=m, **kw)
            for m in ("numpy", "compiled")]
    return runs


def _assert_same(ref, fast):
    for name in HISTORIES:
        a, b = getattr(ref, name), getattr(fast, name)
        assert a.shape == b.shape, name
        if a.size == 0:
            continue
        scale = max(np.abs(a).max(), 1e-300)
        assert np.abs(a - b).max() <= ROUND_OFF * scale, (name, np.abs(a - b).max() / scale)
    assert np.array_equal(ref.frames_t, fast.frames_t)
    assert ref.contact_loss_steps == fast.contact_loss_steps
    assert abs(ref.newton_max_iter - fast.newton_max_iter) <= 1


@pytest.mark.parametrize("foundation, ne", [("clm", 4), ("clm", 1), ("lysmer", 2),
                                            ("winkler", 3)])
def test_compiled_equals_reference(foundation, ne):
    ref, fast = _both(foundation, ne, n_frames=4)
    _assert_same(ref, fast)
    assert len(fast.frames_t) == 5


def test_compiled_equals_reference_with_loss_of_contact():
    # a 2 mm bump throws the wheel off the rail: zero force while it flies, in both paths alike
    xb = np.arange(0.0, 0.1001, 0.002)
    bump = Irregularity(x=6.6 + xb, z=1e-3 * (1 - np.cos(2 * np.pi * xb / 0.1)), source="bump")
    ref, fast = _both("clm", 4, irregularity=bump)
    assert ref.contact_loss_steps > 0
    _assert_same(ref, fast)


def test_compiled_reports_progress_in_chunks():
    calls = []
    fe = assemble_track(TrackParameters(), "clm", TABLE1_MANUAL, 30, 2)
    fast = integrate(fe, VehicleParameters(), 50 / 3.6, 1e-4, 6.0, 11.0, progress=calls.append,
                    method="compiled")
    assert sum(calls) == fast.steps
    assert max(calls) <= stepping.CHUNK


def test_block_solve_equals_banded_cholesky():
    stepping.jit()
    fe = assemble_track(TrackParameters(), "clm", TABLE1_MANUAL, 40, 4)
    dt = 1e-4
    a = (fe.K + (2 / dt) * fe.C + (4 / dt**2) * fe.M).tocsr()
    blocks = stepping.BlockTridiagonal(a, fe.sleeper_dof[1] - fe.sleeper_dof[0])
    factor = stepping.block_factor(blocks)
    b = np.random.default_rng(1).standard_normal(a.shape[0])
    where = blocks.index(np.arange(a.shape[0]))
    rhs = np.zeros(blocks.nb * blocks.m)
    rhs[where] = b
    x = np.zeros_like(rhs)
    block_solve = plain_kernel("_block_solve")
    block_solve(factor, factor.inv, factor.eliminated, factor.band,
                rhs.reshape(blocks.m, blocks.nb), x.reshape(blocks.m, blocks.nb), 0, blocks.nb)
    ref = BandedCholesky(a).solve(b)
    assert np.abs(x[where] - ref).max() <= 1e-13 * np.abs(ref).max()
    # and the product with K, against scipy's
    op = sparse_pairs(fe.K, blocks.m, blocks.nb)
    out = np.zeros_like(rhs)
    apply = plain_kernel("_apply")
    apply(op, rhs.reshape(blocks.m, blocks.nb), out.reshape(blocks.m, blocks.nb), 0, blocks.nb)
    ref = fe.K @ b
    assert np.abs(out[where] - ref).max() <= 1e-13 * np.abs(ref).max()


def test_unknown_method_is_refused():
    fe = assemble_track(TrackParameters(), "winkler", None, 10, 1)
    with pytest.raises(InputError, match="method 'fast'"):
        integrate(fe, VehicleParameters(), 20.0, 1e-4, 1.0, 2.0, method="fast")


@pytest.fixture(scope="module")
def extended_table1():
    """The extended chain fitted to the Table 1 soil (K = 3, order 2: elements of negative
    value, so A is indefinite; 3 bays per block and more than three coupled rows)."""
    import clmfit

    return clmfit.fit_clm_extended(clmfit.load_spectra("datasets/table1_soil.csv")).model


def test_compiled_equals_reference_on_the_extended_chain(extended_table1):
    fe = assemble_track(TrackParameters(), "clm-extended", extended_table1, 24, 2)
    xr = fe.x_sleepers[12]
    ref, fast = (integrate(fe, VehicleParameters(), 300 / 3.6, 1e-4, xr - 2.5, xr + 2.5,
                          method=m, n_frames=4) for m in ("numpy", "compiled"))
    _assert_same(ref, fast)
    factor = stepping.prepare(fe.K + 2e4 * fe.C + 4e8 * fe.M, fe.K, fe.C, fe.n_dof,
                              block_size(fe), 1e-4, False, condensed_dofs(fe),
                              block_band(fe))[1]
    assert factor.band.near.shape[0] > 0  # the banded sweeps ran (the chain couples K = 3 bays)
    with pytest.raises(ValueError, match="expected at most 3"):  # not as block-tridiagonal
        stepping.prepare(fe.K + 2e4 * fe.C + 4e8 * fe.M, fe.K, fe.C, fe.n_dof,
                         3 * block_size(fe), 1e-4, False, condensed_dofs(fe))


def test_compiled_refuses_an_indefinite_matrix_unless_allowed(extended_table1):
    # the network form: symmetric, indefinite (the states form is not symmetric, see below)
    fe = assemble_track(TrackParameters(), "clm-extended", extended_table1, 12, 1,
                        realisation="network")
    a = fe.K + 2e4 * fe.C + 4e8 * fe.M
    m = 3 * (fe.sleeper_dof[1] - fe.sleeper_dof[0])
    with pytest.raises(SolverError, match="not positive definite"):
        stepping.prepare(a, fe.K, fe.C, fe.n_dof, m, 1e-4)


def test_compiled_refuses_a_non_symmetric_matrix_it_cannot_condense(extended_table1):
    """The states form is not symmetric: only its internal dofs' elimination makes it so, and
    the block elimination, which reads one triangle, refuses it without them."""
    fe = assemble_track(TrackParameters(), "clm-extended", extended_table1, 12, 1)
    a = fe.K + 2e4 * fe.C + 4e8 * fe.M
    args = (a, fe.K, fe.C, fe.n_dof, block_size(fe), 1e-4, False)
    with pytest.raises(SolverError, match="not symmetric") as refused:
        stepping.prepare(*args, None, block_band(fe))
    stepping.prepare(*args, fe.internal_dof.ravel(), block_band(fe))
    # said for a user: which equations, and what to check (it read "not symmetric on the dofs
    # the compiled stepping eliminates by blocks")
    text = str(refused.value)
    assert text.startswith("the track's equations of one time step")
    assert "check the foundation's coefficients and poles" in text
    assert "dofs" not in text and "by blocks" not in text


def test_compiled_equals_reference_with_a_real_pole():
    """A chain with a Maxwell term (a first-order state, massless) next to a pair: the
    condensed banded solve takes it as the pairs' states."""
    from clmfit.extended.model import ExtendedCLM

    chain = ExtendedCLM(20.0, np.array([-400.0 + 0.0j, -90.0 + 260.0j]),
                        np.array([[1.0e8, 4.0e4, 2.0e7, 1.0e7, 5.0e6],
                                  [1.5e7, 2.0e3, 3.0e6, 1.0e6, 5.0e5],
                                  [4.0e6, 1.0e3, 1.0e6, 5.0e5, 2.0e5]]))
    fe = assemble_track(TrackParameters(), "clm-extended", chain, 24, 2)
    xr = fe.x_sleepers[12]
    ref, fast = (integrate(fe, VehicleParameters(), 300 / 3.6, 1e-4, xr - 2.5, xr + 2.5,
                          method=m, n_frames=4) for m in ("numpy", "compiled"))
    _assert_same(ref, fast)


@pytest.mark.parametrize("n_sleepers", [3, 5, 8])
def test_compiled_equals_reference_on_a_track_shorter_than_the_chain(n_sleepers):
    """A chain coupled to K = 6 neighbours on a track of 3 to 8 sleepers: the couplings that
    fall off the track are left out by both paths alike (measured 3e-13)."""
    from clmfit.extended.model import ExtendedCLM

    c = np.zeros((7, 2))
    c[0] = [1e8, 4e4]
    c[1:] = [1e6, 1e2]
    fe = assemble_track(TrackParameters(), "clm-extended",
                        ExtendedCLM(20.0, np.zeros(0, dtype=complex), c), n_sleepers, 2)
    ref, fast = (integrate(fe, VehicleParameters(), 10.0, 1e-4, 0.2, fe.length - 0.2, method=m)
                 for m in ("numpy", "compiled"))
    _assert_same(ref, fast)

"""The damped poles of a layered soil's guided modes, every node through its own stages in
one call of the kernel per iteration (clmfit.soil.transfer_modes._followed), its
continuation alongside its direct Newton, against the search stage by stage written here:
Newton's method from the elastic root, and where it fails or jumps towards a neighbouring
mode, the continuation in damping, one share at a time for all nodes (as the module did
before)."""

import math

import numpy as np

from clmfit.soil import Layer, SoilProfile
from clmfit.soil import transfer_modes as tm
from clmfit.soil.mode_roots import find_roots
from clmfit.soil.secular import elastic

#: The shipped layered soil (datasets/soft_over_stiff_layers.csv): 2 m of 50 MPa on 300 MPa.
SHIPPED = SoilProfile((Layer(2.0, 50e6, 1800, 0.35, 4e-4), Layer(math.inf, 300e6, 2000, 0.3, 4e-4)))


def _newton(profile, k, w, rtol):
    """Newton's method on every node alone: (k, not converged, steps taken)."""
    k, count = k.copy(), np.zeros(k.shape, dtype=int)
    done = np.zeros(k.shape, dtype=bool)
    for _ in range(tm.NEWTON_STEPS):
        todo = ~done & np.isfinite(k)
        if not todo.any():
            break
        count[todo] += 1
        kt, wt = k[todo], w[todo]
        h = tm.DIFF_STEP * np.abs(kt)
        D = tm._determinant(profile, kt, wt)[0]
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            step = D * h / (tm._determinant(profile, kt + h, wt)[0] - D)
        big = np.abs(step) > 0.1 * np.abs(kt)
        step[big] *= 0.1 * np.abs(kt[big]) / np.abs(step[big])
        k[todo] = kt - step
        done[todo] = np.abs(step) < rtol * np.abs(kt)
    return k, ~done | ~np.isfinite(k), count


def _stage_by_stage(profile, start, w, gaps):
    """The poles, which nodes were followed, and the steps of each node's direct Newton and
    of its continuation (all shares)."""
    k, bad, direct = _newton(profile, start.astype(complex), w, tm.NEWTON_RTOL)
    bad |= np.abs(k - start) > 0.5 * gaps
    kb, chain = start[bad].astype(complex), np.zeros(int(bad.sum()), dtype=int)
    for share in np.linspace(0.0, 1.0, tm.CONTINUATION_STEPS + 1)[1:]:
        kb, lost, steps = _newton(tm._damped(profile, share), kb, w[bad],
                                  tm.NEWTON_RTOL if share == 1.0 else tm.CONTINUATION_RTOL)
        kb[lost] = np.nan
        chain += steps
    k[bad] = kb
    return k, bad, direct, chain


def _shipped_roots():
    """The elastic roots of the shipped layer at 40-100 Hz (4 modes): start, ω, gaps."""
    omega = 2 * np.pi * np.arange(40.0, 101.0, 4.0)
    c = find_roots(elastic(SHIPPED), omega, 4)
    k0 = np.broadcast_to(omega, c.shape) / c
    ok = np.isfinite(k0)
    return k0[ok], np.broadcast_to(omega, c.shape)[ok], tm._gaps(k0)[ok]


def test_stages_in_one_call_against_stage_by_stage():
    # 40-100 Hz on the shipped layer (ξ up to 0.13): the direct Newton step jumps for 35 of
    # the 58 poles there; the same poles (measured: the same numbers; bound 1e-12 of |k|, the
    # kernel's rounding may differ with the size of its arrays)
    start, w, gaps = _shipped_roots()
    ref, bad, _, _ = _stage_by_stage(SHIPPED, start, w, gaps)
    followed = int(bad.sum())
    got = tm._followed(SHIPPED, start, w, gaps)
    assert followed > 10  # (the continuation is exercised)
    assert np.array_equal(np.isnan(got), np.isnan(ref))
    same = np.isfinite(ref)
    assert np.all(np.abs(got[same] - ref[same]) <= 1e-12 * np.abs(ref[same]))


def test_every_dip_refined_with_the_grid_gives_the_same_roots():
    # the transfer functions' search (every dip of |F| resampled, its sign changes refined in
    # the grid's first round) against the dispersion curves' (only below the last mode
    # wanted, refined after): the same modes, to the roots' tolerance (measured ≤ 1.4e-12)
    five = SoilProfile(tuple(Layer(h, E, rho, nu, 4e-4) for h, E, rho, nu in (
        (2.0, 50e6, 1800, 0.35), (3.0, 100e6, 1900, 0.3), (4.0, 150e6, 1900, 0.3),
        (5.0, 300e6, 2000, 0.3), (6.0, 500e6, 2000, 0.3), (math.inf, 1e9, 2100, 0.3))))
    omega = 2 * np.pi * np.arange(2.0, 101.0, 7.0)
    for profile in (SHIPPED, five):
        for modes in (2, 6):
            ref = find_roots(elastic(profile), omega, modes)
            got = find_roots(elastic(profile), omega, modes, every_dip=True)
            assert np.array_equal(np.isnan(got), np.isnan(ref))
            assert np.nanmax(np.abs(got / ref - 1)) < 1e-11


def test_continuation_runs_alongside_the_direct_newton():
    # the calls of the kernel: the direct Newton's then the continuation's, one after the
    # other, would take the longest sum of the two over the nodes that are followed; run
    # alongside, fewer (measured on the shipped layer at 40-100 Hz: 50 instead of 57), and
    # never fewer than the longest continuation itself
    start, w, gaps = _shipped_roots()
    _, followed, direct, chain = _stage_by_stage(SHIPPED, start, w, gaps)
    sequential = max(direct[~followed].max(), (direct[followed] + chain).max())
    calls = []
    determinant = tm._determinant_of
    try:
        tm._determinant_of = lambda *args: (calls.append(1), determinant(*args))[1]
        tm._followed(SHIPPED, start, w, gaps)
    finally:
        tm._determinant_of = determinant
    assert followed.sum() > 10
    assert chain.max() <= len(calls) < sequential


def test_roots_of_many_frequencies_at_once_are_each_frequency_s_own():
    # the brackets, roots and ranks of every frequency kept apart in flat arrays: the same
    # roots, bit for bit, as each frequency searched alone (6 modes wanted; and 2, where the
    # brackets are refined in rounds)
    omega = 2 * np.pi * np.array([3.0, 17.0, 41.0, 66.0, 93.0])
    for modes, every_dip in ((6, True), (2, False)):
        together = find_roots(elastic(SHIPPED), omega, modes, every_dip=every_dip)
        alone = np.column_stack([find_roots(elastic(SHIPPED), omega[i:i + 1], modes,
                                            every_dip=every_dip)[:, 0]
                                 for i in range(omega.size)])
        assert np.isfinite(together).sum() >= omega.size + 3
        assert np.array_equal(together, alone, equal_nan=True)

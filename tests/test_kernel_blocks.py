"""The layered kernel's blocks (clmfit.soil.kernel._stack_block): the nodes' frequencies found
once per run of equal values, or once per value when they are shuffled, and the nodes sorted by
the layers they need; every node's value is its own, in whatever order the nodes come."""

import math

import numpy as np

from clmfit.soil import Layer, SoilProfile
from clmfit.soil.kernel import _frequencies, surface_compliance

THREE = SoilProfile((Layer(1.5, 40e6, 1800, 0.35, 4e-4), Layer(4.0, 120e6, 1900, 0.3, 4e-4),
                     Layer(math.inf, 400e6, 2000, 0.3, 4e-4)))


def test_frequencies_of_runs_and_of_shuffled_nodes():
    runs = np.repeat([3.0, 1.0, 3.0, 2.0], [50, 10, 40, 70])
    w, inv = _frequencies(runs)
    assert w.size == 4 and np.array_equal(w[inv], runs)  # (3.0 twice: a run each)
    shuffled = np.random.default_rng(0).permutation(np.repeat(np.arange(1.0, 9.0), 3))
    w, inv = _frequencies(shuffled)
    assert w.size == 8 and np.array_equal(w[inv], shuffled)


def test_each_node_its_own_value_in_any_order():
    # rows of frequencies (runs), wavenumbers from 0 to where the top layer alone is opaque
    # (the stack below not computed there): shuffled, the same values, bit for bit
    omega = 2 * np.pi * np.arange(2.0, 101.0, 7.0)
    k = np.linspace(0.0, 40.0, 300)[None, :] * (omega[:, None] / 300.0)
    w = np.broadcast_to(omega[:, None], k.shape)
    G = surface_compliance(THREE, k, w).ravel()
    order = np.random.default_rng(1).permutation(k.size)
    assert np.array_equal(surface_compliance(THREE, k.ravel()[order], w.ravel()[order]),
                          G[order])

"""The layered remainder's rule (clmfit/soil/transfer_rest.py, ``_rest_grid``) against the
denser rule it replaced: uniform panels of 13 J0 periods with 30 nodes instead of 5 with 15,
8 nodes instead of 10 on the short graded panels, and smooth pieces from 1.4 instead of 1.6
times the slowest layer's |k_s|."""

import math

import numpy as np
import pytest

from clmfit.soil import Layer, SoilProfile, transfer_rest
from clmfit.soil.transfer import transfer_functions

BETA = 4e-4
#: The shipped layered soil (datasets/soft_over_stiff_layers.csv) and a thin stiff crust.
SOILS = {
    "shipped": SoilProfile((Layer(2.0, 50e6, 1800, 0.35, BETA),
                            Layer(math.inf, 300e6, 2000, 0.3, BETA))),
    "crust": SoilProfile((Layer(0.5, 150e6, 1900, 0.3, BETA),
                          Layer(math.inf, 100e6, 1800, 0.3, BETA))),
}
DISTANCES = [8.0, 16.0, 32.0, 64.0]
FREQ_HZ = [20.0, 60.0, 100.0]
DENSE = {"LAYERED_PANEL_PERIODS": transfer_rest.REST_PANEL_PERIODS, "SHORT_PANEL_NODES": 10,
         "LAYERED_SMOOTH_PIECES": ((1.6, 4.0, 32), (4.0, 8.0, 32))}


def test_layered_rule_integrates_the_oscillation_of_j0():
    # reference: ∫₀^T cos(tρ) dt = sin(Tρ)/ρ, the oscillation of J0(tρ) at large tρ. Where the
    # remainder is kept whole (ρ up to 3/4 of the grid's end, where its taper starts) the
    # panels of 13 periods at the grid's end have 9.75 there: 30 nodes' error on e^{iθx}
    # ~3e-14 a panel (measured 1e-14 of T over the rule); at the grid's end 1.2e-6 a panel
    # (measured 3e-7 of T). Bounds 1e-11 and 1e-6 of T
    key = transfer_rest.rest_groups(SOILS["shipped"], 2 * np.pi * np.array(FREQ_HZ))[0][1]
    t, w, rho = transfer_rest._rest_grid(*key)
    end = key[1]
    for share, bound in ((0.75, 1e-11), (1.0, 1e-6)):
        r = share * rho[-1]
        assert abs(w @ np.cos(t * r) - np.sin(end * r) / r) < bound * end


@pytest.mark.parametrize("name", sorted(SOILS))
def test_layered_rule_against_the_denser_one(name, monkeypatch):
    # reference: the same transfer functions on the rule before (every panel of five J0
    # periods at the grid's end with 15 Gauss-Legendre nodes, whose error on e^{iθx} is
    # 1.1e-6 a panel; 30 nodes on 13 periods: 1.2e-6). Measured here: < 1e-11 (shipped) and
    # 7e-8 (crust, 100 Hz) of each frequency's largest value; on the default band (1-100 Hz)
    # < 1.5e-7 on both; bound 1e-6
    soil = SOILS[name]
    transfer_rest.clear_rule_caches()
    try:
        new = transfer_functions(soil, DISTANCES, 1.2, FREQ_HZ).H
        for attr, value in DENSE.items():
            monkeypatch.setattr(transfer_rest, attr, value)
        transfer_rest.clear_rule_caches()
        old = transfer_functions(soil, DISTANCES, 1.2, FREQ_HZ).H
    finally:
        transfer_rest.clear_rule_caches()
    scale = np.abs(old).reshape(len(FREQ_HZ), -1).max(axis=1)
    move = np.abs(new - old).reshape(len(FREQ_HZ), -1).max(axis=1)
    assert np.all(move < 1e-6 * scale), move / scale

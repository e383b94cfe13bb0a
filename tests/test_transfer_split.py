"""The split of a layered remainder's smooth pieces (clmfit/soil/transfer_split.py) against the
rule without it: the same J0 integrals over the whole rule, on the whole radial grid."""

import math

import numpy as np
from scipy import special

from clmfit.soil import Layer, SoilProfile, transfer_rest, transfer_split
from clmfit.soil.transfer_modes import guided_poles

#: The shipped layered soil (datasets/soft_over_stiff_layers.csv): 2 m of 50 MPa on 300 MPa.
SHIPPED = SoilProfile((Layer(2.0, 50e6, 1800, 0.35, 4e-4), Layer(math.inf, 300e6, 2000, 0.3, 4e-4)))
FREQ_HZ = np.array([5.0, 20.0, 50.0, 100.0])


def _clear():
    transfer_rest.clear_rule_caches()


def _rest_values(profile, freq_hz):
    """The remainder at ρ = κ r on its whole radial grid, (nf, radii), and the grid's rule."""
    omega = 2 * np.pi * freq_hz
    table = transfer_rest._RestTable(profile, omega, guided_poles(profile, freq_hz))
    rho = np.arange(0.0, float(table.rho_end.min()), 0.05)
    i = np.arange(freq_hz.size)[:, None]
    return table(i, rho[None, :] / table.kappa[:, None])


def test_split_against_the_whole_rule(monkeypatch):
    # reference: each piece's J0 integral on every node of the rule, at every radius (the
    # rule as it is without the split, SPLIT_GAIN = 0). The split's errors: the weight's
    # leftovers ½erfc(5) ≈ 8e-13, its transform beyond ρ_s (e^{−σ²ρ_s²/4} = e^{−100}) and the
    # second end term beyond ρ_s (~7/(t ρ_s) of the first, itself small: the remainder
    # decays like k⁻⁶ to the rule's end): measured ≤ 1e-9 of each frequency's largest
    # value; bound 1e-7
    _clear()
    try:
        key = transfer_rest.rest_groups(SHIPPED, 2 * np.pi * FREQ_HZ)[0][1]
        assert transfer_rest._split(key) is not None  # (the split is in use here)
        t = transfer_rest._rest_grid(*key)[0]
        assert transfer_rest._bessel_matrix(*key).shape[0] < 0.5 * t.size
        split = _rest_values(SHIPPED, FREQ_HZ)
        monkeypatch.setattr(transfer_split, "SPLIT_GAIN", 0.0)
        _clear()
        assert transfer_rest._split(key) is None
        whole = _rest_values(SHIPPED, FREQ_HZ)
    finally:
        _clear()
    scale = np.abs(whole).max(axis=1)
    assert np.all(np.abs(split - whole).max(axis=1) < 1e-7 * scale)


def test_a_half_space_rule_is_not_split():
    key = transfer_rest.rest_grid_key(SoilProfile.homogeneous(160e6, 1600, 0.3, 4e-4),
                                      2 * np.pi * FREQ_HZ)
    assert transfer_rest._split(key) is None


def test_end_terms_against_scipy_quad():
    # the leading end term [g J1(tρ)/ρ] of ∫ g(t) J0(tρ) dt for a g that starts smoothly
    # (the weight 1 − s) and stops at t = 3: against the integral by adaptive quadrature, at
    # radii where the weight's transform is negligible; the next term, ~(g/t)'/(g ρ) of it,
    # is 0.4 % of it here (measured), bound 2 %
    from scipy import integrate

    s = transfer_split.Split(1.5, 0.2, 20.0 / 0.2)

    def g(t):
        return 0.5 * special.erfc((s.t_c - t) / s.sigma) / (1 + t * t)

    for rho in (120.0, 200.0):
        exact = integrate.quad(lambda t, r=rho: g(t) * special.j0(t * r), 0.5, 3.0,
                               limit=2000, epsabs=1e-14)[0]
        lead = g(3.0) * special.j1(3.0 * rho) / rho
        assert abs(exact - lead) < 0.02 * abs(lead)


def test_short_graded_panels_against_fifteen_nodes(monkeypatch):
    # a layered rule's graded panels shorter than a quarter of its fine ones take 8
    # Gauss-Legendre nodes instead of 15 (error 3^-16 ≈ 2e-8 on a panel [w, 4w] from a
    # branch point): the remainder against the rule with 15 everywhere; measured ≤ 6e-13 of
    # each frequency's largest value; bound 1e-10
    _clear()
    try:
        key = transfer_rest.rest_groups(SHIPPED, 2 * np.pi * FREQ_HZ)[0][1]
        fewer = transfer_rest._rest_grid(*key)[0].size
        short = _rest_values(SHIPPED, FREQ_HZ)
        monkeypatch.setattr(transfer_rest, "SHORT_PANEL_NODES", 15)
        _clear()
        assert transfer_rest._rest_grid(*key)[0].size > fewer
        full = _rest_values(SHIPPED, FREQ_HZ)
    finally:
        _clear()
    scale = np.abs(full).max(axis=1)
    assert np.all(np.abs(short - full).max(axis=1) < 1e-10 * scale)


def test_short_grids_split_with_a_wider_weight(monkeypatch):
    # the low frequencies' groups (their radial grids reach 470 m: ρ_end = 16 and 49) take a
    # weight wide enough that ρ_s = 20/σ is within half their grid; against their whole
    # rules: measured ≤ 6e-9 of each frequency's largest value (1 Hz, σ = 2.4; 1e-14 at 2-3
    # Hz, σ = 0.81); bound 1e-7, as the split's
    freq = np.array([1.0, 2.0, 3.0])
    omega = 2 * np.pi * freq

    def values():
        table = transfer_rest._RestTable(SHIPPED, omega, guided_poles(SHIPPED, freq), 470.0)
        rho = np.arange(0.0, float(table.rho_end.min()), 0.05)
        return table(np.arange(freq.size)[:, None], rho[None, :] / table.kappa[:, None])

    _clear()
    try:
        splits = [transfer_rest._split(key)
                  for _, key in transfer_rest.rest_groups(SHIPPED, omega, 470.0)]
        slow = transfer_rest._slowness(SHIPPED, omega)
        assert sum(s.sigma > 1.01 * transfer_split.SPLIT_WIDTH * slow for s in splits) == 2
        split = values()
        monkeypatch.setattr(transfer_split, "SPLIT_GAIN", 0.0)
        _clear()
        whole = values()
    finally:
        _clear()
    scale = np.abs(whole).max(axis=1)
    assert np.all(np.abs(split - whole).max(axis=1) < 1e-7 * scale)

"""Rigid foundations (clmfit.soil.rigid) against published formulas, limits and bounds.

References
----------
- Gazetas (1991), as collected in NIST GCR 12-917-21 (2012), Table 2-2a: a rigid surface
  foundation 2L × 2B (L ≥ B, half-sides) on a half-space has the static vertical stiffness
  K = 2GL/(1 − ν) · (0.73 + 1.54 (B/L)^0.75).
- Pais & Kausel (1988), "Approximate formulas for dynamic stiffnesses of rigid foundations",
  Soil Dyn. Earthq. Eng. 7(4): K = GB/(1 − ν) · (3.1 (L/B)^0.75 + 1.6).
- The rigid disc of radius R (Boussinesq; Sneddon): K = 4GR/(1 − ν); its equal-area disc.
- Lysmer's analogue (Lysmer & Richart 1966): the rigid disc as a spring 4GR/(1 − ν) and a
  dashpot 3.4 R² √(ρG)/(1 − ν), good at low a₀ = ωR/c_s.
- The mean settlement of a uniformly loaded flexible square of side s, w̄ = I q s (1 − ν²)/E
  with I = (4/π)(ln(1 + √2) − (√2 − 1)/3) = 0.9464 (integrating the corner formula).

The fitted formulas are accurate to a few per cent; "within the spread those formulas have
between themselves" is the tolerance of the stiffness checks.
"""

import math

import numpy as np
import pytest

from clmfit.soil import FoundationGeometry, Layer, SoilProfile, foundation_spectra
from clmfit.soil.foundations import FoundationRow
from clmfit.soil.rigid import rigid_pressure
from clmfit.soil.sub_patches import lattice, richardson

E, RHO, NU = 160e6, 1600.0, 0.30
G = E / (2 * (1 + NU))


def _quiet_soil():
    # Almost no material damping: the imaginary part is radiation only.
    return SoilProfile((Layer(math.inf, E, RHO, NU, xi=1e-4),), "hysteretic")


def _static_stiffness(a, b, cells_across):
    """Static rigid stiffness [G·(short half-side)/(1 − ν)] of an a × b footprint on the
    lattice alone (the static kernel c/(2πρ), c = 1), with cells_across sub-patches across
    its short side."""
    short = min(a, b)
    mx, my = round(cells_across * a / short), round(cells_across * b / short)
    lat = lattice(a, b, mx, my, 10.0 * max(a, b), 1)
    _, compliance = rigid_pressure(lat, np.array([1.0]), np.zeros((1, mx, my)))
    return 1.0 / compliance[0].real / (short / 2)


def _formulas(a, b):
    """(Gazetas, Pais & Kausel, equal-area disc) in units of G·B/(1 − ν), B the short half-side."""
    L, B = max(a, b) / 2, min(a, b) / 2
    gazetas = 2 * L * (0.73 + 1.54 * (B / L) ** 0.75) / B
    pais_kausel = 3.1 * (L / B) ** 0.75 + 1.6
    disc = 4 * math.sqrt(a * b / math.pi) / B
    return gazetas, pais_kausel, disc


def test_sub_patch_refinement_converges_at_the_stated_rates():
    # Uniform sub-patches, piecewise-constant pressure: the d^(-1/2) edge pressure makes the
    # error fall like h^1 (measured ratios of successive differences 2^0.83…2^0.90, tending
    # to 2^1); one Richardson step (order 1) leaves an h^(3/2) error (measured 2^1.6 on the
    # last meshes); the second step (order 3/2) agrees to 1e-4 from meshes 4…16 and 8…32.
    k = np.array([_static_stiffness(1.0, 1.0, n) for n in (4, 8, 16, 32)])
    d = np.diff(k)
    raw_rate = np.log2(d[:-1] / d[1:])
    assert np.all((raw_rate > 0.75) & (raw_rate < 1.05)), raw_rate
    once = 2 * k[1:] - k[:-1]
    assert math.log2((once[1] - once[0]) / (once[2] - once[1])) > 1.3
    twice = [richardson(k[:3]), richardson(k[1:])]
    assert twice[1] == pytest.approx(twice[0], rel=2e-4)
    # The raw sequence rises monotonically (the Galerkin compliance is an upper bound).
    assert np.all(d > 0)


@pytest.mark.parametrize(("a", "b"), [(1.0, 1.0), (1.0, 2.0)])
def test_static_stiffness_of_a_rigid_square_and_rectangle_is_within_the_formulas(a, b):
    # The whole solver at 0.01 Hz (Rayleigh wavelength 20 km: static to 1e-6).
    geometry = FoundationRow(spacing_m=3 * max(a, b), n=1, patch_x_m=a, patch_y_m=b,
                           foundation="rigid")
    X0 = foundation_spectra(_quiet_soil(), geometry, [0.01, 0.02]).at(0)[0]
    k = 1.0 / X0.real * (1 - NU) / (G * min(a, b) / 2)
    gazetas, pais_kausel, disc = _formulas(a, b)
    lo, hi = min(gazetas, pais_kausel, disc), max(gazetas, pais_kausel, disc)
    assert lo <= k <= hi, (k, gazetas, pais_kausel, disc)
    # And it is the converged lattice value (square 4.610, 1 × 2 rectangle 6.684).
    assert k == pytest.approx(richardson([_static_stiffness(a, b, n) for n in (8, 16, 32)]),
                              rel=3e-3)


def test_rigid_is_stiffer_than_the_flexible_mean_by_the_reference_ratio():
    # Static: X_flexible / X_rigid of a square. The uniform pressure is admissible in the
    # rigid problem's complementary energy, so the ratio is > 1. Reference: the flexible
    # square's mean settlement factor I_f = 0.9464 against the rigid one's, I_r = 4/k for a
    # stiffness K = k·G(s/2)/(1 − ν) (w = P/K, P = q s², G = E/(2(1 + ν))), k from Gazetas
    # (lower) and Pais & Kausel (upper): I_f·k/4 = 1.074…1.112 (the disc's exact ratio is
    # 32/(3π²) = 1.081).
    side = 0.5
    rigid = FoundationRow(spacing_m=3.0, n=1, patch_x_m=side, patch_y_m=side, foundation="rigid")
    flexible = FoundationGeometry(spacing_m=3.0, n=1, patch_x_m=side, patch_y_m=side)
    freq = [0.01, 5.0, 10.0, 20.0]
    Xr = foundation_spectra(_quiet_soil(), rigid, freq).at(0)
    Xf = foundation_spectra(_quiet_soil(), flexible, freq).at(0)
    ratio = np.abs(Xf) / np.abs(Xr)
    gazetas, pais_kausel, _ = _formulas(side, side)
    flexible_factor = 4 / math.pi * (math.log(1 + math.sqrt(2)) - (math.sqrt(2) - 1) / 3)
    lo, hi = flexible_factor * gazetas / 4, flexible_factor * pais_kausel / 4
    assert lo <= ratio[0] <= hi, (ratio[0], lo, hi)
    # At low a0 (≤ 0.18 here) the dynamic ratio stays within 0.5 % of the static one.
    assert np.all(np.abs(ratio / ratio[0] - 1) < 5e-3), ratio


def test_dynamic_compliance_follows_lysmers_analogue_at_low_a0():
    # A rigid square (side s) against Lysmer's disc of equal area, a0 = ωR/c_s ≤ 0.36: the
    # square is 2.1 % stiffer statically than its equal-area disc (4.610 against 4.514, see
    # above) and its spring softens by 1.6 % up to a0 = 0.36; the dashpot is within 3.5 %.
    side = 0.5
    R = side / math.sqrt(math.pi)
    geometry = FoundationRow(spacing_m=3.0, n=1, patch_x_m=side, patch_y_m=side, foundation="rigid")
    freq = np.array([5.0, 10.0, 20.0, 30.0, 40.0])
    Z = 1.0 / foundation_spectra(_quiet_soil(), geometry, freq).at(0)
    spring = 4 * G * R / (1 - NU)
    dashpot = 3.4 * R**2 * math.sqrt(RHO * G) / (1 - NU)
    a0 = 2 * np.pi * freq * R / math.sqrt(G / RHO)
    assert a0[-1] == pytest.approx(0.36, abs=0.01)
    assert np.all(np.abs(Z.real / spring - 1) < 0.03), Z.real / spring
    # Material damping ξ = 1e-4 adds 2ξK/ω, below 0.4 % of the dashpot's ωC from 5 Hz.
    assert np.all(np.abs(Z.imag / (2 * np.pi * freq * dashpot) - 1) < 0.05)


SOIL = SoilProfile.homogeneous(160e6, 1600.0, 0.30, 4e-4)


def test_far_foundations_see_the_same_field_rigid_or_flexible():
    # Far apart, a foundation's pressure distribution matters only through its wavenumber
    # content at the Rayleigh wavenumber k_R: X_j(rigid)/X_j(flexible) − 1 ~ (k_R ℓ)² with ℓ
    # the footprint's size (its pressure moments). So |j| ≥ 5 agree within 1 % while k_R·a/2
    # ≤ 0.2 (≤ 50 Hz here, measured 0.7 %), and the difference grows like f² (10 → 20 Hz:
    # ×3.6 measured), reaching 3 % at 100 Hz where k_R·b/2 = 0.7.
    freq = np.array([10.0, 20.0, 50.0])
    flexible = foundation_spectra(SOIL, FoundationGeometry(), freq)
    rigid = foundation_spectra(SOIL, FoundationRow(foundation="rigid"), freq)
    far = np.abs(flexible.j) >= 5
    dev = np.max(np.abs(rigid.X[:, far] / flexible.X[:, far] - 1), axis=1)
    assert np.all(dev < 0.01), dev
    assert 2.5 < dev[1] / dev[0] < 6.0, dev


def test_centre_receiver_is_boussinesq_at_the_centres():
    # Static displacement at the centre of foundation j under the uniform pressure on
    # foundation 0: the corner formula (tests/test_soil_static.py), independent of the code.
    from test_soil_static import boussinesq_rectangle

    spectra = foundation_spectra(SOIL, FoundationRow(receiver="centre"), [0.01, 0.02])
    x = np.arange(21) * 0.6
    expected = boussinesq_rectangle(x, 0.0, 0.25, 0.40)
    assert np.allclose(spectra.X[0, 20:].real, expected, rtol=1e-4, atol=0)


def test_a_rigid_foundation_moves_as_a_whole_whatever_the_receiver():
    freq = [10.0, 20.0]
    mean = foundation_spectra(SOIL, FoundationRow(foundation="rigid"), freq)
    centre = foundation_spectra(SOIL, FoundationRow(foundation="rigid", receiver="centre"),
                                freq)
    assert np.array_equal(mean.X, centre.X)
    assert centre.metadata["receiver"] == "centre" and "rigid" in centre.metadata["load"]


def test_welded_row_reduced_by_symmetry_matches_the_full_system():
    # Static (c = 1, no smooth field), 5 foundations of 4 x 6 sub-patches: the welded system
    # assembled here with every sub-patch of every foundation, translation, pitch and roll
    # free, no symmetry used, against the half-footprint, j >= 0 reduction of the module.
    from clmfit.soil.rect_static import pair_mean_inverse_distance
    from clmfit.soil.welded import welded_correction

    a, b, mx, my, s, n = 0.25, 0.40, 4, 6, 0.35, 2
    hx, hy = a / mx, b / my
    delta = welded_correction(a, b, mx, my, s, n, np.array([1.0 + 0j]),
                              lambda rho: np.zeros((1, *np.shape(rho))))[0]
    X, Y = (v.ravel() for v in np.meshgrid((np.arange(mx) + 0.5) * hx - a / 2,
                                           (np.arange(my) + 0.5) * hy - b / 2, indexing="ij"))
    m, count = X.size, 2 * n + 1
    px = (np.arange(-n, n + 1)[:, None] * s + X[None, :]).ravel()
    py = np.tile(Y, count)
    C = pair_mean_inverse_distance(px[:, None] - px, py[:, None] - py, hx, hy) / (2 * np.pi)
    K = np.zeros((count * m + 3 * count,) * 2)
    K[:count * m, :count * m] = C
    for k in range(count * m):
        body = k // m
        for r, arm in enumerate((1.0, X[k % m], Y[k % m])):
            K[k, count * m + r * count + body] = -arm
            K[count * m + r * count + body, k] = arm
    rhs = np.zeros(K.shape[0])
    rhs[count * m + n] = 1.0
    welded = np.linalg.solve(K, rhs)[count * m + n:count * m + count]
    own = C[n * m:(n + 1) * m, n * m:(n + 1) * m]
    f = np.linalg.solve(own, np.ones(m))
    f /= f.sum()
    free = [f @ C[(n + j) * m:(n + j + 1) * m, n * m:(n + 1) * m] @ f for j in range(n + 1)]
    np.testing.assert_allclose(delta.real, welded - free, rtol=1e-9, atol=1e-15)
    assert np.all(delta.imag == 0)


def test_welded_interaction_is_small_and_fades_with_the_pitch():
    # Massless free bodies scatter only self-equilibrated pressures, whose static field falls
    # like r^-3 (no force, no moment by symmetry about their centre): a scattered field back
    # at foundation 0 falls like pitch^-6. Measured 9e-5 of X_0 at a 0.6 m pitch and 2^-5.9
    # times that at 1.2 m (static, c = 1).
    from clmfit.soil.welded import welded_correction

    def relative(pitch):
        c = np.array([1.0 + 0j])
        d = welded_correction(0.25, 0.40, 4, 6, pitch, 3, c,
                              lambda rho: np.zeros((1, *np.shape(rho))))[0]
        _, x0 = rigid_pressure(lattice(0.25, 0.40, 4, 6, pitch, 1), c, np.zeros((1, 4, 6)))
        return np.max(np.abs(d)) / abs(x0[0])

    near, far = relative(0.6), relative(1.2)
    assert 1e-5 < near < 1e-3, near
    assert 2.0**-6.5 < far / near < 2.0**-5.5, far / near

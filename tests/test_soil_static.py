"""Static limit of the soil solver against the Boussinesq corner formula (docs/design.md).

Reference: the displacement of a uniformly loaded rectangle a×b is, by superposition of the
corner formula w = (1 − ν²)q/(πE)·[A asinh(B/A) + B asinh(A/B)], the closed form below; its mean
over a receiving patch is taken by a 200×200-node Gauss–Legendre rule (checked against scipy's
dblquad and against 400×400 nodes), independently of the solver's wavenumber integral and of its
space-domain quadratures. At 0.01 Hz the Rayleigh wavelength of
the test soil is 18 km, so the dynamic correction over 3 m is below 1e-4.
"""

import numpy as np
import pytest
from scipy import integrate

from clmfit.soil import FoundationGeometry, SoilProfile, foundation_spectra

E, RHO, NU = 160e6, 1600.0, 0.30


def _corner_sum(X, Y):
    """X asinh(Y/|X|) + Y asinh(X/|Y|): ∂²/∂X∂Y of it is 1/√(X² + Y²)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = np.where(X == 0, 0.0, X * np.arcsinh(Y / np.abs(X)))
        t2 = np.where(Y == 0, 0.0, Y * np.arcsinh(X / np.abs(Y)))
    return t1 + t2


def boussinesq_rectangle(x, y, a, b, force=1.0):
    """Static surface displacement at (x, y) under force spread uniformly on [±a/2]×[±b/2]."""
    c = (1 - NU**2) * force / (a * b) / (np.pi * E)
    total = 0.0
    for xc, sx in ((a / 2, 1), (-a / 2, -1)):
        for yc, sy in ((b / 2, 1), (-b / 2, -1)):
            total += sx * sy * _corner_sum(xc - x, yc - y)
    return c * total


def mean_over_patch(xj, a, b, n=200):
    t, w = np.polynomial.legendre.leggauss(n)
    x, y = xj + 0.5 * a * t, 0.5 * b * t
    field = boussinesq_rectangle(x[:, None], y[None, :], a, b)
    return 0.25 * (w @ field @ w)


def test_reference_mean_is_converged():
    a, b = 0.25, 0.40
    v, _ = integrate.dblquad(lambda y, x: boussinesq_rectangle(x, y, a, b),
                             0.6 - a / 2, 0.6 + a / 2, -b / 2, b / 2, epsabs=0, epsrel=1e-9)
    assert mean_over_patch(0.6, a, b) == pytest.approx(v / (a * b), rel=1e-8)
    # On the loaded patch the field has x·log x edges: check the rule against twice its nodes.
    assert mean_over_patch(0.0, a, b) == pytest.approx(mean_over_patch(0.0, a, b, 400), rel=1e-6)


def test_corner_formula_reproduces_point_load():
    # Sanity of the reference itself: far away a small patch acts as a point load.
    r = 5.0
    w = boussinesq_rectangle(r, 0.0, 0.01, 0.01)
    assert w == pytest.approx((1 - NU**2) / (np.pi * E * r), rel=1e-6)


@pytest.mark.parametrize("patch", [(0.25, 0.40), (0.30, 1.30)])
def test_static_limit_matches_boussinesq(patch):
    a, b = patch
    geometry = FoundationGeometry(spacing_m=0.6, n=5, patch_x_m=a, patch_y_m=b)
    s = foundation_spectra(SoilProfile.homogeneous(E, RHO, NU, 4e-4), geometry, [0.01])
    for j in (0, 1, 5):
        ref = mean_over_patch(j * 0.6, a, b)
        # 0.5 % is the bound; the solver agrees to about 1e-5.
        assert abs(s.at(j)[0] - ref) <= 5e-3 * ref, j
        assert s.at(-j)[0] == s.at(j)[0]

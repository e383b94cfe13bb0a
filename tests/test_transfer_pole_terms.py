"""The pole terms subtracted from a layered soil's remainder (clmfit.soil.transfer_rest.
_pole_terms), over one denominator, against the three terms of its definition summed in
exact rational arithmetic (fractions.Fraction, the floats' own values)."""

from fractions import Fraction

import numpy as np

from clmfit.soil.transfer_rest import _pole_terms


def _exact(k, kR, A):
    """A k [1/(k² − k_R²) − 1/(k² + |k_R|²) − (k_R² + |k_R|²)/(k² + |k_R|²)²], exactly."""
    def c(z):
        return (Fraction(z.real), Fraction(z.imag))

    def mul(x, y):
        return (x[0] * y[0] - x[1] * y[1], x[0] * y[1] + x[1] * y[0])

    def inv(x):
        n = x[0] * x[0] + x[1] * x[1]
        return (x[0] / n, -x[1] / n)

    kk, r, a = Fraction(k), c(kR), c(A)
    r2 = mul(r, r)
    b = r[0] * r[0] + r[1] * r[1]
    u = kk * kk + b
    pole = inv((kk * kk - r2[0], -r2[1]))
    total = (pole[0] - 1 / u - (r2[0] + b) / (u * u), pole[1] - r2[1] / (u * u))
    out = mul(a, (kk * total[0], kk * total[1]))
    return complex(float(out[0]), float(out[1]))


def test_pole_terms_against_their_definition_in_exact_arithmetic():
    # a damped guided pole (k_R = 2.1 − 0.15i 1/m) and one nearly undamped, from k = 0 to far
    # beyond the pole (k = 1000 |k_R|, where the three terms cancel to 1e-12 of each): within
    # 1e-13 of the exact value at every k (measured: at most 32 ulp, next to the undamped
    # pole, where k² − k_R² is ill-conditioned; the three terms summed in floats are 1e11 ulp
    # off at the far end)
    for kR, A in ((2.1 - 0.15j, 0.3 + 0.7j), (0.8 - 1e-4j, -1.2 + 0.05j)):
        k = np.concatenate([np.linspace(0.0, 3.0 * abs(kR), 41),
                            abs(kR) * np.geomspace(3.0, 1e3, 20)])
        got = _pole_terms(k, np.complex128(kR), np.complex128(A))
        ref = np.array([_exact(x, kR, A) for x in k])
        assert np.all(np.abs(got - ref) <= 1e-13 * np.abs(ref))

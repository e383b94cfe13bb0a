"""The body-wave remainder of the transfer functions (term 4 of :mod:`clmfit.soil.transfer`).

rest(k) = k G − the closed-form terms (static, 1/k², Rayleigh pole), integrated against J0 on a
scaled radial grid ρ = |k_s| r by fixed Gauss–Legendre panels in t = k/|k_s| (the J0 matrix is
shared by every frequency), and kept as one cubic B-spline in ρ per frequency; with the Rayleigh
pole (k_R, A) and the large-argument expansions' coefficients that the closed-form terms use.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy import special

from clmfit.soil.geometry import _interval_polynomials, bspline_coefficients, gauss_legendre
from clmfit.soil.kernel import _homogeneous, asymptote, materials, second_asymptote
from clmfit.soil.profile import SoilProfile
from clmfit.soil.wavenumber import rayleigh_speed_ratio

#: The body-wave remainder is integrated out to this many shear wavelengths (see the module
#: docstring) and tapered to zero over the last quarter of it.
REST_WAVELENGTHS = 30.0


#: End of the remainder's integral, in units of |k_s| (its tail decays like k⁻³).
REST_T_END = 10.0


#: Periods of J0(k r) at the grid's end per Gauss–Legendre panel of 15 nodes: the rule's
#: error bound on e^{iθx} over a panel, 2^31 (15!)⁴/(31 (30!)³) (θ/2)^30, is 8e-6 for five
#: periods (θ = 10π); against two periods, the transfer functions change by 2e-8 of their
#: peak (measured on the default run).
REST_PANEL_PERIODS = 5.0


#: Ratio of the widths of the panels graded towards the branch points: a panel [w, 4w] from
#: a branch point is within a Bernstein ellipse of ρ = 3 (error ~3^−30 with 15 nodes).
REST_GRADING = 4.0


#: Radial grid points per shear wavelength (cubic B-spline error ~ (2π/n)⁴/384 ≈ 1e-5).
GRID_PER_WAVELENGTH = 24


#: a_k(0), k < 9, of the large-argument expansions H₀⁽²⁾(z) ~ √(2/πz) e^{−i(z − π/4)} Σ a_k (−i/z)^k
#: and H₀⁽¹⁾(z) ~ √(2/πz) e^{i(z − π/4)} Σ a_k (i/z)^k (J0 its real part for real z).
ASYMPTOTIC_COEFFICIENTS = tuple(math.prod(-((2 * j - 1) ** 2) / (8.0 * j) for j in range(1, k + 1))
                             for k in range(9))



def rayleigh_pole(profile: SoilProfile, omega: float):
    """(k_R, A) of the homogeneous half-space at ω: the complex Rayleigh wavenumber [1/m] and
    A = 2 k_R Res_{k_R} G [m²/N], so that k G ≈ A/(2(k − k_R)) near the pole.

    Parameters
    ----------
    profile : SoilProfile
        A homogeneous half-space.
    omega : float
        Angular frequency [rad/s].

    Returns
    -------
    k_R : complex
        The Rayleigh wavenumber [1/m].
    A : complex
        2 k_R times the residue of G [m²/N].
    """
    kR, A = rayleigh_poles(profile, np.array([omega], dtype=float))
    return kR.item(), A.item()


def rayleigh_poles(profile: SoilProfile, omega):
    """:func:`rayleigh_pole` at every ω of the array ``omega`` [rad/s]: arrays (k_R, A).

    Parameters
    ----------
    profile : SoilProfile
        A homogeneous half-space.
    omega : numpy.ndarray, shape (nf,)
        Angular frequencies [rad/s].

    Returns
    -------
    k_R, A : numpy.ndarray of complex, shape (nf,)
        Rayleigh wavenumbers [1/m] and 2 k_R Res G [m²/N].
    """
    mu, ks2, kp2 = materials(profile, omega)[0]
    ks = np.sqrt(ks2)
    k = ks / rayleigh_speed_ratio(profile.layers[0].nu)
    vp, vs = np.sqrt(k * k - kp2), np.sqrt(k * k - ks2)
    dF = 8 * k * (2 * k * k - ks2) - 8 * k * vp * vs - 4 * k**3 * (vs / vp + vp / vs)
    return k, 2 * k * (-ks2 * vp / (mu * dF))


def _pole_terms(k, kR, A):
    """A k [1/(k² − k_R²) − 1/(k² + κ_R²)] at real wavenumbers k, κ_R = |k_R|."""
    k2 = k * k
    return A * k * (1.0 / (k2 - kR * kR) - 1.0 / (k2 + abs(kR) ** 2))


class _RestTable:
    """The body-wave remainder rest(ρ) of every frequency as a cubic B-spline in ρ = |k_s| r."""

    def __init__(self, profile: SoilProfile, omega):
        mu, ks2, kp2 = (m[:, None] for m in materials(profile, omega)[0])
        self.kappa = np.abs(np.sqrt(ks2[:, 0]))
        kappa = self.kappa[:, None]
        width = float(np.min(np.abs(np.sqrt(ks2).imag) / kappa))
        grid = (round(width, 12), float(np.sqrt(np.abs(kp2[0, 0] / ks2[0, 0]))))
        t, w, rho = _rest_grid(*grid)
        self.d_rho = rho[1]
        self.rho_end = rho[-1]
        c = asymptote(profile, omega)[:, None]
        c2 = second_asymptote(ks2, kp2)
        kR, A = rayleigh_poles(profile, omega)

        def remainder(t):
            k = t[None, :] * kappa
            rem = k * _homogeneous(k, mu, ks2, kp2)
            q = 1.0 / np.sqrt(k * k + kappa**2)
            rem -= c * k * q * (1.0 + _second_coefficient(c2, kappa) * q * q)
            rem -= _pole_terms(k, kR[:, None], A[:, None])
            return rem

        # where it is smooth (t > REST_SMOOTH_FROM), by Chebyshev interpolation
        near, pieces = _smooth_pieces(*grid)
        rem = np.empty((omega.size, t.size), dtype=complex)
        rem[:, :near] = remainder(t[:near])
        for nodes, columns, matrix in pieces:
            rem[:, columns] = remainder(nodes) @ matrix.T
        V = (w * rem) * (kappa / (2 * np.pi))  # dk = |k_s| dt
        # (rho, 2 nf): real, then imaginary parts
        values = _bessel_matrix(*grid).T @ np.concatenate([V.real, V.imag]).T
        values *= _taper(rho / self.rho_end)[:, None]
        poly = _interval_polynomials(bspline_coefficients(values))
        nf = omega.size
        self.intervals = poly.shape[0]
        # p-th power-basis coefficient of interval j at frequency i: self.poly[p][i·intervals + j]
        self.poly = [np.ascontiguousarray((poly[:, p, :nf] + 1j * poly[:, p, nf:]).T).ravel()
                     for p in range(4)]

    def __call__(self, i, r) -> np.ndarray:
        """rest at the distances r [m] for the frequencies i (an index or an index array of
        shape (n, 1, ...) broadcasting against r) [m/N].
        """
        rho = self.kappa[i] * r
        s = np.minimum(rho, self.rho_end) / self.d_rho
        j = np.minimum(s.astype(np.intp), self.intervals - 1)
        t = s - j
        j += np.asarray(i) * self.intervals
        p0, p1, p2, p3 = (np.take(c, j) for c in self.poly)
        out = ((p3 * t + p2) * t + p1) * t + p0
        out[rho >= self.rho_end] = 0.0
        return out


def _second_coefficient(c2ks2, kappa):
    """C of the term c C k/(k² + κ²)^{3/2}: with c k/√(k² + κ²) for the static one, the 1/k²
    term of k G is c (C − κ²/2)/k², which must be c c₂k_s² [1/m²].
    """
    return c2ks2 + 0.5 * kappa * kappa


def _taper(s):
    """1 up to s = 3/4, a cos² roll-off to 0 at s = 1."""
    u = np.clip((s - 0.75) / 0.25, 0.0, 1.0)
    return np.cos(0.5 * np.pi * u) ** 2


@functools.lru_cache(maxsize=8)
def _rest_grid(width: float, tp: float):
    """Nodes t, weights w of the remainder's rule on [0, REST_T_END], and the radial grid ρ.

    Uniform panels of one J0 period at the grid's end, plus panels graded geometrically
    towards the branch points t = k_p/|k_s| and 1, from the damping's width ``width`` up.
    """
    rho_end = 2 * np.pi * REST_WAVELENGTHS
    panel = REST_PANEL_PERIODS * 2 * np.pi / rho_end
    edges = [np.arange(0.0, REST_T_END, panel), [REST_T_END]]
    w0 = max(width, 1e-6)
    for centre in (tp, 1.0):
        steps = w0 * REST_GRADING ** np.arange(0, math.ceil(math.log(panel / w0, REST_GRADING)) + 1)
        edges += [[centre], centre - steps, centre + steps]
    e = np.unique(np.concatenate(edges))
    e = e[(e >= 0) & (e <= REST_T_END)]
    g, gw = gauss_legendre(15)
    half = 0.5 * np.diff(e)
    mid = 0.5 * (e[1:] + e[:-1])
    t = (mid[:, None] + half[:, None] * g[None, :]).ravel()
    w = (half[:, None] * gw[None, :]).ravel()
    d_rho = 2 * np.pi / GRID_PER_WAVELENGTH
    rho = np.arange(math.ceil(rho_end / d_rho) + 1) * d_rho
    return t, w, rho


#: Beyond t = REST_SMOOTH_FROM the remainder's integrand is smooth (its nearest
#: singularity, the branch point t = 1, is one unit away): it is evaluated at Chebyshev
#: nodes of the pieces (lo, hi, nodes) and interpolated to the rule's nodes (error
#: ~(2 + √3)^−24 ≈ 2e-14 of its size there, the singularity at t = 1 being as far from
#: each piece as its length).
REST_SMOOTH_FROM = 2.0
REST_SMOOTH_PIECES = ((2.0, 4.0, 24), (4.0, 10.0, 24))


@functools.lru_cache(maxsize=4)
def _smooth_pieces(width: float, tp: float):
    """The number of the rule's nodes before REST_SMOOTH_FROM, and for each piece of
    REST_SMOOTH_PIECES its Chebyshev nodes, the rule's nodes in it (a slice) and the
    interpolation matrix from the former to the latter.
    """
    t = _rest_grid(width, tp)[0]
    pieces = []
    for lo, hi, n in REST_SMOOTH_PIECES:
        theta = np.pi * (np.arange(n) + 0.5) / n
        nodes = 0.5 * (lo + hi) - 0.5 * (hi - lo) * np.cos(theta)
        a, b = np.searchsorted(t, [lo, hi], side="right")
        pieces.append((nodes, slice(int(a), int(b)), _barycentric(nodes, theta, t[a:b])))
    return int(np.searchsorted(t, REST_SMOOTH_FROM, side="right")), tuple(pieces)


def _barycentric(nodes, theta, x):
    """Interpolation matrix (x.size × nodes.size) from the Chebyshev nodes of the first
    kind ``nodes`` (angles ``theta``) to the points x (barycentric formula).
    """
    weight = (-1.0) ** np.arange(nodes.size) * np.sin(theta)
    diff = x[:, None] - nodes[None, :]
    exact = diff == 0
    diff[exact] = 1.0
    M = weight[None, :] / diff
    M /= M.sum(axis=1, keepdims=True)
    hit = exact.any(axis=1)
    M[hit] = exact[hit].astype(float)
    return M


@functools.lru_cache(maxsize=4)
def _bessel_matrix(width: float, tp: float) -> np.ndarray:
    """J0(t_i ρ_j) of the remainder's rule (read-only, shared by every frequency)."""
    t, _, rho = _rest_grid(width, tp)
    J = bessel_j0_grid(t, rho[1], rho.size)
    J.setflags(write=False)
    return J


#: Above this argument, :func:`bessel_j0_grid` uses the large-argument expansion.
J0_ASYMPTOTIC = 50.0
#: Rows of :func:`bessel_j0_grid` done at once (their arrays stay in the cache).
J0_BLOCK = 32


def bessel_j0_grid(t, step: float, count: int) -> np.ndarray:
    """J0(t_i ρ_j), ρ_j = j·step, j < count, for the increasing t ≥ 0, shape (t.size, count).

    scipy below the argument :data:`J0_ASYMPTOTIC`; above, J0(z) = √(2/πz) (P cos φ − Q sin φ),
    φ = z − π/4, P and Q the large-argument series (error < 2e-14), with e^{iφ} by
    recurrence along each row (rounding ~j·1e-16): a few products per entry instead of one
    Bessel function.

    Parameters
    ----------
    t : array_like, shape (nt,)
        Increasing wavenumbers t ≥ 0 [1/m].
    step : float
        Spacing of the radii ρ_j [m].
    count : int
        Number of radii.

    Returns
    -------
    numpy.ndarray, shape (nt, count)
        J0(t_i ρ_j).
    """
    t = np.asarray(t, dtype=float)
    out = np.empty((t.size, count))
    rho = step * np.arange(count)
    with np.errstate(divide="ignore"):
        inv_rho = 1.0 / rho
    c = ASYMPTOTIC_COEFFICIENTS  # to k = 8: the next term is < 2e-14 at z = J0_ASYMPTOTIC
    for lo in range(0, t.size, J0_BLOCK):
        tb = t[lo:lo + J0_BLOCK]
        rows = out[lo:lo + J0_BLOCK]
        start = count if tb[0] <= 0 else min(count, math.ceil(J0_ASYMPTOTIC / (tb[0] * step)))
        rows[:, :start] = special.j0(np.outer(tb, rho[:start]))
        if start == count:
            continue
        phase = np.empty((tb.size, count - start), dtype=complex)
        phase[:, 0] = np.exp(1j * (tb * rho[start] - math.pi / 4))
        phase[:, 1:] = np.exp(1j * tb * step)[:, None]
        np.cumprod(phase, axis=1, out=phase)  # e^{i(z − π/4)}
        inv = (1.0 / tb)[:, None] * inv_rho[None, start:]  # 1/z
        w = -inv * inv
        # P = Σ (−1)^m a_2m z^−2m, Q = Σ (−1)^m a_2m+1 z^−2m−1
        P = c[8] * w
        P += c[6]
        Q = c[7] * w
        Q += c[5]
        for m in (2, 1, 0):
            P *= w
            P += c[2 * m]
            if m:
                Q *= w
                Q += c[2 * m - 1]
        Q *= inv
        P *= phase.real
        Q *= phase.imag
        P -= Q
        P *= (math.sqrt(2 / math.pi) / np.sqrt(tb))[:, None]
        P *= np.sqrt(inv_rho[start:])[None, :]
        rows[:, start:] = P
    return out



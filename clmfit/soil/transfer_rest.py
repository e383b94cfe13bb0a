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

from clmfit.soil.geometry import _interval_polynomials, bspline_coefficients, gauss_legendre
from clmfit.soil.kernel import (
    _homogeneous,
    asymptote,
    materials,
    second_asymptote,
    surface_compliance,
)
from clmfit.soil.profile import SoilProfile
from clmfit.soil.transfer_near import near_j0
from clmfit.soil.transfer_split import (  # noqa: F401 (re-exported: their home was here)
    ASYMPTOTIC_COEFFICIENTS,
    _barycentric,
    bessel_j0_grid,
    split_of,
    split_pieces_j0,
)
from clmfit.soil.wavenumber import rayleigh_speed_ratio

#: The body-wave remainder is integrated out to this many shear wavelengths (see the module
#: docstring) and tapered to zero over the last quarter of it.
REST_WAVELENGTHS = 30.0


#: End of the remainder's integral, in units of |k_s| (its tail decays like k⁻³).
REST_T_END = 10.0


#: A layered soil's rule ends this many times farther (relative to its slowest layer's |k_s|):
#: its many poles' k⁻⁵ tails and the layers' approach to the large-k limit (measured: the
#: field at 64 m, 80 Hz on the shipped 2 m layer changes by 25 % of itself, 4e-6 of the
#: field at 8 m, from 1 to 2).
LAYERED_T_FACTOR = 1.5


#: A layered soil's radial grid points per wavelength of its slowest layer.
LAYERED_GRID = 16


#: A layered soil's remainder reaches at most this many wavelengths of its slowest layer (30
#: of the fastest's, the head waves' that it carries farthest, when that is less): the
#: radial grid resolves the slowest layer, so that its size grows with the ratio of speeds.
LAYERED_REACH = 90.0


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
    """A k [1/(k² − k_R²) − 1/(k² + κ_R²) − (k_R² + κ_R²)/(k² + κ_R²)²] at real wavenumbers
    k, κ_R = |k_R|: the pole, less two terms that make it decay like k⁻⁵ (with many poles of
    a layered soil, their k⁻³ tails would need the remainder's rule far beyond its end).

    Over one denominator, with u = k² + κ_R² (real) and d = k_R² + κ_R²: A k d²/(u² (u − d))
    (u − d = k² − k_R²): three operations on complex arrays instead of seven, and no
    cancellation of the three terms at large k.
    """
    b = np.abs(kR) ** 2
    u = k * k + b
    d = kR * kR + b
    return (A * d * d) * k / ((u * u) * (u - d))


def rest_scale(profile: SoilProfile, omega) -> np.ndarray:
    """κ of the remainder's variables t = k/κ and ρ = κ r at each ω [1/m]: |k_s| of the
    half-space, or of a layered soil's fastest layer (its head waves, the longest, are what
    the remainder carries farthest, so that its reach is counted in their wavelengths).

    Parameters
    ----------
    profile : SoilProfile
        The soil.
    omega : numpy.ndarray, shape (nf,)
        Angular frequencies [rad/s].

    Returns
    -------
    numpy.ndarray, shape (nf,)
        κ [1/m].
    """
    mats = materials(profile, np.atleast_1d(np.asarray(omega, dtype=float)))
    return np.min([np.abs(np.sqrt(ks2)) for _, ks2, _ in mats], axis=0)


def rest_grid_key(profile: SoilProfile, omega) -> tuple:
    """The key of the remainder's rule (:func:`_rest_grid`): the damping's width, the end of
    the rule and the branch points, in t = k/κ (:func:`rest_scale`).

    For a half-space the rule ends at t = :data:`REST_T_END` and its branch points are k_p and
    k_s (t = 1). For layers, every layer's k_p and k_s and t = 1, and the rule ends
    :data:`LAYERED_T_FACTOR` × :data:`REST_T_END` times the slowest layer's |k_s| (the
    kernel's large-k regime starts there as it does at t = 1 for a half-space).

    Parameters
    ----------
    profile : SoilProfile
        The soil.
    omega : numpy.ndarray, shape (nf,)
        Angular frequencies [rad/s].

    Returns
    -------
    tuple of float
        (width, end, slowness, ρ step, ρ end, branch points...): the slowness is the slowest
        layer's |k_s| over κ (1 for a half-space); the radial grid has
        :data:`GRID_PER_WAVELENGTH` points per shear wavelength of a half-space
        (:data:`LAYERED_GRID` per wavelength of a layered soil's slowest layer) and reaches
        :data:`REST_WAVELENGTHS` of them (of κ's layer; for layers at most
        :data:`LAYERED_REACH` of the slowest one's).
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    mats = materials(profile, omega)
    kappa = rest_scale(profile, omega)
    width = min(float(np.min(np.abs(np.sqrt(ks2).imag) / kappa)) for _, ks2, _ in mats)
    # the branch points k_p, k_s of the half-space, and the layers' own (no branch points,
    # but where their vertical wavenumbers vanish the integrand turns as sharply, a thin
    # layer being nearly transparent there)
    centres = {1.0} | {round(float(np.abs(np.sqrt(k2[0])) / kappa[0]), 12)
                       for _, ks2, kp2 in mats for k2 in (ks2, kp2)}
    if profile.is_homogeneous:
        slow, end = 1.0, REST_T_END
        d_rho, rho_end = 2 * np.pi / GRID_PER_WAVELENGTH, 2 * np.pi * REST_WAVELENGTHS
    else:
        slow = _slowness(profile, omega)
        end = REST_T_END * LAYERED_T_FACTOR * slow
        d_rho = 2 * np.pi / (LAYERED_GRID * slow)
        rho_end = 2 * np.pi * min(REST_WAVELENGTHS, LAYERED_REACH / slow)
    return (round(width, 12), round(end, 9), round(slow, 12), round(d_rho, 12),
            round(rho_end, 9), *sorted(centres))


def _slowness(profile: SoilProfile, omega) -> float:
    """The slowest layer's |k_s| over :func:`rest_scale` (1 for a half-space)."""
    if profile.is_homogeneous:
        return 1.0
    mats = materials(profile, omega[:1])
    return max(float(np.abs(np.sqrt(ks2[0]))) for _, ks2, _ in mats) / float(
        rest_scale(profile, omega[:1])[0])


class _RestTable:
    """The body-wave remainder rest(ρ) of every frequency as a cubic B-spline in ρ = κ r.

    ``poles`` (k, A), arrays of shape (m, nf), are the poles subtracted (default: the
    homogeneous half-space's Rayleigh pole); for a layered profile, its guided modes
    (:func:`clmfit.soil.transfer_modes.guided_poles`), its kernel that of the stack, and its
    frequencies in groups of one octave of κ, each with its own rule and radial grid
    (:func:`rest_groups`), as far as ``reach_m`` [m] if given.
    """

    def __init__(self, profile: SoilProfile, omega, poles=None, reach_m=None):
        omega = np.asarray(omega, dtype=float)
        self.kappa = rest_scale(profile, omega)
        if poles is None:
            poles = tuple(k[None, :] for k in rayleigh_poles(profile, omega))
        if profile.is_homogeneous:
            groups = [(np.arange(omega.size), rest_grid_key(profile, omega))]
        else:
            groups = rest_groups(profile, omega, reach_m)
        nf = omega.size
        self.d_rho, self.rho_end = np.empty(nf), np.empty(nf)
        self.intervals, self.offset = np.empty(nf, dtype=np.intp), np.empty(nf, dtype=np.intp)
        parts, start = [], 0
        for idx, key in groups:
            poly, d_rho, rho_end = _spline(profile, omega[idx], tuple(p[:, idx] for p in poles),
                                           self.kappa[idx], key)
            n = poly[0].shape[1]
            self.d_rho[idx], self.rho_end[idx], self.intervals[idx] = d_rho, rho_end, n
            self.offset[idx] = start + n * np.arange(idx.size)
            start += n * idx.size
            parts.append(poly)
        # p-th power-basis coefficient of interval j at frequency i: self.poly[p][offset_i + j]
        self.poly = [np.concatenate([part[p].ravel() for part in parts]) for p in range(4)]

    def __call__(self, i, r) -> np.ndarray:
        """rest at the distances r [m] for the frequencies i (an index or an index array of
        shape (n, 1, ...) broadcasting against r) [m/N].
        """
        rho = self.kappa[i] * r
        end = self.rho_end[i]
        s = np.minimum(rho, end) / self.d_rho[i]
        j = np.minimum(s.astype(np.intp), self.intervals[i] - 1)
        t = s - j
        j += self.offset[i]
        p0, p1, p2, p3 = (np.take(c, j) for c in self.poly)
        out = ((p3 * t + p2) * t + p1) * t + p0
        out[rho >= end] = 0.0
        return out


def asymptote_coefficients(ks2, kp2, kappa):
    """(C, D) of the terms c k q (1 + C q² + D q⁴), q = (k² + κ²)^{-1/2}, subtracted from k G:
    with them the remainder decays like k⁻⁶ [1/m², 1/m⁴].

    From the large-k expansion k G = c (1 + a₂/k² + a₄/k⁴ + …) of the top layer's half-space,
    a₂ = c₂k_s² (:func:`clmfit.soil.kernel.second_asymptote`) and
    a₄ = −(p⁴ + 2p³s − 18p²s² + 22ps³ − 11s⁴)/(16(p − s)²), s = k_s², p = k_p² (expanded
    symbolically from the rationalised Rayleigh function): C = a₂ + κ²/2 and
    D = a₄ − 3κ⁴/8 + 3Cκ²/2.

    Parameters
    ----------
    ks2, kp2 : array_like
        k_s² and k_p² of the top layer [1/m²].
    kappa : array_like
        κ [1/m].

    Returns
    -------
    C, D : numpy.ndarray of complex
        The coefficients [1/m², 1/m⁴].
    """
    s, p = ks2, kp2
    C = _second_coefficient(second_asymptote(s, p), kappa)
    a4 = -(p**4 + 2 * p**3 * s - 18 * p**2 * s**2 + 22 * p * s**3 - 11 * s**4) / (
        16 * (p - s) ** 2)
    return C, a4 - 0.375 * kappa**4 + 1.5 * C * kappa**2


#: A layered soil's remainder rule reaches k = LAYER_DECAY / h of its thinnest layer (the
#: layers' own structure in k G dies out there, like e^{−2kh}), and its radial grid has
#: steps of LAYER_STEP·h, at the lowest frequency of each group (measured: h/4 instead of h
#: changes its error against a plain wavenumber integral at 1-12 Hz, 8-64 m, by < 2e-4 of
#: the field on the shipped 2 m layer).
LAYER_DECAY = 6.0
LAYER_STEP = 1.0


def rest_groups(profile: SoilProfile, omega, reach_m: float | None = None) -> list:
    """The frequencies of a layered soil's remainder in groups of one octave of κ
    (:func:`clmfit.soil.transfer_rest.rest_scale`), and the rule and radial grid of each
    (the key of :func:`clmfit.soil.transfer_rest._rest_grid`).

    At low frequencies the layers are thin against the wavelength: the remainder keeps
    structure up to k ≈ 1/h and on the scale of h in r, which the scaled rule of the high
    frequencies does not reach; each group's rule ends at :data:`LAYER_DECAY`/h (at least),
    its grid has steps of :data:`LAYER_STEP`·h (at most) and reaches only as far as
    ``reach_m`` [m] (the largest distance the field is wanted at), so that its size stays
    bounded.

    Parameters
    ----------
    profile : SoilProfile
        A layered soil.
    omega : numpy.ndarray, shape (nf,)
        Angular frequencies [rad/s].
    reach_m : float, optional
        The largest distance needed [m] (default: the scaled reach of the high frequencies).

    Returns
    -------
    list of (numpy.ndarray, tuple)
        The frequencies' indices and the key of their rule.
    """
    kappa = rest_scale(profile, omega)
    width, end, slow, d_rho, rho_end, *centres = rest_grid_key(profile, omega)
    h = min(x.thickness_m for x in profile.layers[:-1])
    level = np.floor(np.log2(kappa.max() / kappa) + 1e-9).astype(int)
    groups = {}
    for lv in np.unique(level):
        idx = np.flatnonzero(level == lv)
        kmin, kmax = float(kappa[idx].min()), float(kappa[idx].max())
        step, last = min(d_rho, LAYER_STEP * kmin * h), max(end, LAYER_DECAY / (h * kmin))
        reach = rho_end
        if reach_m is not None and (step < d_rho or last > end):  # (else: as the others)
            reach = min(rho_end, max(kmax * reach_m / 0.75, 4 * np.pi))
        key = (width, round(last, 9), slow, round(step, 12), round(reach, 9), *centres)
        groups[key] = np.concatenate([groups.get(key, np.empty(0, dtype=int)), idx])
    return [(idx, key) for key, idx in groups.items()]


def _spline(profile: SoilProfile, omega, poles, kappa, key):
    """The remainder's spline of the frequencies ``omega`` on the rule and radial grid of
    ``key`` (:func:`_rest_grid`): (its power-basis coefficients, each (nf, intervals); the
    grid's step and end in ρ).
    """
    mu, ks2, kp2 = (m[:, None] for m in materials(profile, omega)[0])
    top = np.abs(np.sqrt(ks2))  # the subtracted terms' screening, κ of the top layer
    kappa = kappa[:, None]
    t, w, rho = _rest_grid(*key)
    c = asymptote(profile, omega)[:, None]
    C, D = asymptote_coefficients(ks2, kp2, top)
    kR, A = poles
    layered = not profile.is_homogeneous
    w_col = omega[:, None]

    def remainder(t):
        k = t[None, :] * kappa
        if layered:
            rem = k * surface_compliance(profile, k, w_col)
        else:
            rem = k * _homogeneous(k, mu, ks2, kp2)
        q2 = 1.0 / (k * k + top**2)
        rem -= c * k * np.sqrt(q2) * (1.0 + q2 * (C + D * q2))
        for km, Am in zip(kR, A, strict=True):
            rows = np.flatnonzero(Am)  # (a mode below its cut-off has A = 0: no term)
            if rows.size == Am.size:
                rem -= _pole_terms(k, km[:, None], Am[:, None])
            elif rows.size:
                rem[rows] -= _pole_terms(k[rows], km[rows, None], Am[rows, None])
        return rem

    # where it is smooth, by Chebyshev interpolation, its J0 integrals by matrices of the
    # pieces' nodes (:func:`_smooth_pieces`, :func:`_pieces_j0`)
    near, pieces = _smooth_pieces(*key)
    # the rule's first nodes and every piece's in one call of the kernel (its cost is mostly
    # per call in the low frequencies' groups of one or two frequencies)
    ends = np.cumsum([near, *(p[0].size for p in pieces)])
    R = remainder(np.concatenate([t[:near], *(p[0] for p in pieces)])) * (kappa / (2 * np.pi))
    V = w[:near] * R[:, :near]  # dk = κ dt

    def stacked(V):  # (nodes, 2 nf): real, then imaginary parts
        return np.concatenate([V.real, V.imag]).T

    compressed = _near_j0(*key)
    if compressed is None:
        values = _bessel_matrix(*key)[:near].T @ stacked(V)
    else:  # J0 of the first nodes through its values at fewer points (transfer_near)
        L, J = compressed
        values = J.T @ (L.T @ stacked(V))
    for a, b, B in zip(ends[:-1], ends[1:], _pieces_j0(*key), strict=True):
        values += B @ stacked(R[:, a:b])
    values *= _taper(rho / rho[-1])[:, None]
    poly = _interval_polynomials(bspline_coefficients(values))
    nf = omega.size
    return ([np.ascontiguousarray((poly[:, p, :nf] + 1j * poly[:, p, nf:]).T) for p in range(4)],
            rho[1], rho[-1])


def _second_coefficient(c2ks2, kappa):
    """C of the term c C k/(k² + κ²)^{3/2}: with c k/√(k² + κ²) for the static one, the 1/k²
    term of k G is c (C − κ²/2)/k², which must be c c₂k_s² [1/m²].
    """
    return c2ks2 + 0.5 * kappa * kappa


def _taper(s):
    """1 up to s = 3/4, a cos² roll-off to 0 at s = 1."""
    u = np.clip((s - 0.75) / 0.25, 0.0, 1.0)
    return np.cos(0.5 * np.pi * u) ** 2


#: Nodes of a layered rule's graded panels shorter than a quarter of its uniform ones
#: (3^−16 ≈ 2e-8 within the Bernstein ellipse of ρ = 3).
SHORT_PANEL_NODES = 8


#: Periods of J0 at the grid's end per uniform panel of a layered rule, and its nodes: the
#: error of 30 Gauss–Legendre nodes on e^{iθx} over a panel of 13 periods is 1.2e-6 (that
#: of 15 nodes on 5 periods, the half-space's rule: 1.1e-6), at 2.3 nodes a period instead
#: of 3 (docs/vibration.md, "Cost"). Panels wider than 5 periods take 30 nodes.
LAYERED_PANEL_PERIODS = 13.0
LAYERED_PANEL_NODES = 30


@functools.lru_cache(maxsize=16)
def _rest_grid(width: float, end: float, slow: float, d_rho: float, rho_end: float,
               *centres: float):
    """Nodes t, weights w of the remainder's rule on [0, end], and the radial grid ρ (step
    ``d_rho`` up to ``rho_end``); ``slow`` is the slowest layer's |k_s| over κ.

    Uniform panels of :data:`REST_PANEL_PERIODS` J0 periods at the grid's end (for layers
    :data:`LAYERED_PANEL_PERIODS`, with :data:`LAYERED_PANEL_NODES` nodes), plus panels graded
    geometrically towards the branch points ``centres`` (t = k_p/|k_s| and 1 for a
    half-space; for layers the half-space's k_p and k_s as well), from the damping's width
    ``width`` up.
    """
    panel = REST_PANEL_PERIODS * 2 * np.pi / rho_end
    # where the integrand has features of its own (poles left to it, leaky modes), panels no
    # wider than at the full reach, however short the grid
    fine = min(panel, REST_PANEL_PERIODS / REST_WAVELENGTHS)
    split = min(end, LAYERED_SMOOTH_PIECES[0][0] * slow if slow != 1.0 else end)
    wide = 1.0 if slow == 1.0 else LAYERED_PANEL_PERIODS / REST_PANEL_PERIODS
    edges = [np.arange(0.0, split, wide * fine), np.arange(split, end, wide * panel), [split, end]]
    w0 = max(width, 1e-6)
    for centre in centres:
        steps = w0 * REST_GRADING ** np.arange(0, math.ceil(math.log(panel / w0, REST_GRADING)) + 1)
        edges += [[centre], centre - steps, centre + steps]
    e = np.unique(np.concatenate(edges))
    e = e[(e >= 0) & (e <= end)]
    half = 0.5 * np.diff(e)
    mid = 0.5 * (e[1:] + e[:-1])
    # a layered rule's short graded panels (J0 turns by < 1/4 of 5 periods on them) take
    # SHORT_PANEL_NODES, its panels wider than 5 periods LAYERED_PANEL_NODES
    short = (2 * half < 0.25 * fine) if slow != 1.0 else np.zeros(half.size, dtype=bool)
    long = (2 * half > panel * (1 + 1e-9)) & ~short
    t, w = [], []
    for n, chosen in ((15, ~short & ~long), (SHORT_PANEL_NODES, short),
                      (LAYERED_PANEL_NODES, long)):
        g, gw = gauss_legendre(n)
        t.append((mid[chosen, None] + half[chosen, None] * g[None, :]).ravel())
        w.append((half[chosen, None] * gw[None, :]).ravel())
    order = np.argsort(np.concatenate(t), kind="stable")
    t, w = np.concatenate(t)[order], np.concatenate(w)[order]
    rho = np.arange(math.ceil(rho_end / d_rho) + 1) * d_rho
    return t, w, rho


#: Beyond t = REST_SMOOTH_FROM the remainder's integrand is smooth (its nearest
#: singularity, the branch point t = 1, is one unit away): it is evaluated at Chebyshev
#: nodes of the pieces (lo, hi, nodes) and interpolated to the rule's nodes (error
#: ~(2 + √3)^−24 ≈ 2e-14 of its size there, the singularity at t = 1 being as far from
#: each piece as its length).
REST_SMOOTH_FROM = 2.0
REST_SMOOTH_PIECES = ((2.0, 4.0, 24), (4.0, 10.0, 24))


#: A layered soil's pieces, in units of its slowest layer's |k_s| (:func:`_slowness`): its
#: poles are below 1.15 of it (the Rayleigh speed is above 0.87 of the shear speed), so that
#: the error is ~1.84^−32 ≈ 3e-9 for the first piece, less for the others (the last ends
#: with the rule).
LAYERED_SMOOTH_PIECES = ((1.4, 4.0, 32), (4.0, 8.0, 32))


@functools.lru_cache(maxsize=16)
def _smooth_pieces(*key):
    """The number of the rule's nodes before the first smooth piece, and for each piece its
    Chebyshev nodes, the rule's nodes in it (a slice) and the interpolation matrix from the
    former to the latter: REST_SMOOTH_PIECES for a half-space's rule, LAYERED_SMOOTH_PIECES
    in units of the slowest layer's |k_s| for layers, then pieces of doubling length to the
    rule's end (32 nodes each).
    """
    t = _rest_grid(*key)[0]
    end, slow = key[1:3]
    if not REST_SMOOTH_PIECES:
        return t.size, ()
    if end == REST_T_END and slow == 1.0:
        table = REST_SMOOTH_PIECES
    else:
        table = [(lo * slow, hi * slow, n) for lo, hi, n in LAYERED_SMOOTH_PIECES]
        while table[-1][1] < end * (1 - 1e-12):
            lo = table[-1][1]
            table.append((lo, min(2 * lo, end), 32))
        table[-1] = (table[-1][0], end, table[-1][2])
    pieces = []
    for lo, hi, n in table:
        theta = np.pi * (np.arange(n) + 0.5) / n
        nodes = 0.5 * (lo + hi) - 0.5 * (hi - lo) * np.cos(theta)
        a, b = np.searchsorted(t, [lo, hi], side="right")
        pieces.append((nodes, slice(int(a), int(b)), _barycentric(nodes, theta, t[a:b]),
                       (lo, hi)))
    return int(np.searchsorted(t, table[0][0], side="right")), tuple(pieces)


@functools.lru_cache(maxsize=4)
def _near_j0(*key):
    """(L, J) of the rule's nodes before its first smooth piece
    (:func:`clmfit.soil.transfer_near.near_j0`), or None where that would not save rows.
    """
    t, _, rho = _rest_grid(*key)
    near, pieces = _smooth_pieces(*key)
    if not pieces:
        return None
    return near_j0(t[:near], pieces[0][3][0], rho)


def _first_row(key) -> int:
    """The node of the rule's first row in :func:`_bessel_matrix` (its first nodes' J0 is
    :func:`_near_j0`'s, where that is in use).
    """
    return 0 if _near_j0(*key) is None else _smooth_pieces(*key)[0]


@functools.lru_cache(maxsize=4)
def _pieces_j0(*key) -> tuple:
    """For each piece of :func:`_smooth_pieces`, the matrix (radii × its Chebyshev nodes) of
    the J0 integrals: Σ over the rule's nodes in it of w J0(tρ) times the interpolation
    (read-only, shared by every frequency); for a layered rule split in t
    (:func:`clmfit.soil.transfer_split.split_of`), the pieces' smooth part on a rule of its
    own, to the short radius it needs (:func:`clmfit.soil.transfer_split.split_pieces_j0`).
    """
    t, w, rho = _rest_grid(*key)
    J = _bessel_matrix(*key)
    first = _first_row(key)
    split = _split(key)
    if split is not None:
        return split_pieces_j0(split, t, w, rho, J, _smooth_pieces(*key)[1], first)
    out = []
    for _, columns, matrix, _ in _smooth_pieces(*key)[1]:
        B = J[columns.start - first:columns.stop - first].T @ (w[columns, None] * matrix)
        B.setflags(write=False)
        out.append(B)
    return tuple(out)


@functools.lru_cache(maxsize=4)
def _bessel_matrix(*key) -> np.ndarray:
    """J0(t_i ρ_j) of the remainder's rule (read-only, shared by every frequency): of its
    nodes below the split's end (:func:`clmfit.soil.transfer_split.split_of`), if split,
    from the first smooth piece's on where the nodes before it have :func:`_near_j0`.
    """
    t, _, rho = _rest_grid(*key)
    split = _split(key)
    rows = t.size if split is None else int(np.searchsorted(t, split.t_end, side="right"))
    J = bessel_j0_grid(t[_first_row(key):rows], rho[1], rho.size)
    J.setflags(write=False)
    return J


def clear_rule_caches() -> None:
    """Forget the remainder's rules, their J0 matrices and smooth pieces (as in a new
    process; after a change of the module's constants).
    """
    for cached in (_rest_grid, _smooth_pieces, _near_j0, _bessel_matrix, _pieces_j0):
        cached.cache_clear()


def _split(key):
    """The split of a layered rule's smooth pieces (:mod:`clmfit.soil.transfer_split`); None
    for a half-space's rule (kept as it was) or where it would not shorten the matrices.
    """
    end, slow, _, rho_end = key[1:5]
    if end == REST_T_END and slow == 1.0:
        return None
    return split_of(slow, rho_end, _smooth_pieces(*key)[1])


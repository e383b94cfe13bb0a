"""The terms of the free-field transfer functions (the method is in :mod:`clmfit.soil.transfer`).

The closed-form parts (the static field's patch mean, the Rayleigh pole's Hankel function), the
frequencies' constants of the smooth terms and the field they make at any distance, and the
Gauss–Legendre rule over the loaded patch that averages them. The body-wave remainder is in
:mod:`clmfit.soil.transfer_rest`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import special

from clmfit.soil.geometry import gauss_legendre
from clmfit.soil.kernel import asymptote, materials
from clmfit.soil.profile import SoilProfile
from clmfit.soil.transfer_rest import (
    ASYMPTOTIC_COEFFICIENTS,
    _RestTable,
    asymptote_coefficients,
    rayleigh_poles,
)
from clmfit.soil.transfer_rest import rayleigh_pole as rayleigh_pole  # (re-exported)

#: Above |k_R r| = this, H₀⁽²⁾ is its large-argument expansion (error < 2e-8).
HANKEL_ASYMPTOTIC = 12.0


def static_patch_mean(x, y, a, b) -> np.ndarray:
    """Mean over the patch [−a/2, a/2] × [−b/2, b/2] of 1/(2π|r − r'|), at (x_i, y_d).

    The rectangle's integral of 1/R is Φ(X, Y) = X asinh(Y/X) + Y asinh(X/Y) between its
    corners (X, Y ≥ 0), extended oddly to negative X; every y − b/2 is > 0.

    Parameters
    ----------
    x : numpy.ndarray, shape (nx,)
        Offsets along the track [m].
    y : numpy.ndarray, shape (nd,)
        Distances, each > b/2 [m].
    a, b : float
        Patch sides along and across the track [m].

    Returns
    -------
    numpy.ndarray, shape (nd, nx)
        [1/m], times c = (1 − ν)/G* it is the static displacement per newton.
    """
    X = np.asarray(x, dtype=float)[None, :]
    Y = np.asarray(y, dtype=float)[:, None]

    def phi(X, Y):
        ax = np.abs(X)
        with np.errstate(divide="ignore", invalid="ignore"):
            first = np.where(ax > 0, ax * np.arcsinh(Y / np.where(ax > 0, ax, 1.0)), 0.0)
        return np.sign(X) * (first + Y * np.arcsinh(ax / Y))

    total = 0.0
    for sx, Xc in ((1, X + 0.5 * a), (-1, X - 0.5 * a)):
        for sy, Yc in ((1, Y + 0.5 * b), (-1, Y - 0.5 * b)):
            total = total + sx * sy * phi(Xc, Yc)
    return total / (2 * np.pi * a * b)


#: The expansion's coefficients used for H₀⁽²⁾ (eight terms).
_HANKEL = ASYMPTOTIC_COEFFICIENTS[:8]


def hankel2_0(z) -> np.ndarray:
    """H₀⁽²⁾(z) for complex z with Re z > 0: scipy below |z| = :data:`HANKEL_ASYMPTOTIC`,
    the large-argument expansion (eight terms, error < 2e-8) above.

    Parameters
    ----------
    z : array_like of complex
        Arguments with Re z > 0.

    Returns
    -------
    numpy.ndarray of complex
        H₀⁽²⁾(z), shaped like ``z``.
    """
    z = np.asarray(z, dtype=complex)
    near = np.abs(z) < HANKEL_ASYMPTOTIC
    if not near.any():
        return _hankel2_0_far(z)
    out = np.empty(z.shape, dtype=complex)
    out[near] = special.hankel2(0, z[near])
    out[~near] = _hankel2_0_far(z[~near])
    return out


def phases(k, r0: float, h: float, count: int) -> np.ndarray:
    """e^{−ik r_j}, r_j = r0 + j·h, j < count, for each k of the array ``k``, shape
    (k.size, count): blocked powers, e^{−ik(r0 + (aB + b)h)} = [e^{−ik r0} (e^{−ikh})^{aB}]
    (e^{−ikh})^b with B ≈ √count (two short recurrences and one product per node instead of
    an exponential or a running product; the rounding grows like (a + b)·1e-16).

    Parameters
    ----------
    k : numpy.ndarray of complex, shape (nk,)
        Wavenumbers [1/m].
    r0 : float
        First radius [m].
    h : float
        Step of the radii [m].
    count : int
        Number of radii, ≥ 1.

    Returns
    -------
    numpy.ndarray of complex, shape (nk, count)
        The phases.
    """
    k = np.asarray(k, dtype=complex)
    width = math.isqrt(count - 1) + 1
    blocks = -(-count // width)
    step = np.exp(-1j * k * h)
    within = np.empty((k.size, width), dtype=complex)
    within[:, 0] = 1.0
    within[:, 1:] = step[:, None]
    np.cumprod(within, axis=1, out=within)
    first = np.empty((k.size, blocks), dtype=complex)
    first[:, 0] = np.exp(-1j * k * r0)
    first[:, 1:] = (within[:, -1] * step)[:, None]
    np.cumprod(first, axis=1, out=first)
    out = np.empty((k.size, blocks, width), dtype=complex)
    np.multiply(first[:, :, None], within[:, None, :], out=out)
    return out.reshape(k.size, blocks * width)[:, :count]


def _hankel2_0_far(z):
    """The large-argument expansion of H₀⁽²⁾(z), |z| ≥ :data:`HANKEL_ASYMPTOTIC`."""
    u = -1j / z
    out = np.full_like(z, _HANKEL[-1])
    for coef in _HANKEL[-2::-1]:
        out *= u
        out += coef
    out *= np.exp(-1j * z)
    out /= np.sqrt(z)
    out *= math.sqrt(2 / math.pi) * complex(math.cos(math.pi / 4), math.sin(math.pi / 4))
    return out


def patch_rule(k_max: float, side: float) -> tuple:
    """Gauss–Legendre points and weights on [−side/2, side/2] (weights sum to 1) for fields
    of wavenumber up to k_max [1/m]: error on e^{ikξ} below 1e-5.

    Parameters
    ----------
    k_max : float
        Largest wavenumber of the field [1/m].
    side : float
        Length of the patch's side [m].

    Returns
    -------
    points, weights : numpy.ndarray
        Points [m] and weights [-] of the rule.
    """
    t, w = gauss_legendre(int(rule_order(k_max, side)))
    return 0.5 * side * t, 0.5 * w


def rule_order(k_max, side):
    """Nodes of :func:`patch_rule` (2 to 16) for the wavenumbers ``k_max`` (array_like)
    [1/m]: the first n with (k_max side/2)^{2n} 2^n/(2n)! ≤ 1e-5.

    Parameters
    ----------
    k_max : array_like
        Largest wavenumbers of the field [1/m].
    side : float
        Length of the patch's side [m].

    Returns
    -------
    numpy.ndarray of int
        Nodes, shaped like ``k_max``.
    """
    theta = 0.5 * np.asarray(k_max, dtype=float) * side
    with np.errstate(divide="ignore"):  # θ = 0: log θ = −∞, two nodes
        log_theta = np.log(theta)[..., None]
    n = np.arange(2, 17)
    log_bound = 2 * n * log_theta + n * math.log(2.0) - _LOG_FACTORIALS[2 * n]
    ok = log_bound <= math.log(1e-5)
    return np.where(ok.any(axis=-1), n[np.argmax(ok, axis=-1)], 16)


#: log m! for m = 0…32.
_LOG_FACTORIALS = np.array([math.lgamma(m + 1.0) for m in range(33)])


@dataclass(frozen=True)
class FieldTerms:
    """The frequency-dependent constants of the terms 2–4 (:mod:`clmfit.soil.transfer`).

    Attributes
    ----------
    c : numpy.ndarray of complex, shape (nf,)
        (1 − ν)/G* [1/Pa].
    second : numpy.ndarray of complex, shape (nf,)
        c C/(2πκ), the factor of e^{−κr} in term 2 [m/N].
    kappa : numpy.ndarray, shape (nf,)
        κ = |k_s| [1/m].
    kR, A : numpy.ndarray of complex, shape (nf,)
        The Rayleigh pole and its residue factor (:func:`rayleigh_poles`) [1/m, m²/N]; of a
        layered soil, its fundamental mode's (the largest wavenumber).
    rest : _RestTable
        The body-wave remainder.
    modes : tuple of (numpy.ndarray, numpy.ndarray)
        A layered soil's higher guided modes: (k, A) of each, shape (nf,) (A = 0 where the
        mode is below its cut-off).
    third : numpy.ndarray of complex, shape (nf,), optional
        c D/(6πκ³), the factor of (1 + κr) e^{−κr}, the transform of the k⁻⁴ term c D k/(k² +
        κ²)^{5/2} (:func:`clmfit.soil.transfer_rest.asymptote_coefficients`) [m/N].
    """

    c: np.ndarray
    second: np.ndarray
    kappa: np.ndarray
    kR: np.ndarray
    A: np.ndarray
    rest: _RestTable
    modes: tuple = ()
    third: np.ndarray | None = None


def field_terms(profile: SoilProfile, omega, reach_m: float | None = None) -> FieldTerms:
    """:class:`FieldTerms` at the circular frequencies ``omega`` [rad/s].

    Of a homogeneous half-space, its Rayleigh pole; of a layered soil, the poles of its
    guided modes (:func:`clmfit.soil.transfer_modes.guided_poles`), the static and 1/k²
    terms being those of the top layer (the kernel's large-k limit).

    Parameters
    ----------
    profile : SoilProfile
        The soil.
    omega : numpy.ndarray, shape (nf,)
        Angular frequencies [rad/s].
    reach_m : float, optional
        The largest distance the field is wanted at [m] (a layered soil's remainder is
        tabulated that far, or further; default: as far as it is not negligible).

    Returns
    -------
    FieldTerms
        Static asymptote, second term, poles and the remainder's table.
    """
    _, ks2, kp2 = materials(profile, omega)[0]
    c = asymptote(profile, omega)
    kappa = np.abs(np.sqrt(ks2))
    C, D = asymptote_coefficients(ks2, kp2, kappa)
    second = c * C / (2 * np.pi * kappa)
    third = c * D / (6 * np.pi * kappa**3)
    if profile.is_homogeneous:
        kR, A = rayleigh_poles(profile, omega)
        return FieldTerms(c, second, kappa, kR, A, _RestTable(profile, omega), (), third)
    from clmfit.soil.transfer_modes import guided_poles

    poles = guided_poles(profile, np.asarray(omega) / (2 * np.pi))
    modes = tuple(zip(poles[0][1:], poles[1][1:], strict=True))
    return FieldTerms(c, second, kappa, poles[0][0], poles[1][0],
                      _RestTable(profile, omega, poles, reach_m), modes, third)


def smooth_field(terms: FieldTerms, i, r, static: bool = True, rest: bool = True,
                 waves=None) -> np.ndarray:
    """The terms 2–4 of the point-load field at the distances r [m] (> 0) [m/N].

    ``i`` selects the frequencies: an index, or an index array broadcasting against ``r``
    (e.g. shape (n, 1) against r of shape (m,): the result has shape (n, m)). With
    ``static=False``, without their part −c/(2πr) (whose patch mean cancels the static
    term's): what is left decays with r. With ``rest=False``, without the remainder.
    ``waves``: the sum over every mode (a layered soil's; the Rayleigh pole of a half-space) of
    −(iA/4) H₀⁽²⁾(k r) (:func:`clmfit.soil.transfer_waves.pole_waves`), if already known,
    shaped like the result, which becomes the result (the other terms are added to it in
    place).

    Parameters
    ----------
    terms : FieldTerms
        The field's terms at every frequency.
    i : int or numpy.ndarray of int
        The frequency index, or indices broadcasting against ``r``.
    r : numpy.ndarray
        Distances from the point load, > 0 [m].
    static : bool
        Keep the part −c/(2πr) (default True).
    rest : bool
        Keep the remainder (default True).
    waves : numpy.ndarray of complex, optional
        Every mode's −(iA/4) H₀⁽²⁾(k r), summed [m/N].

    Returns
    -------
    numpy.ndarray of complex
        The field [m/N], shaped like the broadcast of ``i`` and ``r``.
    """
    kR, A = terms.kR[i], terms.A[i]
    field = -0.25j * A * hankel2_0(kR * r) if waves is None else waves
    if rest:
        field += terms.rest(i, r)
    shape = field.shape
    rb = np.broadcast_to(r, shape)
    # the tables' increasing nodes against a row of frequencies: the near part (where
    # K₀, e^{−κr} are above 1e-19) is leading rows, of every frequency (beyond that of each,
    # the terms are below 1e-18 of the static one: the same to rounding)
    column = (np.ndim(r) == 2 and np.shape(r)[1] == 1 and np.ndim(kR) == 2
              and bool(np.all(np.diff(r[:, 0]) >= 0)))
    if column:
        m = int(np.searchsorted(r[:, 0], 45.0 / np.abs(kR).min()))
        _add_near(field[:m], terms, i, r[:m], static, kR, A)
        if static:
            field[m:] -= terms.c[i] / (2 * np.pi * r[m:])
    else:
        near = np.broadcast_to(np.abs(kR), shape) * rb < 45.0  # K₀, e^{−κr} < 1e-19 beyond

        def at(v, where):
            return np.broadcast_to(v, shape)[where]

        part = field[near]
        _add_near(part, terms, at(i, near), rb[near], static, at(kR, near), at(A, near))
        field[near] = part
        if static:
            far = ~near
            field[far] -= at(terms.c[i], far) / (2 * np.pi * rb[far])
    for km, Am in terms.modes:  # a layered soil's higher modes
        k_m, A_m = km[i], Am[i]
        if not np.any(A_m):
            continue  # below its cut-off at every frequency of i
        if waves is None:
            field += -0.25j * A_m * hankel2_0(k_m * r)
        if column:  # the tables' increasing nodes: the near part is leading rows
            m = int(np.searchsorted(r[:, 0], 45.0 / np.abs(k_m).min()))
            present = np.flatnonzero(A_m[0])  # (A = 0 below the cut-off: no term)
            if present.size == A_m.shape[1]:
                field[:m] -= _screening(k_m, A_m, r[:m])
            else:
                field[:m, present] -= _screening(k_m[:, present], A_m[:, present], r[:m])
            continue
        near = np.broadcast_to(np.abs(k_m), shape) * rb < 45.0
        field[near] -= _screening(np.broadcast_to(k_m, shape)[near],
                                  np.broadcast_to(A_m, shape)[near], rb[near])
    return field


def _add_near(field, terms: FieldTerms, i, r, static, kR, A):
    """Add, in place, the terms of :func:`smooth_field` that decay like e^{−κr} or K₀ to
    ``field`` at the frequencies i (an index, or indices broadcasting against r) and
    distances r [m].
    """
    kappa = terms.kappa[i]
    decay = np.exp(-kappa * r)
    screened = np.expm1(-kappa * r) if static else decay
    if terms.third is not None:
        field += terms.third[i] * (1.0 + kappa * r) * decay
    field += (terms.second[i] * decay + terms.c[i] / (2 * np.pi) * screened / r
              - _screening(kR, A, r))


def _screening(kR, A, r):
    """The transform of the pole's two screening terms (:func:`transfer_rest._pole_terms`):
    (A/2π) [K₀(κ r) + (k_R² + κ²) r K₁(κ r)/(2κ)], κ = |k_R| [m/N].
    """
    kappa = np.abs(kR)
    z = kappa * r
    return A / (2 * np.pi) * (special.k0(z) + (kR * kR + kappa * kappa) * r * special.k1(z)
                              / (2 * kappa))


def direct_patch_mean(terms: FieldTerms, i: int, x, y, a, b) -> np.ndarray:
    """Patch mean of the terms 2–4 at (x, y) for frequency i, every term evaluated at every
    point of the patch rule of that frequency, shape (nd, nx) [m/N] (the reference of the
    tabulated path, :mod:`clmfit.soil.transfer_table`).

    Parameters
    ----------
    terms : FieldTerms
        The field's terms at every frequency.
    i : int
        The frequency index.
    x : numpy.ndarray, shape (nx,)
        Offsets along the track [m].
    y : numpy.ndarray, shape (nd,)
        Lateral distances [m].
    a, b : float
        Length and width of the patch [m].

    Returns
    -------
    numpy.ndarray of complex, shape (nd, nx)
        The patch means [m/N].
    """
    xa, wa = patch_rule(abs(terms.kR[i]), a)
    yb, wb = patch_rule(abs(terms.kR[i]), b)
    dx = x[None, :, None, None] - xa[None, None, :, None]
    dy = y[:, None, None, None] - yb[None, None, None, :]
    field = smooth_field(terms, i, np.hypot(dx, dy))
    return np.einsum("dxpq,p,q->dx", field, wa, wb)

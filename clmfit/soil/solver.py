"""Foundation spectra X_j(ω) of a layered viscoelastic half-space: the wavenumber integral.

    X_j(ω) = 1/(4π²) ∫_0^∞ G(k, ω) H_j(k) k dk         (see :mod:`clmfit.soil.geometry`)

The integrand has, with little damping, a Rayleigh (and for layers, guided-mode) pole just below
the real axis and the half-space's branch points at k_p, k_s; for large k it decays only slowly
(G ~ c/k). It is split in three:

1. the first two terms of the large-k expansion of G, c/k + c·c₂k_s²/(k² + κ²)^{3/2}, whose
   inverse transforms are the static 1/(2πr) field and e^{−κr}/(2πκ): their patch means are
   computed in the space domain (:func:`clmfit.soil.patch_mean.patch_mean`), exactly in k;
2. the remainder k·G − (these), which decays like k^{-4} (homogeneous) or faster, integrated on
   the real axis from 0 to K ≥ max(10 |k_s|, 7/h₁) by an adaptive Gauss–Kronrod rule, with
   panel breakpoints graded geometrically towards the real parts of the Rayleigh poles and of the
   branch points down to their distance from the axis (set by the damping), so a near-real pole
   is resolved whatever the damping;
3. the geometric factors H_j(k), frequency- and soil-independent, come from a cached table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from clmfit.checks import MAX_FREQ_HZ, check_frequencies, check_object
from clmfit.errors import InputError, SolverError
from clmfit.soil.cost import (
    MAX_MEMORY_BYTES,
    MAX_SECONDS,
    check_cost,
    estimate_soil_cost,
)
from clmfit.soil.foundations import model_of
from clmfit.soil.geometry import (
    FoundationGeometry,
    shape_table,
)
from clmfit.soil.kernel import asymptote, materials, second_asymptote, surface_compliance
from clmfit.soil.patch_mean import patch_mean
from clmfit.soil.profile import SoilProfile
from clmfit.soil.quadrature import NODES, integrate_panels
from clmfit.soil.rigid import FOOTPRINT_METHOD, footprint_correction
from clmfit.spectra import Spectra

#: Default frequencies: 1 to 100 Hz in steps of 1 Hz.
DEFAULT_FREQ_HZ = np.arange(1.0, 101.0)

#: Most frequencies in one call (100 times the default grid).
MAX_FREQUENCIES = 10_000

#: Accepted frequencies [Hz]: from quasi-static (the static tests use 0.01 Hz) to far beyond
#: track dynamics (the cost model refuses high frequencies on soft soils long before).
FREQ_LIMITS_HZ = (1e-3, MAX_FREQ_HZ)


METHOD = (
    "direct stiffness wavenumber kernel (Kausel-Roesset); real-axis adaptive Gauss-Kronrod "
    "7-15 graded towards the Rayleigh pole and branch points; static and 1/k^3 parts subtracted "
    "and averaged in closed form in space"
)


@dataclass(frozen=True)
class QuadratureSettings:
    """Accuracy settings of the wavenumber integration.

    Parameters
    ----------
    tol : float
        Relative error allowed per quadrature panel, against the static displacement of each
        receiver.
    k_end_factor : float
        The integral of the remainder stops at ``k_end_factor`` · max |k_s| (and at least at
        ``7 / h₁`` times ``k_end_factor / 10`` for a layered profile with top layer h₁) [-].
    panel_periods : float
        Width of the initial panels, in periods 2π/(x_n + a + b) of the geometric factors.
    table_refine : float
        Refinement of the geometric-factor table (divides its step).
    chunk : int
        Frequencies integrated together (the progress step).
    """

    tol: float = 1e-7
    k_end_factor: float = 10.0
    panel_periods: float = 1.0
    table_refine: float = 1.0
    chunk: int = 10

    def doubled(self) -> QuadratureSettings:
        """Twice the resolution everywhere: tolerance/4, range ×2, panels and table step /2.

        Returns
        -------
        QuadratureSettings
            The finer settings.
        """
        return QuadratureSettings(self.tol / 4, self.k_end_factor * 2, self.panel_periods / 2,
                                  self.table_refine * 2, self.chunk)


#: The default foundations and quadrature settings (frozen, so safe as defaults).
DEFAULT_GEOMETRY = FoundationGeometry()
DEFAULT_SETTINGS = QuadratureSettings()


def foundation_spectra(profile: SoilProfile, geometry: FoundationGeometry = DEFAULT_GEOMETRY,
                       freq_hz=DEFAULT_FREQ_HZ, progress=None,
                       settings: QuadratureSettings = DEFAULT_SETTINGS,
                       max_seconds: float = MAX_SECONDS) -> Spectra:
    """Receptances X_j(ω) of 2n+1 surface foundations to a unit force on foundation 0.

    Parameters
    ----------
    profile : SoilProfile
        The soil; every layer needs damping > 0.
    geometry : FoundationGeometry
        The foundations (pitch, n, patch size).
    freq_hz : array_like
        Frequencies [Hz], positive and increasing.
    progress : callable or clmfit.progress.Progress, optional
        Called with the number of frequencies done since the last call (``Progress.update``
        for a Progress).
    settings : QuadratureSettings
        Accuracy of the wavenumber integration.
    max_seconds : float
        Refuse a solve whose estimated cost (:func:`estimate_cost`) is above this [s] (or
        above :data:`MAX_MEMORY_BYTES`).

    Returns
    -------
    Spectra
        X [m/N] for j = −n…n, symmetric in j, with metadata on soil, geometry, damping, method.

    Raises
    ------
    InputError
        Non-physical soil or geometry, no damping, bad frequencies, too costly a solve. The
        soil properties are not warned about here (callers check them at their entry, with
        :mod:`clmfit.soil.properties`).
    SolverError
        A non-finite or non-passive result (the quadrature broke down); never returned.
    """
    check_object(profile, "profile", SoilProfile)
    check_object(geometry, "geometry", FoundationGeometry)
    profile.validate(warn=False)
    geometry.validate()
    freq = _check_frequencies(freq_hz)
    check_cost(estimate_soil_cost(profile, geometry, freq, settings), max_seconds)
    report = getattr(progress, "update", progress)
    omega = 2 * np.pi * freq
    x = geometry.x_m
    a, b = geometry.patch_x_m, geometry.patch_y_m
    k_end = _k_end(profile, omega, settings)
    table = shape_table(geometry, float(k_end.max()), settings.table_refine)
    static = patch_mean(_static_field, x, a, b)

    X = np.empty((freq.size, x.size), dtype=complex)
    for start in range(0, freq.size, settings.chunk):
        sl = slice(start, start + settings.chunk)
        X[sl] = _chunk(profile, geometry, omega[sl], k_end[sl], table, static, settings)
        if report is not None:
            report(omega[sl].size)
    foundation, receiver, rails = model_of(geometry)
    if foundation == "rigid" or receiver == "centre":
        X += footprint_correction(profile, geometry, omega, k_end, settings.chunk)
    if rails != 1:
        X *= rails
    check_result(X, freq)
    full = np.concatenate([X[:, :0:-1], X], axis=1)
    meta = {"source": "clmfit soil (layered viscoelastic half-space, wavenumber domain)"}
    meta.update(profile.metadata())
    meta.update(geometry.metadata())
    meta["method"] = METHOD
    if foundation == "rigid" or receiver == "centre":
        meta["footprint_method"] = FOOTPRINT_METHOD
    meta["quadrature"] = (f"tol={settings.tol:g} k_end_factor={settings.k_end_factor:g} "
                          f"panel_periods={settings.panel_periods:g} "
                          f"table_refine={settings.table_refine:g}")
    from clmfit import __version__

    meta["clmfit_version"] = __version__
    return Spectra(freq, np.arange(-geometry.n, geometry.n + 1), full, geometry.spacing_m, meta,
                   False, "clmfit soil")


def _check_frequencies(freq_hz, name: str = "freq_hz") -> np.ndarray:
    lo, hi = FREQ_LIMITS_HZ
    freq = check_frequencies(freq_hz, name, hi=hi, lo=lo, lo_included=True)
    if np.any(np.diff(freq) <= 0):
        raise InputError(f"{name}: expected strictly increasing frequencies", field=name)
    if freq.size > MAX_FREQUENCIES:
        raise InputError(f"{name}: {freq.size} frequencies given; at most {MAX_FREQUENCIES} in "
                         "one call", field=name)
    return freq


def check_result(X, freq) -> None:
    """Raise :class:`SolverError` unless X is finite, non-zero and passive.

    A passive soil absorbs the power −½ω Im X₀ |F|² ≥ 0 at the loaded foundation, so
    Im X₀ ≤ 0; a positive Im X₀ beyond the quadrature error (1e-4 |X₀|, a thousand times the
    tolerance) or a zero X₀ means the integration broke down.

    Parameters
    ----------
    X : numpy.ndarray, shape (nf, n+1)
        Receptances of foundations 0…n [m/N].
    freq : numpy.ndarray, shape (nf,)
        Frequencies [Hz], for the message.
    """
    finite = np.all(np.isfinite(X), axis=1)
    x0 = np.where(finite, X[:, 0], 1.0)
    zero = x0 == 0
    active = x0.imag > 1e-4 * np.abs(x0)
    bad = ~finite | zero | active
    if bad.any():
        i = int(np.argmax(bad))
        what = ("not finite" if not finite[i] else "zero at the loaded foundation" if zero[i]
                else "not passive (Im X_0 > 0, the soil would give energy)")
        raise SolverError(f"the soil solve gave a result that is {what} at {freq[i]:g} Hz "
                          f"({int(bad.sum())} of {freq.size} frequencies); the inputs are "
                          "beyond what the wavenumber quadrature resolves, nothing was written")


def _static_field(r):
    return 1.0 / (2.0 * np.pi * r)


def _k_end(profile, omega, settings):
    """Where the remainder integral stops, per frequency [1/m].

    At least ``k_end_factor``·|k_s| (the remainder decays like (k_s/k)⁴ beyond), and for layers
    ``0.7·k_end_factor/h₁`` (7/h₁ by default: the top layer hides the rest like e^{−2kh₁}).
    Lower frequencies are integrated on to the range the highest one needs anyway (up to 4×
    their own), which costs quadrature nodes but no larger geometric table.
    """
    ks = np.max([np.abs(_wavenumbers(profile, omega, i)[0]) for i in range(len(profile.layers))],
                axis=0)
    k_end = settings.k_end_factor * ks
    if not profile.is_homogeneous:
        k_end = np.maximum(k_end, 0.7 * settings.k_end_factor / profile.layers[0].thickness_m)
    return np.maximum(k_end, np.minimum(4.0 * k_end, k_end.max()))


def _wavenumbers(profile, omega, i):
    """Complex k_s, k_p, k_R of layer i's material at every ω [1/m] (Im < 0 with damping)."""
    _, ks2, kp2 = materials(profile, omega)[i]
    ks, kp = np.sqrt(ks2), np.sqrt(kp2)
    return ks, kp, ks / rayleigh_speed_ratio(profile.layers[i].nu)


def rayleigh_speed_ratio(nu: float) -> float:
    """c_R / c_s of an elastic half-space: the root in (0, 1) of the Rayleigh cubic [-].

    Parameters
    ----------
    nu : float
        Poisson's ratio [-], 0 ≤ ν < 0.5.

    Returns
    -------
    float
        c_R / c_s.
    """
    q = (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu))
    roots = np.roots([1.0, -8.0, 24.0 - 16.0 * q, -16.0 * (1.0 - q)])
    xi = roots[(np.abs(roots.imag) < 1e-12) & (roots.real > 0) & (roots.real < 1)].real
    return float(math.sqrt(xi.min()))


def _seeds(profile, omega):
    """Near-real singular points per frequency: list of complex arrays (nf,)."""
    out = []
    last = len(profile.layers) - 1
    for i in range(len(profile.layers)):
        ks, kp, kr = _wavenumbers(profile, omega, i)
        out.append(kr)
        if i == last:
            out += [ks, kp]
    return out


def _breakpoints(seeds, k_end, width):
    """Initial panel edges for one frequency: uniform, plus geometric grading at the seeds."""
    edges = [np.arange(0.0, k_end, width), [k_end]]
    for s in seeds:
        c, w = s.real, max(abs(s.imag), 1e-9 * abs(s.real))
        if not 0 < c < k_end:
            continue
        steps = w * 2.0 ** np.arange(0, math.ceil(math.log2(max(c, width) / w)) + 1)
        edges += [[c], c - steps, c + steps]
    e = np.concatenate(edges)
    e = np.sort(e[(e >= 0) & (e <= k_end)])
    return e[np.diff(e, prepend=-1.0) > 0]  # np.unique, without its overhead


#: Most integrand evaluations of the adaptive rule, in units of its initial nodes.
REFINE_BUDGET = 20


def _max_panels(receivers: int) -> int:
    """Most panels refined at once within :data:`MAX_MEMORY_BYTES` (6 complex arrays)."""
    return max(1000, int(MAX_MEMORY_BYTES / (6 * 16 * NODES.size * receivers)))


def initial_panels(profile, omega, k_end, width):
    """The initial panels (lo, hi, owner) of every frequency's remainder integral: uniform of
    ``width`` [1/m] up to ``k_end``, graded towards the near-real singular points.

    Parameters
    ----------
    profile : SoilProfile
        The soil.
    omega : numpy.ndarray, shape (nf,)
        Angular frequencies [rad/s].
    k_end : numpy.ndarray, shape (nf,)
        End of each frequency's remainder integral [1/m].
    width : float
        Width of the uniform panels [1/m].

    Returns
    -------
    lo, hi : numpy.ndarray
        Ends of every panel [1/m].
    owner : numpy.ndarray of int
        The frequency index each panel belongs to.
    """
    seeds = _seeds(profile, omega)
    lo, hi, owner = [], [], []
    for i in range(omega.size):
        e = _breakpoints([s[i] for s in seeds], k_end[i], width)
        lo.append(e[:-1])
        hi.append(e[1:])
        owner.append(np.full(e.size - 1, i))
    return np.concatenate(lo), np.concatenate(hi), np.concatenate(owner)


def remainder_terms(profile, omega):
    """The subtracted large-k terms and the remainder of the kernel at the frequencies ``omega``.

    Parameters
    ----------
    profile : SoilProfile
        The soil.
    omega : numpy.ndarray, shape (nf,)
        Angular frequencies [rad/s].

    Returns
    -------
    c, c2ks2, kappa : numpy.ndarray, shape (nf,)
        G → c/k (1 + c₂k_s²/k²): c [m²/N], c₂k_s² [1/m²] and κ = |k_s| of the top layer [1/m].
    remainder : callable
        ``remainder(k, f)``: k·G − c(1 + c₂k_s² k/(k² + κ²)^{3/2}) at wavenumbers ``k`` of
        frequencies ``omega[f]`` [m/N].
    """
    c = asymptote(profile, omega)
    _, ks2, kp2 = materials(profile, omega)[0]
    c2ks2 = second_asymptote(ks2, kp2)
    kappa = np.abs(np.sqrt(ks2))

    def remainder(k, f):
        G = surface_compliance(profile, k, omega[f])
        return k * G - c[f] * (1.0 + c2ks2[f] * k / (k * k + kappa[f] ** 2) ** 1.5)

    return c, c2ks2, kappa, remainder


def _chunk(profile, geometry, omega, k_end, table, static, settings):
    x = geometry.x_m
    a, b = geometry.patch_x_m, geometry.patch_y_m
    c, c2ks2, kappa, remainder = remainder_terms(profile, omega)
    width = settings.panel_periods * 2 * np.pi / geometry.extent_m
    lo, hi, owner = initial_panels(profile, omega, k_end, width)

    def integrand(k, f):
        return remainder(k, f) * (1.0 / (4 * np.pi**2)), table(k)

    scale = np.abs(c)[:, None] * static[None, :]
    # Bounded work: the rule rarely refines beyond its initial panels (the cost model counts
    # those), so REFINE_BUDGET times them is ample for a valid input, and the panels refined
    # at once stay within the memory limit.
    res = integrate_panels(integrand, lo, hi, owner, omega.size, scale, settings.tol,
                           max_panels=_max_panels(x.size),
                           max_evaluations=REFINE_BUDGET * NODES.size * lo.size)
    kap = kappa[:, None, None]
    second = patch_mean(lambda r: np.exp(-kap * r) / (2 * np.pi * kap), x, a, b)
    return c[:, None] * (static[None, :] + c2ks2[:, None] * second) + res.value

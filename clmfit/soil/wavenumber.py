"""The soil solve's wavenumber integral: its settings, range and panels, the terms it subtracts.

The pieces of the remainder integral of :mod:`clmfit.soil.solver` (its step 2) that the
solver, the footprint correction of :mod:`clmfit.soil.radial` and the cost model of
:mod:`clmfit.soil.cost` share: the accuracy settings (:class:`QuadratureSettings`), the
wavenumbers of each layer and the near-real singular points (Rayleigh poles, branch points)
the panels are graded towards, where the integral stops, its initial panels, and the large-k
terms subtracted from the kernel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from clmfit.soil.kernel import asymptote, materials, second_asymptote, surface_compliance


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
        """Twice the resolution everywhere: tolerance/4, range ×2, panels and table step /2."""
        return QuadratureSettings(self.tol / 4, self.k_end_factor * 2, self.panel_periods / 2,
                                  self.table_refine * 2, self.chunk)


#: The default quadrature settings (frozen, so safe as a default).
DEFAULT_SETTINGS = QuadratureSettings()


def rayleigh_speed_ratio(nu: float) -> float:
    """c_R / c_s of an elastic half-space: the root in (0, 1) of the Rayleigh cubic [-]."""
    q = (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu))
    roots = np.roots([1.0, -8.0, 24.0 - 16.0 * q, -16.0 * (1.0 - q)])
    xi = roots[(np.abs(roots.imag) < 1e-12) & (roots.real > 0) & (roots.real < 1)].real
    return float(math.sqrt(xi.min()))


def _wavenumbers(profile, omega, i):
    """Complex k_s, k_p, k_R of layer i's material at every ω [1/m] (Im < 0 with damping)."""
    _, ks2, kp2 = materials(profile, omega)[i]
    ks, kp = np.sqrt(ks2), np.sqrt(kp2)
    return ks, kp, ks / rayleigh_speed_ratio(profile.layers[i].nu)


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


def initial_panels(profile, omega, k_end, width):
    """The initial panels (lo, hi, owner) of every frequency's remainder integral: uniform of
    ``width`` [1/m] up to ``k_end``, graded towards the near-real singular points.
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

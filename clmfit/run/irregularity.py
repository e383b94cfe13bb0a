"""Vertical rail irregularity: a measured profile or a random one from a standard spectrum.

A profile is the height r(x) of the rail top above its nominal line [m], positive up; it adds to
the wheel–rail penetration (a bump pushes wheel and rail together).

The random profiles follow the German high-speed track spectra (one-sided, per rail):

    S(Ω) = A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))   [m² / (rad/m)],

Ω_c = 0.8246 rad/m, Ω_r = 0.0206 rad/m, A_v = 4.032e-7 m rad ("low" irregularity) or
1.080e-6 m rad ("high"). They are drawn as a sum of cosines with random phases,
r(x) = Σ √(2 S(Ω_k) ΔΩ) cos(Ω_k x + φ_k), over wavelengths ``wavelengths`` (1 m to 50 m by
default): the mean square is ∫ S dΩ over that band.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from clmfit.checks import check_count
from clmfit.errors import InputError

#: Largest rail-top height of a profile [m]: track irregularities are millimetres; beyond
#: ±50 mm a profile is a unit mistake (mm for m) or no rail at all, and the Hertz contact and the
#: small-displacement track model would not hold.
MAX_HEIGHT_M = 0.05
#: Most samples of a profile (a 100 km profile at 1 cm would be 1e7).
MAX_SAMPLES = 2_000_000

#: Spectrum name → A_v [m rad]; Ω_c, Ω_r below.
GERMAN_PSD = {"german-low": 4.032e-7, "german-high": 1.080e-6}
OMEGA_C = 0.8246
OMEGA_R = 0.0206


@dataclass(frozen=True)
class Irregularity:
    """A rail profile sampled at increasing positions, linearly interpolated.

    Attributes
    ----------
    x : numpy.ndarray
        Positions [m].
    z : numpy.ndarray
        Rail-top height [m], positive up; zero outside the sampled range.
    source : str
        File name or spectrum name.
    seed : int or None
        Seed of a random profile.
    stated : dict or None
        What a drawn profile states about itself (spectrum, coherence, band, contact filter:
        :meth:`clmfit.run.rail_profiles.RailProfiles.stated`).
    cosines : tuple or None
        A drawn profile's cosines (amplitudes [m], wavenumbers [rad/m], phases at x = 0 [rad]):
        z ≈ Σ A cos(Ω x + φ) (the samples interpolate it). The run starts its vehicles in their
        steady response to them (:mod:`clmfit.run.train_start`); None for a measured profile.
    """

    x: np.ndarray
    z: np.ndarray
    source: str
    seed: int | None = None
    stated: dict | None = None
    cosines: tuple | None = None

    def __post_init__(self):
        x, z = np.asarray(self.x, dtype=float), np.asarray(self.z, dtype=float)
        where = f"irregularity {self.source}"
        if x.ndim != 1 or x.shape != z.shape or x.size < 2:
            raise InputError(f"{where}: expected at least 2 positions and heights of equal count",
                             field="irregularity")
        if x.size > MAX_SAMPLES:
            raise InputError(f"{where}: {x.size} samples, expected at most {MAX_SAMPLES}",
                             field="irregularity")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
            raise InputError(f"{where}: positions and heights must be finite numbers",
                             field="irregularity")
        if np.any(np.diff(x) <= 0):
            raise InputError(f"{where}: positions must increase strictly", field="irregularity")
        k = int(np.argmax(np.abs(z)))
        if abs(z[k]) > MAX_HEIGHT_M:
            raise InputError(
                f"{where}: height {z[k]:g} m at x = {x[k]:g} m; expected at most "
                f"{MAX_HEIGHT_M:g} m either way (heights are in metres: 1 mm is 0.001)",
                field="irregularity")

    def __call__(self, x) -> np.ndarray:
        """Height at positions ``x`` [m]."""
        return np.interp(np.asarray(x, dtype=float), self.x, self.z, left=0.0, right=0.0)


def german_psd(omega, a_v: float) -> np.ndarray:
    """One-sided German track spectrum S(Ω) [m²/(rad/m)] at wavenumbers Ω [rad/m].

    Parameters
    ----------
    omega : array_like
        Wavenumbers Ω [rad/m].
    a_v : float
        Roughness coefficient A_v [m² rad/m].

    Returns
    -------
    numpy.ndarray
        S(Ω), shaped like ``omega``.
    """
    w2 = np.asarray(omega, dtype=float) ** 2
    return a_v * OMEGA_C**2 / ((w2 + OMEGA_R**2) * (w2 + OMEGA_C**2))


def random_profile(name: str, length: float, seed: int = 0, wavelengths=(1.0, 50.0),
                   dx: float = 0.01, n_waves: int = 400) -> Irregularity:
    """A random profile from a German spectrum.

    Parameters
    ----------
    name : str
        ``german-low`` or ``german-high``.
    length : float
        Length of rail to cover from x = 0 [m].
    seed : int
        Seed of ``numpy.random.default_rng``.
    wavelengths : (float, float)
        Shortest and longest wavelength [m].
    dx : float
        Sampling step [m].
    n_waves : int
        Number of cosines.

    Returns
    -------
    Irregularity
        Positions [m] and heights [m] of the profile, with its name and seed.
    """
    if name not in GERMAN_PSD:
        raise InputError(
            f"irregularity {name!r}: expected a CSV file or one of {', '.join(GERMAN_PSD)}",
            field="irregularity")
    check_count(seed, "seed", 0)
    lo, hi = wavelengths
    if not 0 < lo < hi:
        raise InputError(
            f"irregularity wavelengths {wavelengths!r}: expected 0 < shortest < longest"
        )
    rng = np.random.default_rng(seed)
    edges = np.linspace(2 * np.pi / hi, 2 * np.pi / lo, n_waves + 1)
    omega = 0.5 * (edges[1:] + edges[:-1])
    amp = np.sqrt(2 * german_psd(omega, GERMAN_PSD[name]) * np.diff(edges))
    phase = rng.uniform(0, 2 * np.pi, n_waves)
    n = math.floor(length / dx + 1e-9) + 1
    if not 2 <= n <= MAX_SAMPLES:
        raise InputError(f"random profile of {length:g} m at {dx:g} m: {n} samples, expected 2 to "
                         f"{MAX_SAMPLES}")
    x = np.arange(0.0, length + dx, dx)
    return Irregularity(x=x, z=sum_of_cosines(x, amp, omega, phase), source=name, seed=seed)


def sum_of_cosines(x, amplitude, omega, phase) -> np.ndarray:
    """Σ_k A_k cos(Ω_k x + φ_k) at positions ``x``, in blocks of positions.

    Parameters
    ----------
    x : numpy.ndarray
        Positions [m].
    amplitude, omega, phase : numpy.ndarray
        Amplitudes [m], wavenumbers [rad/m] and phases [rad] of the cosines.

    Returns
    -------
    numpy.ndarray
        The heights [m].
    """
    z = np.empty_like(x)
    for i in range(0, x.size, 4096):  # the cosines of all waves at once are big
        xb = x[i:i + 4096]
        z[i:i + 4096] = (amplitude[None, :] * np.cos(np.outer(xb, omega) + phase[None, :])
                         ).sum(axis=1)
    return z

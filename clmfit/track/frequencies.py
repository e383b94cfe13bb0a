"""The frequency grid of a receptance: its default band and its points, written once.

``clmfit receptance`` and ``clmfit report`` both ask for a band (each may be left to its
default) and lay 1 Hz (or ``df``) steps over it; with soil spectra the default band is held
inside the spectra (the half-space needs them).
"""

from __future__ import annotations

import math

import numpy as np

#: Default band of a receptance [Hz].
DEFAULT_FMIN_HZ = 1.0
DEFAULT_FMAX_HZ = 300.0
#: Highest frequency of a receptance [Hz]: the Euler–Bernoulli rail on discrete supports is
#: meant for a few kHz at most (``clmfit receptance --fmax`` and :func:`track_receptance`).
MAX_RECEPTANCE_HZ = 10_000.0


def receptance_band(fmin_hz: float | None, fmax_hz: float | None, spectra=None,
                    to_spectra_fmax: bool = False) -> tuple[float, float]:
    """The band asked for, each end left as None taking its default [Hz].

    Parameters
    ----------
    fmin_hz, fmax_hz : float or None
        The ends given [Hz]; None: :data:`DEFAULT_FMIN_HZ` (or the spectra's lowest frequency
        if higher) and :data:`DEFAULT_FMAX_HZ` (or the spectra's highest if lower).
    spectra : clmfit.spectra.Spectra, optional
        Soil spectra the band must lie in.
    to_spectra_fmax : bool
        Default the highest frequency to the spectra's highest, whatever it is.

    Returns
    -------
    lo, hi : float
        The band [Hz].
    """
    lo, hi = DEFAULT_FMIN_HZ, DEFAULT_FMAX_HZ
    if spectra is not None:
        first, last = float(spectra.freq_hz[0]), float(spectra.freq_hz[-1])
        lo = max(lo, first)
        hi = last if to_spectra_fmax else min(hi, last)
    return (lo if fmin_hz is None else fmin_hz), (hi if fmax_hz is None else fmax_hz)


def frequency_count(fmin_hz: float, fmax_hz: float, df_hz: float = 1.0) -> float:
    """Points of :func:`frequency_grid` [-], as a float (inf for a vanishing step).

    A float first, so that a tiny step does not build a huge integer or array.

    Parameters
    ----------
    fmin_hz, fmax_hz : float
        First and last frequency [Hz].
    df_hz : float
        The step [Hz] (default 1).

    Returns
    -------
    float
        The number of points.
    """
    steps = (fmax_hz - fmin_hz) / df_hz + 1e-9
    return float(math.floor(steps) + 1) if math.isfinite(steps) else math.inf


def frequency_grid(fmin_hz: float, fmax_hz: float, df_hz: float = 1.0) -> np.ndarray:
    """fmin, fmin + df, …, up to fmax (included when on the grid, to 1e-9 of a step) [Hz].

    Parameters
    ----------
    fmin_hz, fmax_hz : float
        First and last frequency [Hz].
    df_hz : float
        The step [Hz] (default 1).

    Returns
    -------
    numpy.ndarray
        The frequencies [Hz].
    """
    n = int(frequency_count(fmin_hz, fmax_hz, df_hz))
    return fmin_hz + df_hz * np.arange(n, dtype=float)

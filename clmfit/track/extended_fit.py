"""The extended CLM fitted for a track: :func:`fit_clm_extended`, and what the track feels of it.

The extended CLM is chosen by the error of the track it makes, not of the impedance alone: the
point receptance of the rail, above a sleeper and at mid-span, of a track (default
:class:`clmfit.track.parameters.TrackParameters`) on the model against the same track on the
soil's own compliance C(θ, ω) = Σ_j X_j e^{ijθ}. Both use the same trapezoid rule of
:data:`N_THETA` Floquet phases (:func:`clmfit.track.receptance.cell_response`), so the
comparison is of the foundations, and the rule's own error (far below the model's at this
N with the track's damping) is common to both. The fit itself, which tries the sizes against
this error, is :func:`clmfit.extended.fit.fit_sized`.
"""

from __future__ import annotations

import numpy as np

from clmfit.extended.fit import DEFAULT_FMAX_HZ, checked_band, fit_sized
from clmfit.extended.result import ExtendedCalibrationResult
from clmfit.spectra import Spectra
from clmfit.track.parameters import track_arg
from clmfit.track.receptance import POSITIONS, cell_response

#: Floquet phases of the trapezoid rule of the error estimate.
N_THETA = 64


def phases(n_theta: int = N_THETA) -> np.ndarray:
    """The trapezoid rule's phases 2πi/N − π, i = 0…N−1 [rad]."""
    return 2 * np.pi * np.arange(n_theta) / n_theta - np.pi


def point_receptances(track, omega, compliance, theta) -> dict:
    """Rail point receptance [m/N] above a sleeper and at mid-span, each shape (nf,).

    Parameters
    ----------
    track : TrackParameters
    omega : numpy.ndarray, shape (nf,)
        Circular frequencies [rad/s].
    compliance : numpy.ndarray, shape (nf, nt)
        Foundation compliance C_f(θ, ω) [m/N] at the phases ``theta``.
    theta : numpy.ndarray, shape (nt,)
        The trapezoid rule's phases (:func:`phases`) [rad].
    """
    return {name: cell_response(track, omega, compliance, theta,
                                frac * track.spacing)["load"].mean(axis=1)
            for name, frac in POSITIONS.items()}


def receptance_errors(model_alpha: dict, reference_alpha: dict) -> tuple[float, float]:
    """RMS and largest relative error of |α| over the band, the worse of the positions."""
    rms, top = 0.0, 0.0
    for name, ref in reference_alpha.items():
        e = np.abs(np.abs(model_alpha[name]) / np.abs(ref) - 1)
        rms, top = max(rms, float(np.sqrt(np.mean(e**2)))), max(top, float(e.max()))
    return rms, top


def receptance_error(track, band: Spectra):
    """The error of the track on a foundation against the same track on the soil of ``band``.

    Returns
    -------
    callable
        ``error(stiffness) -> (rms, largest)`` (:func:`receptance_errors`) of the track on the
        foundation ``stiffness(theta)``, its P(θ, ω) [N/m] at the trapezoid rule's phases
        ``theta`` [rad] (:func:`phases`), shape (nf, nθ); the track on the soil is computed
        once, here.
    """
    omega = band.omega
    theta = phases()
    reference = point_receptances(track, omega, band.X @ np.exp(1j * np.outer(band.j, theta)),
                                  theta)

    def error(stiffness):
        return receptance_errors(point_receptances(track, omega, 1.0 / stiffness(theta), theta),
                                 reference)

    return error


def fit_clm_extended(spectra: Spectra, neighbours: int | None = None, order: int | None = None,
                     tolerance: float = 0.01, fit_fmin_hz: float | None = None,
                     fit_fmax_hz: float | None = DEFAULT_FMAX_HZ,
                     track=None) -> ExtendedCalibrationResult:
    """Fit the extended CLM to the soil's Floquet impedance, choosing its size.

    Parameters
    ----------
    spectra : Spectra
        Soil spectra X_j(ω) [m/N].
    neighbours : int, optional
        Coupling orders K (foundations j ± 1 … j ± K); chosen when None.
    order : int, optional
        Number of poles of every P_k (a complex pair counts two); chosen when None.
    tolerance : float
        Largest RMS relative error of the track's rail receptance (above a sleeper and at
        mid-span) against the track on the soil; the largest error may reach 3× it.
    fit_fmin_hz, fit_fmax_hz : float, optional
        The band [Hz] (default: the spectra's lowest frequency to 100 Hz).
    track : TrackParameters, optional
        The track of the error estimate (default :class:`clmfit.TrackParameters()`).

    Returns
    -------
    ExtendedCalibrationResult

    Raises
    ------
    InputError
        A band, size or tolerance out of range, or spectra that cannot be inverted.
    """
    band = checked_band(spectra, fit_fmin_hz, fit_fmax_hz, neighbours, order, tolerance)
    track = track_arg(track, default=True)
    return fit_sized(band, lambda b: receptance_error(track, b), track, neighbours, order,
                     tolerance, fit_fmin_hz, fit_fmax_hz)

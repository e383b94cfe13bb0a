"""What a track feels of a foundation model: its rail receptance against the half-space's.

The extended CLM is chosen by the error of the track it makes, not of the impedance alone: the
point receptance of the rail, above a sleeper and at mid-span, of a track (default
:class:`clmfit.track.parameters.TrackParameters`) on the model against the same track on the
soil's own compliance C(θ, ω) = Σ_j X_j e^{ijθ}. Both use the same trapezoid rule of
:data:`N_THETA` Floquet phases (:func:`clmfit.track.receptance.cell_response`), so the
comparison is of the foundations, and the rule's own error (far below the model's at this
N with the track's damping) is common to both.
"""

from __future__ import annotations

import numpy as np

from clmfit.track.receptance import POSITIONS, cell_response

#: Floquet phases of the trapezoid rule of the error estimate.
N_THETA = 64


def phases(n_theta: int = N_THETA) -> np.ndarray:
    """The trapezoid rule's phases 2πi/N − π, i = 0…N−1 [rad].

    Parameters
    ----------
    n_theta : int
        Number of phases N (default :data:`N_THETA`).

    Returns
    -------
    numpy.ndarray, shape (N,)
        The phases [rad].
    """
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

    Returns
    -------
    dict of str to numpy.ndarray of complex
        α [m/N] keyed ``sleeper`` and ``midspan``.
    """
    return {name: cell_response(track, omega, compliance, theta,
                                frac * track.spacing)["load"].mean(axis=1)
            for name, frac in POSITIONS.items()}


def receptance_errors(model_alpha: dict, reference_alpha: dict) -> tuple[float, float]:
    """RMS and largest relative error of |α| over the band, the worse of the positions.

    Parameters
    ----------
    model_alpha, reference_alpha : dict of str to numpy.ndarray
        Receptances [m/N] of the chain and of the reference, by position.

    Returns
    -------
    rms, largest : float
        Relative errors [-].
    """
    rms, top = 0.0, 0.0
    for name, ref in reference_alpha.items():
        e = np.abs(np.abs(model_alpha[name]) / np.abs(ref) - 1)
        rms, top = max(rms, float(np.sqrt(np.mean(e**2)))), max(top, float(e.max()))
    return rms, top

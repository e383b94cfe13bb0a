"""Vibration measures of a velocity time history: PPV, running RMS, one-third-octave levels.

One-third-octave bands are the base-10 bands of IEC 61260-1 / ANSI S1.11: centres
f_c = 10^{n/10} Hz, edges f_c·10^{∓1/20}. Each band is a Butterworth band-pass of order 3
(a sixth-order filter, IEC class 1 shape near the centre) from :func:`scipy.signal.butter`,
applied causally to the time history in second-order sections; the level is the RMS of the
filtered signal over the whole record, in dB re 1e-9 m/s. Filtering the time history (rather
than summing FFT bins) is what a vibration analyser does, and it keeps the filter's skirts:
a tone at a band centre reads its own level there and about 18 dB less one band away.
"""

from __future__ import annotations

import math

import numpy as np

#: Reference velocity of the levels [m/s].
V_REF = 1e-9
#: Running-RMS window [s].
RMS_WINDOW_S = 1.0
#: Butterworth order of each band filter.
BAND_ORDER = 3


def _scale(v) -> np.ndarray:
    """max |v| along the last axis (1 where v is all zero), kept for broadcasting: RMS values
    are computed on v / scale, so that squaring a velocity of any finite size cannot overflow.
    """
    s = np.max(np.abs(v), axis=-1, keepdims=True)
    return np.where(s > 0, s, 1.0)


def ppv_mms(v) -> np.ndarray:
    """Peak particle velocity max |v| [mm/s] along the last axis of v [m/s].

    Parameters
    ----------
    v : array_like
        Velocities [m/s], time along the last axis.

    Returns
    -------
    numpy.ndarray
        PPV [mm/s], one per history.
    """
    return 1e3 * np.max(np.abs(v), axis=-1)


def running_rms_max_mms(v, dt: float, window_s: float = RMS_WINDOW_S) -> np.ndarray:
    """Largest RMS of v over any window of ``window_s`` (the whole record if shorter) [mm/s].

    Parameters
    ----------
    v : numpy.ndarray, shape (..., nt)
        Velocity [m/s].
    dt : float
        Time step [s].
    window_s : float
        Window length [s].

    Returns
    -------
    numpy.ndarray
        The largest running RMS [mm/s], one per history.
    """
    v = np.asarray(v, dtype=float)
    n = max(1, min(v.shape[-1], round(window_s / dt)))
    s = _scale(v)
    u = v / s
    c = np.cumsum(np.concatenate([np.zeros((*v.shape[:-1], 1)), u * u], axis=-1), axis=-1)
    mean = (c[..., n:] - c[..., :-n]) / n
    return 1e3 * s[..., 0] * np.sqrt(np.maximum(mean.max(axis=-1), 0.0))


def band_centres(f_lo: float, f_hi: float) -> np.ndarray:
    """Base-10 one-third-octave centres 10^{n/10} from the band holding f_lo to the one
    holding f_hi [Hz].

    Parameters
    ----------
    f_lo, f_hi : float
        Lowest and highest frequency to cover [Hz], > 0.

    Returns
    -------
    numpy.ndarray
        The exact centres [Hz].
    """
    n0 = round(10 * math.log10(f_lo))
    n1 = round(10 * math.log10(f_hi))
    return 10.0 ** (np.arange(n0, n1 + 1) / 10.0)


#: The nominal mid-band frequencies of one decade of one-third-octave bands (IEC 61260-1,
#: base 10): the labels of the exact centres 10^{n/10} (3.98 Hz is "the 4 Hz band").
NOMINAL_DECADE = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)


def nominal_centre(fc: float) -> str:
    """The nominal label of the one-third-octave band with exact centre ``fc`` [Hz]
    (IEC 61260-1): ``"4"`` for 3.98 Hz, ``"31.5"`` for 31.6 Hz, ``"0.8"`` for 0.794 Hz.

    Parameters
    ----------
    fc : float
        Exact centre of the band [Hz].

    Returns
    -------
    str
        The nominal label.
    """
    if not math.isfinite(fc) or fc <= 0:
        return f"{fc:g}"
    n = round(10 * math.log10(fc))
    decade, step = divmod(n, 10)
    return f"{round(NOMINAL_DECADE[step] * 10.0 ** decade, 6):g}"


def third_octave_levels(v, dt: float, centres) -> np.ndarray:
    """Velocity levels L_v = 20 log10(v_rms / 1e-9) in each band [dB].

    Parameters
    ----------
    v : numpy.ndarray, shape (..., nt)
        Velocity [m/s].
    dt : float
        Time step [s]; every band's upper edge must lie below the Nyquist frequency.
    centres : array_like
        Band centres [Hz] (:func:`band_centres`).

    Returns
    -------
    numpy.ndarray, shape (..., n_bands)
    """
    from scipy import signal

    v = np.asarray(v, dtype=float)
    fs = 1.0 / dt
    s = _scale(v)
    u = v / s  # the filters are linear: filter u, scale the RMS back
    out = np.empty((*v.shape[:-1], len(centres)))
    for b, fc in enumerate(centres):
        edges = [fc * 10 ** -0.05, fc * 10 ** 0.05]
        sos = signal.butter(BAND_ORDER, edges, btype="bandpass", fs=fs, output="sos")
        y = signal.sosfilt(sos, u, axis=-1)
        with np.errstate(divide="ignore"):
            out[..., b] = 20 * (np.log10(s[..., 0]) + np.log10(np.mean(y * y, axis=-1)) / 2
                                - math.log10(V_REF))
    return out

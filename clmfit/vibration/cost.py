"""The cost of a free-field run, estimated before any work, and the check that refuses one too big.

:func:`vibration_cost` counts every array :func:`clmfit.vibration.ground_vibration` holds at
its peak (the forces' spectrum, one receiver's impulse responses and their spectrum with the
FFTs' own copies, the velocities and the copies the measures and the result make) and the time
of its FFTs, band filters and the CSV rows written; :func:`check_cost` refuses, with the
estimate and the limit in one line, a run over :data:`MAX_MEMORY_BYTES` or
:data:`MAX_SECONDS`. Measured (tracemalloc, 2 cores): the peak is 0.5 to 0.6 of the estimate
and the time 0.3 to 1.2 of it, from 3 MiB to 0.3 GiB.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from clmfit.errors import InputError

#: A run estimated to need more memory than this is refused [bytes].
MAX_MEMORY_BYTES = 2 * 2**30
#: A run estimated to take longer than this is refused [s] (the Thalys example: ~1 s).
MAX_SECONDS = 600.0
#: Cost model [s]: per sample of a real FFT per log2 of its length, per sample and band of
#: the band filters, per value of the time-history CSV (text formatting), the slow end on a
#: loaded 2-core machine.
FFT_S = 2e-9
FILTER_S = 2e-8
CSV_VALUE_S = 1.5e-6


@dataclass(frozen=True)
class VibrationCost:
    """The estimated cost of one free-field run.

    Attributes
    ----------
    memory_bytes : float
        Peak memory of the run's arrays [bytes].
    seconds : float
        Wall time, the time-history CSV included [s].
    n_fft : int
        Padded FFT length [samples].
    n_out : int
        Samples of each receiver's velocity.
    """

    memory_bytes: float
    seconds: float
    n_fft: int
    n_out: int

    def describe(self) -> str:
        """One phrase, e.g. ``~1.2 GiB and ~40 s (FFTs of 16777216 samples ...)``.

        Returns
        -------
        str
            The phrase.
        """
        return (f"~{self.memory_bytes / 2**30:.3g} GiB and ~{self.seconds:.3g} s (FFTs of "
                f"{self.n_fft} samples, {self.n_out} samples of velocity per receiver)")


def vibration_cost(forces_shape, n_receivers: int, transfer_shape, period: int, n_fft: int,
                   n_out: int, n_bands: int) -> VibrationCost:
    """The cost of :func:`clmfit.vibration.ground_vibration` from its sizes (no work).

    Parameters
    ----------
    forces_shape : (int, int)
        Time steps nt and foundations nj of the forces.
    n_receivers : int
        Receivers nr.
    transfer_shape : (int, int, int)
        Frequencies nf, distances and offsets nx of the transfer functions.
    period : int
        P = 1/(df·dt), the samples of one impulse response.
    n_fft : int
        Padded FFT length N.
    n_out : int
        Samples of each receiver's velocity.
    n_bands : int
        One-third-octave bands measured.

    Returns
    -------
    VibrationCost
    """
    nt, nj = forces_shape
    nf, _, nx = transfer_shape
    nr, P, N = n_receivers, period, n_fft
    spectrum = 16.0 * (N // 2 + 1) * nj  # F, and the spectrum of one receiver's h
    # one receiver: the table of iωH̃ and the three complex temporaries of its delay factor,
    # or h (irfft and its roll), hp, its spectrum and the FFT's copy of hp; H at the offsets
    # with the four temporaries of the interpolation
    receiver = max(4 * 16.0 * (P // 2 + 1) * nj,
                   2 * 8.0 * P * nj + 2 * 8.0 * N * nj + spectrum) + 5 * 16.0 * nf * max(nj, nx)
    velocity = 8.0 * nr * n_out
    # the FFT of the forces pads them (a copy of N samples) next to F; the measures hold about
    # four more copies of the velocities (squares, cumulative sum, the filtered record), the
    # result one, the CSV's table one more
    memory = max(spectrum + 8.0 * N * nj, spectrum + velocity + receiver,
                 6 * velocity) + 8.0 * nt * nj
    log_n = math.log2(max(N, 2))
    seconds = (FFT_S * log_n * (N * nj * (1 + 2 * nr) + 2 * P * nj * nr)
               + FILTER_S * n_bands * nr * n_out + CSV_VALUE_S * n_out * (nr + 1))
    return VibrationCost(memory, seconds, int(N), int(n_out))


def check_cost(cost: VibrationCost, max_bytes: float = MAX_MEMORY_BYTES,
               max_seconds: float = MAX_SECONDS) -> VibrationCost:
    """Raise :class:`InputError` for a run estimated beyond the limits; return ``cost``.

    Parameters
    ----------
    cost : VibrationCost
        The estimate.
    max_bytes : float
        Largest accepted memory [bytes] (default :data:`MAX_MEMORY_BYTES`).
    max_seconds : float
        Longest accepted time [s] (default :data:`MAX_SECONDS`).

    Returns
    -------
    VibrationCost
        ``cost``.
    """
    if not (cost.memory_bytes <= max_bytes and cost.seconds <= max_seconds):
        raise InputError(
            f"this free-field run would take {cost.describe()}; the limits are "
            f"{max_bytes / 2**30:.3g} GiB and {max_seconds:g} s: a coarser time step of the "
            "forces (down to 1/(2 f_top)), a larger df of the transfer, shorter forces, fewer "
            "foundations or receivers cost less")
    return cost

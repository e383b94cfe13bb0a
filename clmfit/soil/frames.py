"""The free-field transfer functions as a :class:`pandas.DataFrame` (conventions:
:mod:`clmfit.frames`).
"""

from __future__ import annotations

import numpy as np

from clmfit.frames import complex_columns, frame


def transfer_frame(self):
    """The transfer functions H(x, y, ω) as a long :class:`pandas.DataFrame`, one row per
    distance, offset and frequency (distances increasing, then offsets, then frequencies).

    Columns: ``y_m`` (distance from the track axis [m]), ``x_m`` (offset along the track from
    the loaded foundation [m]), ``freq_hz`` [Hz] and the vertical surface displacement per unit
    force as ``uz_re_m_per_n``, ``uz_im_m_per_n``, ``uz_abs_m_per_n`` [m/N] and
    ``uz_phase_deg`` [deg] (the names of the transfer CSV). ``attrs["units"]`` gives each
    column's unit, ``attrs["provenance"]`` the transfer functions' provenance.

    Returns
    -------
    pandas.DataFrame
    """
    nf, nd, nx = self.H.shape
    return frame([("y_m", np.repeat(self.y_m, nx * nf), "m"),
                  ("x_m", np.tile(np.repeat(self.x_m, nf), nd), "m"),
                  ("freq_hz", np.tile(self.freq_hz, nd * nx), "Hz"),
                  *complex_columns("uz", self.H.transpose(1, 2, 0).ravel(), "m_per_n", "m/N")],
                 self.provenance)


def dispersion_frame(self):
    """The dispersion curves as a long :class:`pandas.DataFrame`, one row per frequency and
    mode (frequencies increasing; the fundamental, mode 0, first within each): the rows and
    columns of the dispersion CSV.

    Columns: ``freq_hz`` [Hz], ``mode`` (0 the fundamental [-]), ``phase_velocity_m_s`` and
    ``group_velocity_m_s`` [m/s], NaN where the mode does not exist (below its cut-off, or
    leaky). ``attrs["units"]`` gives each column's unit, ``attrs["provenance"]`` the curves'
    provenance.

    Returns
    -------
    pandas.DataFrame
    """
    modes, nf = self.phase_velocity_m_s.shape
    return frame([("freq_hz", np.repeat(self.freq_hz, modes), "Hz"),
                  ("mode", np.tile(np.arange(modes), nf), "-"),
                  ("phase_velocity_m_s", self.phase_velocity_m_s.T.ravel(), "m/s"),
                  ("group_velocity_m_s", self.group_velocity_m_s.T.ravel(), "m/s")],
                 self.provenance)

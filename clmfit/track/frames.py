"""The track receptances as a :class:`pandas.DataFrame` (conventions: :mod:`clmfit.frames`)."""

from __future__ import annotations

import numpy as np

from clmfit.frames import LABEL, NUMBER, complex_columns, frame


def receptance_frame(self, transfer: bool = False):
    """The receptances as a long :class:`pandas.DataFrame`, one row per load position and
    frequency (positions in their order, frequencies increasing within each).

    Columns: ``foundation`` (its name: frames of several foundations concatenate into one
    table), ``position`` (the load position's name), ``offset_m`` (the load's distance past
    sleeper 0 [m]), ``freq_hz`` [Hz], ``n_theta`` (Floquet phases used [-]) and the rail
    receptance at the loaded point as ``receptance_re_m_per_n``, ``receptance_im_m_per_n``,
    ``receptance_abs_m_per_n`` [m/N] and ``receptance_phase_deg`` [deg].

    Parameters
    ----------
    transfer : bool
        Instead, the transfer receptances: one row per position, sleeper j and frequency, with
        the columns ``foundation``, ``position``, ``offset_m``, ``j`` (sleeper index [-]),
        ``x_m`` (its position j·spacing [m]), ``freq_hz`` and, for each of ``rail`` (above
        sleeper j), ``sleeper`` and ``ground`` (the foundation under it, zero for
        ``winkler``), the four columns ``rail_re_m_per_n``, ``rail_im_m_per_n``,
        ``rail_abs_m_per_n``, ``rail_phase_deg`` [m/N, deg].

    Returns
    -------
    pandas.DataFrame
        ``attrs["units"]`` gives each column's unit.
    """
    names, nf = list(self.point), self.freq_hz.size
    reps = nf * (self.j.size if transfer else 1)
    columns = [("foundation", np.repeat(self.foundation, reps * len(names)), LABEL),
               ("position", np.repeat(names, reps), LABEL),
               ("offset_m", np.repeat([self.offset_m[p] for p in names], reps), "m")]
    if transfer:
        nj = self.j.size
        columns += [("j", np.tile(np.repeat(self.j, nf), len(names)), NUMBER),
                    ("x_m", np.tile(np.repeat(self.j * self.track.spacing, nf), len(names)), "m"),
                    ("freq_hz", np.tile(self.freq_hz, nj * len(names)), "Hz")]
        for part in ("rail", "sleeper", "ground"):
            values = np.concatenate([getattr(self, part)[p].T.ravel() for p in names])
            columns += complex_columns(part, values, "m_per_n", "m/N")
    else:
        columns += [("freq_hz", np.tile(self.freq_hz, len(names)), "Hz"),
                    ("n_theta", np.tile(self.n_theta, len(names)), NUMBER),
                    *complex_columns("receptance", np.concatenate([self.point[p] for p in names]),
                                     "m_per_n", "m/N")]
    return frame(columns)

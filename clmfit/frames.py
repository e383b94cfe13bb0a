"""Results as :class:`pandas.DataFrame`: the frame builder, and the frames of the core's results.

Every ``to_dataframe`` of clmfit returns a tidy (long) frame: one row per frequency (or time)
and per foundation, receiver, load position or impedance, which such columns label, so that
``df[df.j == 0]`` or ``df.groupby("position")`` pick one curve. The conventions, the same in
every frame:

- column names in SI with their unit, as the CSV files name them: ``freq_hz``, ``x_m``,
  ``receptance_re_m_per_n``;
- a complex quantity ``q`` as four columns: ``q_re_<unit>``, ``q_im_<unit>`` (the object's
  values exactly: ``q_re + 1j * q_im`` is the array), ``q_abs_<unit>`` (the magnitude, what a
  log–log plot draws) and ``q_phase_deg`` (:func:`numpy.angle` in degrees, in (−180, 180]);
- ``df.attrs["units"]``: the unit of every column (``"-"`` for a count or an index, ``""`` for
  a label), ``df.attrs["provenance"]``: the object's provenance as a dict where it has one.

The builders here and in each package's ``frames`` module are the classes' ``to_dataframe``
methods (``to_dataframe = spectra_frame`` in the class body), hence their argument ``self``.
pandas is imported inside them only: ``import clmfit`` does not load it.
"""

from __future__ import annotations

import numpy as np

#: The unit of a column that holds a label (a position, a case, an impedance's name).
LABEL = ""
#: The unit of a dimensionless column (an index, a count).
NUMBER = "-"


def complex_columns(name: str, values, unit_name: str, unit: str) -> list[tuple]:
    """The four columns of a complex quantity: real and imaginary parts, magnitude, phase.

    Parameters
    ----------
    name : str
        Name of the quantity, the start of each column's name (``"receptance"``).
    values : array_like of complex
        Its values, one per row.
    unit_name : str
        The unit as written in a column name (``"m_per_n"``).
    unit : str
        The unit as :attr:`pandas.DataFrame.attrs` ``["units"]`` records it (``"m/N"``).

    Returns
    -------
    list of (str, numpy.ndarray, str)
        ``(column, values, unit)`` of ``name_re_…``, ``name_im_…``, ``name_abs_…`` and
        ``name_phase_deg``.
    """
    z = np.asarray(values, dtype=complex)
    return [(f"{name}_re_{unit_name}", z.real.copy(), unit),
            (f"{name}_im_{unit_name}", z.imag.copy(), unit),
            (f"{name}_abs_{unit_name}", np.abs(z), unit),
            (f"{name}_phase_deg", np.angle(z, deg=True), "deg")]


def frame(columns, provenance=None):
    """A :class:`pandas.DataFrame` of ``columns`` with their units (and provenance) in ``attrs``.

    Parameters
    ----------
    columns : sequence of (str, array_like, str)
        ``(name, values, unit)`` of each column, in order, all of one length.
    provenance : clmfit.provenance.Provenance, optional
        Recorded as ``attrs["provenance"]`` (:meth:`~clmfit.provenance.Provenance.to_dict`).

    Returns
    -------
    pandas.DataFrame
    """
    import pandas as pd

    df = pd.DataFrame({name: np.asarray(values) for name, values, _ in columns})
    df.attrs["units"] = {name: unit for name, _, unit in columns}
    if provenance is not None:
        df.attrs["provenance"] = provenance.to_dict()
    return df


def spectra_frame(self):
    """The spectra X_j(ω) as a long :class:`pandas.DataFrame`, one row per foundation and
    frequency (foundation j = −n first, frequencies increasing within each).

    Columns: ``j`` (foundation index [-]), ``x_m`` (its position j·spacing [m]), ``freq_hz``
    [Hz] and the displacement per unit force X_j as ``uz_re_m_per_n``, ``uz_im_m_per_n``,
    ``uz_abs_m_per_n`` [m/N], ``uz_phase_deg`` [deg] (the names of the spectra CSV).
    ``attrs["units"]`` gives each column's unit, ``attrs["provenance"]`` the spectra's
    provenance.

    Returns
    -------
    pandas.DataFrame
    """
    nf, nr = self.freq_hz.size, self.j.size
    return frame([("j", np.repeat(self.j, nf), NUMBER),
                  ("x_m", np.repeat(self.x_m, nf), "m"),
                  ("freq_hz", np.tile(self.freq_hz, nr), "Hz"),
                  *complex_columns("uz", self.X.T.ravel(), "m_per_n", "m/N")],
                 self.provenance)


def calibration_frame(self):
    """The fitted curves as a long :class:`pandas.DataFrame`: each impedance measured and as
    the fitted model gives it, one row per impedance and frequency.

    Columns: ``impedance`` (``"P1"``, ``"P2"``; ``"P0"`` for a Lysmer fit), ``freq_hz`` [Hz],
    the measured impedance ``data_re_n_per_m``, ``data_im_n_per_m``, ``data_abs_n_per_m``
    [N/m], ``data_phase_deg`` [deg] and the model's (:meth:`evaluate`) ``model_re_n_per_m``,
    ``model_im_n_per_m``, ``model_abs_n_per_m``, ``model_phase_deg``. ``attrs["units"]`` gives
    each column's unit, ``attrs["provenance"]`` the calibration's provenance.

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    InputError
        The result holds no curves (read from a file that has only the parameters).
    """
    from clmfit.errors import InputError

    if not self.has_curves:
        where = self.loaded_from or self.source or "this calibration"
        raise InputError(f"{where}: the file holds no curves (only the parameters), so there "
                         "is no table of them; save the calibration with "
                         "CalibrationResult.save to keep them")
    model = self.evaluate(self.freq_hz)
    keys, nf = list(self.data), self.freq_hz.size
    return frame([("impedance", np.repeat(keys, nf), LABEL),
                  ("freq_hz", np.tile(self.freq_hz, len(keys)), "Hz"),
                  *complex_columns("data", np.concatenate([self.data[k] for k in keys]),
                                   "n_per_m", "N/m"),
                  *complex_columns("model", np.concatenate([model[k] for k in keys]),
                                   "n_per_m", "N/m")],
                 self.provenance)

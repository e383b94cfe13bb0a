"""The extended CLM's calibration as a :class:`pandas.DataFrame` (conventions:
:mod:`clmfit.frames`).
"""

from __future__ import annotations

import numpy as np

from clmfit.frames import complex_columns, frame


def extended_calibration_frame(self):
    """The fitted impedances as a long :class:`pandas.DataFrame`: the soil's 1/C and the
    extended chain's P(θ, ω) on the fit grid, one row per phase and frequency (phases in the
    order of ``theta``, frequencies increasing within each).

    Columns: ``theta_rad`` (the Floquet phase θ [rad]), ``freq_hz`` [Hz], the soil impedance
    ``data_re_n_per_m``, ``data_im_n_per_m``, ``data_abs_n_per_m`` [N/m], ``data_phase_deg``
    [deg] and the model's (:meth:`clmfit.ExtendedCLM.stiffness`) ``model_re_n_per_m``,
    ``model_im_n_per_m``, ``model_abs_n_per_m``, ``model_phase_deg``. ``attrs["units"]`` gives
    each column's unit, ``attrs["provenance"]`` the calibration's provenance.

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    InputError
        The result holds no curves (read from a file saved without them).
    """
    from clmfit.errors import InputError

    if self.data.size == 0:
        raise InputError(f"{self.loaded_from or self.source}: the file holds no curves, so "
                         "there is no table of them; save the calibration with curves=True "
                         "to keep them")
    nf, nt = self.freq_hz.size, self.theta.size
    model = self.model.stiffness(2 * np.pi * self.freq_hz, self.theta)
    return frame([("theta_rad", np.repeat(self.theta, nf), "rad"),
                  ("freq_hz", np.tile(self.freq_hz, nt), "Hz"),
                  *complex_columns("data", self.data.T.ravel(), "n_per_m", "N/m"),
                  *complex_columns("model", np.asarray(model).T.ravel(), "n_per_m", "N/m")],
                 self.provenance)

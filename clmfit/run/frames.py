"""The time histories of a vehicle run as a :class:`pandas.DataFrame` (conventions:
:mod:`clmfit.frames`).
"""

from __future__ import annotations

import numpy as np

from clmfit.frames import LABEL, frame

#: The histories: column, attribute of :class:`~clmfit.run.simulation_result.SimulationResult`
#: (with the column of ``z_vehicle``), unit. The names of the time-history CSV.
HISTORIES = (
    ("t_s", "t", None, "s"),
    ("x_wheel_m", "x_wheel", None, "m"),
    ("rail_deflection_down_m", "rail_ref", None, "m"),
    ("sleeper_deflection_down_m", "sleeper_ref", None, "m"),
    ("foundation_deflection_down_m", "foundation_ref", None, "m"),
    ("rail_under_wheel_down_m", "rail_wheel", None, "m"),
    ("contact_force_n", "contact_force", None, "N"),
    ("z_body_down_m", "z_vehicle", 0, "m"),
    ("z_bogie_down_m", "z_vehicle", 1, "m"),
    ("z_wheel_down_m", "z_vehicle", 2, "m"),
    ("irregularity_height_up_m", "irregularity", None, "m"),
)


def histories_frame(self):
    """The time histories of every case as a long :class:`pandas.DataFrame`, one row per case
    and time step (the cases in the run's order).

    Columns: ``case`` (its label, e.g. ``clm k_b/k_f=2``), ``foundation``, ``t_s`` [s],
    ``x_wheel_m`` (wheel position [m]), the deflections at the reference sleeper (positive
    down) ``rail_deflection_down_m``, ``sleeper_deflection_down_m``,
    ``foundation_deflection_down_m`` [m], the rail under the (lead) wheel
    ``rail_under_wheel_down_m`` [m], the lead axle's ``contact_force_n`` [N] (positive in
    compression), the vehicle ``z_body_down_m``, ``z_bogie_down_m``, ``z_wheel_down_m`` [m]
    and ``irregularity_height_up_m`` [m] (positive up): the columns of the time-history CSV
    (:meth:`save_csv`). ``attrs["units"]`` gives each column's unit, ``attrs["provenance"]``
    the run's provenance (when it has one).

    Returns
    -------
    pandas.DataFrame
    """
    sizes = [r.t.size for r in self.results]
    columns = [("case", np.repeat([c.label for c in self.cases], sizes), LABEL),
               ("foundation", np.repeat([r.foundation for r in self.results], sizes), LABEL)]
    for name, attr, col, unit in HISTORIES:
        parts = [getattr(r, attr) if col is None else getattr(r, attr)[:, col]
                 for r in self.results]
        columns.append((name, np.concatenate(parts), unit))
    return frame(columns, self.provenance)

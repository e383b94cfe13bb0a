"""The files of a vehicle run: the time-history CSV and the JSON summary (``clmfit simulate``).

Deflections and vehicle displacements are positive down in both; the irregularity height is
positive up. Both are written through :func:`clmfit.io.atomic.atomic_write` (``-``: standard
output).
"""

from __future__ import annotations

import csv
import json

from clmfit.errors import SolverError
from clmfit.io.atomic import atomic_write

#: Columns of the time-history CSV; deflections positive down, the irregularity positive up.
CSV_COLUMNS = ("t_s", "x_wheel_m", "rail_deflection_down_m", "sleeper_deflection_down_m",
               "foundation_deflection_down_m", "rail_under_wheel_down_m", "contact_force_n",
               "z_body_down_m", "z_bogie_down_m", "z_wheel_down_m", "irregularity_height_up_m")
#: The sign convention, as the JSON summary states it.
SIGN_CONVENTION = "deflections and vehicle displacements positive down"


def write_simulation_csv(path, cases, results, provenance=None) -> None:
    """Time histories of every case, one row per time step, :data:`CSV_COLUMNS` [SI].

    Parameters
    ----------
    path : str or os.PathLike
        Output file (``-``: standard output).
    cases : sequence of clmfit.run.run_cases.RunCase
        With several, a first column ``case`` holds each row's case label.
    results : sequence of clmfit.run.integrate.SimulationResult
        One per case.
    provenance : clmfit.provenance.Provenance, optional
        Written first, on a ``# provenance:`` line, with one ``# set:`` line per case (the set
        it ran and where it comes from).
    """
    multi = len(results) > 1
    with atomic_write(path) as fh:
        if provenance is not None:
            fh.write(f"# provenance: {provenance.to_text()}\n")
        for c in cases:
            fh.write(f"# set: {c.label}: {c.note}\n")
        w = csv.writer(fh, lineterminator="\n")
        w.writerow((("case",) if multi else ()) + CSV_COLUMNS)
        for c, r in zip(cases, results, strict=True):
            cols = (r.t, r.x_wheel, r.rail_ref, r.sleeper_ref, r.foundation_ref, r.rail_wheel,
                    r.contact_force, r.z_vehicle[:, 0], r.z_vehicle[:, 1], r.z_vehicle[:, 2],
                    r.irregularity)
            for row in zip(*cols, strict=True):
                vals = [f"{v:.9g}" for v in row]
                w.writerow(([c.label] if multi else []) + vals)


def simulation_summary(cases, results, comparison, wall_s: float, irregularity=None,
                       train=None) -> dict:
    """The JSON summary of a run: one case's figures, or every case's and the comparison.

    Parameters
    ----------
    cases, results : sequences of RunCase and SimulationResult
    comparison : sequence of clmfit.run.vehicle_run.RunComparison
    wall_s : float
        Wall time of all runs [s].
    irregularity : clmfit.run.irregularity.Irregularity, optional
    train : clmfit.run.train.Train, optional
        With several axles: its layout (``train``).

    Returns
    -------
    dict
        The summary.
    """
    multi = train is not None and train.n_axles > 1

    def one(c, r):
        d = r.summary()
        d["soil_ratio"] = c.ratio
        d["soil_note"] = c.note
        d["lysmer_set"] = c.lysmer_set
        d["soil"] = c.soil.as_dict() if c.soil is not None else None
        return d

    items = [one(c, r) for c, r in zip(cases, results, strict=True)]
    if len(items) == 1:
        data = items[0]
    else:
        data = {"cases": items, "comparison": [row.as_dict() for row in comparison],
                "dt_s": results[0].dt, "simulated_s": sum(r.simulated_s for r in results),
                "wall_s": wall_s, "static_wheel_load_n": results[0].static_wheel_load,
                "max_rail_deflection_down_m": max(r.max_rail_deflection for r in results),
                "max_contact_force_n": max(r.max_contact_force for r in results)}
    if multi:
        data["train"] = {"name": train.name, "axles": train.n_axles,
                         "offsets_m": list(train.offsets_m),
                         "axle_loads_n": list(train.axle_loads_n), "length_m": train.length_m,
                         "source": train.source}
    data["sign_convention"] = SIGN_CONVENTION
    if irregularity is not None:
        data["irregularity"] = {"source": irregularity.source, "seed": irregularity.seed}
    return data


def write_simulation_json(path, summary: dict) -> None:
    """Write a run's summary (:func:`simulation_summary`) as indented JSON.

    Parameters
    ----------
    path : str or os.PathLike
        The JSON file to write (replaced atomically; ``-`` for standard output).
    summary : dict
        The summary.

    Raises
    ------
    SolverError
        The summary holds a non-finite number (nothing is written).
    """
    try:
        text = json.dumps(summary, indent=2, allow_nan=False)
    except ValueError:
        raise SolverError("the run's summary holds a non-finite number; --json not "
                          "written") from None
    with atomic_write(path) as fh:
        fh.write(text + "\n")


def read_simulation_json(path) -> dict:
    """A run's JSON summary, read back (bounded reader; no NaN or Infinity).

    Parameters
    ----------
    path : str or os.PathLike
        The summary JSON.

    Returns
    -------
    dict
        The summary.
    """
    from clmfit.io.text import read_json

    return read_json(path, "vehicle-run summary")

"""The JSON summary of a vehicle run as a plain dict (``clmfit simulate --json``).

The file itself is written by :mod:`clmfit.io.simulation_files` (format ``run-json``).
"""

from __future__ import annotations

#: The sign convention, as the JSON summary states it.
SIGN_CONVENTION = "deflections and vehicle displacements positive down"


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

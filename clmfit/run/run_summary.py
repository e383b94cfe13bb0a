"""The JSON summary of a vehicle run as a plain dict (``clmfit simulate --json``).

The file itself is written by :mod:`clmfit.io.simulation_files` (format ``run-json``).
"""

from __future__ import annotations

from clmfit.run.train_start import start_words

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
        d["soil"] = (None if c.soil is None else c.soil.to_dict()
                     if c.foundation == "clm-chains" else c.soil.as_dict())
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
                         "source": train.source, "vehicle_model": vehicle_model(train)}
    data["sign_convention"] = SIGN_CONVENTION
    if irregularity is not None:
        data["irregularity"] = excitation_fields(irregularity)
    return data


def excitation_fields(irregularity) -> dict:
    """What a run's rail and wheels were: the profile's source, seed, what it states of itself
    and how the vehicles start on it (the JSON summary's ``irregularity``, the forces CSV's
    excitation header).

    Parameters
    ----------
    irregularity : object
        The run's profile (an :class:`~clmfit.run.irregularity.Irregularity` or an excitation
        carrying one).

    Returns
    -------
    dict
        ``source``, ``seed``, the profile's ``stated`` fields and ``vehicle_start``.
    """
    return {"source": irregularity.source, "seed": irregularity.seed,
            **(getattr(irregularity, "stated", None) or {}),
            "vehicle_start": start_words(irregularity)}


def vehicle_model(train) -> dict:
    """What the run's vehicles are, for a summary: whole vehicles (with their own modes) or
    independent half-bogie axles.

    Parameters
    ----------
    train : clmfit.run.train.Train
        The train.

    Returns
    -------
    dict
        ``kind`` and, for whole vehicles, the counts and the eigenfrequency range of each
        kind of mode [Hz].
    """
    if getattr(train, "model", None) is None:
        return {"kind": "half-bogie axles",
                "description": "each axle an independent half-bogie (car-body share, "
                               "bogie-frame share, wheelset); no pitch; one rail carries half"}
    return train.model.as_dict()


def vehicle_model_text(train) -> str:
    """One line naming the vehicle model of a run (the report's and the printout's words).

    Parameters
    ----------
    train : clmfit.run.train.Train or None
        The train (None: the paper's single half-bogie).

    Returns
    -------
    str
        The line.
    """
    model = getattr(train, "model", None)
    if model is not None:
        return str(model).splitlines()[0]
    n = 1 if train is None else train.n_axles
    what = ("the CLM paper's single-axle half-bogie" if n == 1
            else f"{n} independent half-bogie axles")
    return (f"{what}: car-body share, bogie-frame share and wheelset on the primary and "
            "secondary suspensions, vertical only, no pitch; one rail carries half the axle "
            "(whole vehicles: clmfit simulate --train thalys|ice|freight|metro)")

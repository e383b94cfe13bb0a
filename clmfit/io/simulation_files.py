"""The files of a vehicle run: the time-history CSV and the JSON summary (``clmfit simulate``).

Formats ``run-csv`` and ``run-json``: :meth:`clmfit.run.vehicle_run.VehicleRun.save_csv` and
``save_json`` write them through the registry; :func:`read_simulation_csv` reads the time
histories back as a :class:`RunFile` and :func:`read_simulation_json` the summary as a dict.

Deflections and vehicle displacements are positive down in both; the irregularity height is
positive up. Both are written through :func:`clmfit.files.atomic.atomic_write` (``-``: standard
output).
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass

import numpy as np

from clmfit.errors import InputError, SolverError
from clmfit.files.atomic import atomic_write
from clmfit.run.run_summary import SIGN_CONVENTION, simulation_summary  # noqa: F401

#: Columns of the time-history CSV; deflections positive down, the irregularity positive up.
CSV_COLUMNS = ("t_s", "x_wheel_m", "rail_deflection_down_m", "sleeper_deflection_down_m",
               "foundation_deflection_down_m", "rail_under_wheel_down_m", "contact_force_n",
               "z_body_down_m", "z_bogie_down_m", "z_wheel_down_m", "irregularity_height_up_m")
#: The same columns as clmfit wrote them before they named their sign (commit 220770c); the
#: values were the same, and are read as :data:`CSV_COLUMNS`.
OLD_CSV_COLUMNS = ("t_s", "x_wheel_m", "rail_deflection_m", "sleeper_m", "foundation_m",
                   "rail_under_wheel_m", "contact_force_n", "z_body_m", "z_bogie_m", "z_wheel_m",
                   "irregularity_m")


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


def write_run_csv(path, run) -> None:
    """The registry's writer of format ``run-csv``: a :class:`~clmfit.run.vehicle_run.VehicleRun`'s
    time histories (:func:`write_simulation_csv`).
    """
    write_simulation_csv(path, run.cases, run.results, run.provenance)


def write_run_json(path, run) -> None:
    """The registry's writer of format ``run-json``: a run's :meth:`summary`."""
    write_simulation_json(path, run.summary())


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
    from clmfit.files.text import read_json

    return read_json(path, "vehicle-run summary")


@dataclass(frozen=True)
class RunFile:
    """The time-history CSV of a vehicle run, read back.

    What a :class:`~clmfit.run.vehicle_run.VehicleRun` keeps of its runs as far as the file
    holds it. Not stored, and so not here: the plan (tracks, vehicle, train, time step and
    why), the results' other fields (the full state histories, the settled window), the
    CLM-against-Lysmer comparison and the wall time (the JSON summary holds the figures of
    each case and the comparison).

    Attributes
    ----------
    cases : dict
        Case label (``""`` for a file of one case written without a ``# set:`` line) →
        {column of :data:`CSV_COLUMNS` → numpy.ndarray} [SI; deflections positive down]; an
        old file's columns (:data:`OLD_CSV_COLUMNS`) under their current names.
    notes : dict
        Case label → where its set comes from (the ``# set:`` lines).
    provenance : clmfit.provenance.Provenance or None
        The ``# provenance:`` line.
    source : str
        The file.
    """

    cases: dict
    notes: dict
    provenance: object
    source: str


def read_simulation_csv(path) -> RunFile:
    """Read a run's time-history CSV (:func:`write_simulation_csv`) back.

    Raises
    ------
    InputError
        A missing file, another header or a cell that is not a number (one line naming the
        file and the line).
    """
    from clmfit.files.csvtext import comment_pair, data_lines, parse_number
    from clmfit.files.text import read_text
    from clmfit.provenance import KEY, Provenance

    name = str(path)
    text = read_text(path, "a vehicle-run CSV")
    provenance, notes = None, {}
    for line in text.split("\n"):
        pair = comment_pair(line)
        if pair is not None and pair[0] == KEY:
            provenance = Provenance.from_text(pair[1], where=name)
        elif pair is not None and pair[0] == "set":
            label, _, note = pair[1].partition(": ")
            notes[label] = note
    lines = data_lines(text)
    header = next(csv.reader([lines[0][1]])) if lines else []
    multi = header[:1] == ["case"]
    if header[int(multi):] not in (list(CSV_COLUMNS), list(OLD_CSV_COLUMNS)):
        raise InputError(f"{name}: expected a vehicle-run CSV with the header "
                         f"{','.join(CSV_COLUMNS)}")
    rows: dict = {}
    for lineno, line in lines[1:]:
        cells = next(csv.reader([line]))
        label = cells[0] if multi else next(iter(notes), "")
        values = [parse_number(c, f"{name}: line {lineno}") for c in cells[int(multi):]]
        if len(values) != len(CSV_COLUMNS):
            raise InputError(f"{name}: line {lineno}: {len(values)} values, expected "
                             f"{len(CSV_COLUMNS)}")
        rows.setdefault(label, []).append(values)
    cases = {label: dict(zip(CSV_COLUMNS, np.array(v).T, strict=True))
             for label, v in rows.items()}
    return RunFile(cases, notes, provenance, name)


def sniff_csv(head: str) -> bool:
    """Whether the first data line of a file is a vehicle-run CSV's header."""
    from clmfit.files.csvtext import first_columns

    columns = first_columns(head)
    return (columns[-len(CSV_COLUMNS):] in (list(CSV_COLUMNS), list(OLD_CSV_COLUMNS))
            and len(columns) <= len(CSV_COLUMNS) + 1)


def sniff_json(head: str) -> bool:
    """Whether the first lines of a file look like a vehicle run's JSON summary."""
    return head.lstrip().startswith("{") and any(
        f'"{key}"' in head for key in ("max_rail_deflection_down_m", "max_rail_deflection_m"))


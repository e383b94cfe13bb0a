"""A vehicle run as one result: the plan, each case's run and the CLM-against-Lysmer comparison.

:func:`run_vehicle` is the one set-up of vehicle runs: :func:`clmfit.studies.simulate` (and
through it ``clmfit simulate``) and :func:`clmfit.studies.simulation_study` (the report) both
plan with :func:`clmfit.run.runs.plan_runs`, run every case with
:func:`clmfit.run.runs.run_case` and compare the foundations here, so the same inputs give the
same numbers everywhere. :class:`VehicleRun` prints itself (the lines ``clmfit simulate``
prints), shows in a notebook, plots and saves (formats ``run-csv`` and ``run-json`` of
:mod:`clmfit.io.simulation_files`).
"""

from __future__ import annotations

import time
import warnings
from contextlib import nullcontext
from dataclasses import dataclass

import numpy as np

from clmfit.errors import ClmfitWarning
from clmfit.run.frames import histories_frame
from clmfit.run.run_cases import LYSMER_SETS
from clmfit.run.run_summary import excitation_fields
from clmfit.run.runs import RunPlan, plan_runs, run_case
from clmfit.run.settings import RunSettings
from clmfit.run.track_length import length_warning
from clmfit.run.train_start import AT_REST, start_words


@dataclass(frozen=True)
class RunComparison:
    """CLM against Lysmer on one soil (deflections positive down).

    Attributes
    ----------
    soil_ratio : float or None
        Soil ratio k_b/k_f (None: the base soil).
    lysmer_set : str or None
        Key of :data:`clmfit.run.run_cases.LYSMER_SETS` of the Lysmer case.
    lysmer_set_name : str
        What that set is.
    clm_max_down_m, lysmer_max_down_m : float
        Largest rail deflection at the reference sleeper [m].
    max_difference_rel : float
        (CLM − Lysmer) / Lysmer of those [-].
    history_difference_rel : float
        Largest difference of the two histories over the larger peak [-].
    """

    soil_ratio: float | None
    lysmer_set: str | None
    lysmer_set_name: str
    clm_max_down_m: float
    lysmer_max_down_m: float
    max_difference_rel: float
    history_difference_rel: float

    def as_dict(self) -> dict:
        """The row as the JSON summary writes it (SI).

        Returns
        -------
        dict
            The fields.
        """
        return dict(self.__dict__)

    def __str__(self) -> str:
        soil = "base soil" if self.soil_ratio is None else f"k_b/k_f = {self.soil_ratio:g}"
        return (f"{soil}: clm vs {self.lysmer_set_name}: max deflection "
                f"{self.clm_max_down_m * 1e3:.4f} vs {self.lysmer_max_down_m * 1e3:.4f} mm "
                f"({100 * self.max_difference_rel:+.2f} %), histories differ by at most "
                f"{100 * self.history_difference_rel:.2f} % of the peak")


def compare_runs(cases, results) -> tuple:
    """CLM against Lysmer for every soil that has both.

    Parameters
    ----------
    cases : sequence of clmfit.run.run_cases.RunCase
    results : sequence of clmfit.run.integrate.SimulationResult
        One per case.

    Returns
    -------
    tuple of RunComparison
    """
    rows = []
    by = {(c.foundation, c.ratio): (c, r) for c, r in zip(cases, results, strict=True)}
    for ratio in dict.fromkeys(c.ratio for c in cases):
        if ("clm", ratio) not in by or ("lysmer", ratio) not in by:
            continue
        clm = by["clm", ratio][1]
        lys_case, lys = by["lysmer", ratio]
        peak = max(clm.max_rail_deflection, lys.max_rail_deflection)
        rows.append(RunComparison(
            ratio, lys_case.lysmer_set, LYSMER_SETS.get(lys_case.lysmer_set, "lysmer"),
            clm.max_rail_deflection, lys.max_rail_deflection,
            (clm.max_rail_deflection - lys.max_rail_deflection) / lys.max_rail_deflection,
            float(np.abs(clm.rail_ref - lys.rail_ref).max()) / peak))
    return tuple(rows)


@dataclass(frozen=True, repr=False)
class VehicleRun:
    """The vehicle run over the track on one or several foundations.

    Attributes
    ----------
    plan : clmfit.run.runs.RunPlan
        The checked set-up: cases, assembled tracks, vehicle, time step and why, run range.
    results : tuple of clmfit.run.integrate.SimulationResult
        One per case of the plan.
    comparison : tuple of RunComparison
        CLM against Lysmer for every soil that has both.
    wall_s : float
        Wall time of all runs [s].
    irregularity : clmfit.run.irregularity.Irregularity or None
        The rail profile of the runs.
    provenance : clmfit.provenance.Provenance or None
        Where the foundation sets came from (soil, sets, files), the speed and the track.
    warnings : tuple of str
        The runs' own warnings (a track too short for the deflection to build up,
        :func:`clmfit.run.track_length.length_warning`); the JSON's ``warnings``.
    """

    plan: RunPlan
    results: tuple
    comparison: tuple
    wall_s: float
    irregularity: object = None
    provenance: object = None
    warnings: tuple = ()

    @property
    def cases(self) -> tuple:
        """The cases (:class:`clmfit.run.run_cases.RunCase`), one per result."""
        return self.plan.cases

    @property
    def train(self):
        """The axles of the runs (:class:`clmfit.run.train.Train`)."""
        from clmfit.run.train import Train

        return self.plan.train or Train.single(self.plan.vehicle)

    def header_lines(self) -> list[str]:
        """The time step, the track (and the train, the soil-force window), as ``clmfit
        simulate`` prints them first.

        Returns
        -------
        list of str
            The lines.
        """
        plan, top = self.plan, self.plan.modes
        train = self.train
        load = (f"wheel load {plan.vehicle.static_wheel_load / 1e3:.2f} kN (half the axle)"
                if train.n_axles == 1 else
                f"lead-axle wheel load {plan.vehicle.static_wheel_load / 1e3:.2f} kN")
        lines = [
            f"time step {plan.dt:g} s {plan.dt_how}; highest local mode: {top.highest_name} "
            f"{top.highest_hz:.0f} Hz ({1 / (top.highest_hz * plan.dt):.1f} steps per period)",
            f"track: {plan.n_sleepers} sleepers ({plan.length:g} m), {plan.elements_per_bay} "
            f"elements per bay; run {plan.x_start:g} m to {plan.x_end:g} m at "
            f"{plan.speed_kmh:g} km/h; {load}; C_H {plan.c_h:.3g} N/m^1.5; deflections "
            "positive down"]
        if train.n_axles > 1:
            lines[1:1] = str(train).splitlines()
        if self.irregularity is not None:
            lines.append(irregularity_line(self.irregularity))
        if plan.force_sleepers:
            fe, w = plan.fes[0], plan.force_sleepers
            lines.append(
                f"soil forces: sleepers {w[0]} to {w[-1]} (x = {fe.x_sleepers[w[0]]:g} to "
                f"{fe.x_sleepers[w[-1]]:g} m), every {plan.forces_dt:g} s, faded in and out "
                f"over {plan.forces_taper_m:g} m; static decay margin {plan.margin_m:.3g} m "
                "each side")
        return lines

    def case_lines(self, k: int) -> list[str]:
        """What ``clmfit simulate`` prints of case ``k``: its set, peaks, cost.

        Parameters
        ----------
        k : int
            Index of the case.

        Returns
        -------
        list of str
            The lines.
        """
        c, res = self.cases[k], self.results[k]
        lost = (f"; contact lost in {res.contact_loss_steps} steps"
                if res.contact_loss_steps else "")
        force = (f"max contact force {res.max_contact_force / 1e3:.2f} kN "
                 f"({res.max_contact_force / res.static_wheel_load:.3f} x static)")
        deflection = (f"max rail deflection {res.max_wheel_deflection * 1e3:.4f} mm under the "
                      f"wheel, {res.max_rail_deflection * 1e3:.4f} mm at the reference sleeper;"
                      f" static {res.static_deflection * 1e3:.4f} mm, DAF "
                      f"{res.amplification:.4f} (the larger / static)")
        # on an irregular rail the force is the headline: the deflection follows from it
        peaks = (f"  {force}; {deflection}{lost}" if np.any(res.irregularity) else
                 f"  {deflection}; {force}{lost}")
        if self.train.n_axles > 1:  # static and DAF are the lead axle's alone
            peaks = (f"  max rail deflection {res.max_wheel_deflection * 1e3:.4f} mm under the "
                     f"lead wheel, {res.max_rail_deflection * 1e3:.4f} mm at the reference "
                     f"sleeper (all axles); static {res.static_deflection * 1e3:.4f} mm under "
                     f"the lead axle alone (ratio {res.amplification:.4f}); lead-axle "
                     f"{force}{lost}")
        return [
            f"{c.label}: {c.note}",
            peaks,
            *self._axle_lines(res),
            f"  {res.steps} steps, {res.n_dof} dof, {res.simulated_s:.3f} s simulated in "
            f"{res.wall_s:.2f} s ({res.simulated_s / res.wall_s:.2f} x real time, "
            f"{1e6 * res.wall_s / res.steps:.0f} us/step), Newton <= {res.newton_max_iter} it."]

    def _axle_lines(self, res) -> list[str]:
        forces = getattr(res, "axle_contact_force", None)
        if forces is None or np.shape(forces)[1] < 2:
            return []
        k, peak = max_axle_force(res)
        return [f"  max contact force over all {np.shape(forces)[1]} axles "
                f"{peak / 1e3:.2f} kN (axle {k + 1}, "
                f"{peak / (self.train.axle_loads_n[k] / 2):.3f} x its static wheel load)"]

    def soil_forces(self, k: int = 0):
        """The soil forces of case ``k`` (both rails, on the plan's output step): a
        :class:`~clmfit.run.forces.SoilForces` (:func:`clmfit.run.soil_forces
        .soil_forces`).

        Parameters
        ----------
        k : int
            Index of the case (default 0).

        Returns
        -------
        SoilForces
            The forces on the foundations of the window [N].

        Raises
        ------
        InputError
            The runs recorded no soil forces (plan them with ``forces_length_m``).
        """
        from dataclasses import replace

        from clmfit.provenance import KEY
        from clmfit.run.soil_forces import soil_forces

        forces = soil_forces(self.results[k], self.plan.fes[k], self.plan.forces_dt,
                             self.train.name, self.plan.forces_taper_m)
        meta = dict(forces.metadata)
        meta["excitation"] = excitation_text(self.irregularity)
        if self.provenance is not None:
            meta[KEY] = self.provenance.with_(kind="forces").to_text()
        return replace(forces, metadata=meta)

    def __str__(self) -> str:
        lines = self.header_lines()
        for k in range(len(self.results)):
            lines += self.case_lines(k)
        lines += [str(row) for row in self.comparison]
        return "\n".join(lines)

    def __repr__(self) -> str:
        names = ", ".join(c.label for c in self.cases)
        peak = max(r.max_rail_deflection for r in self.results)
        return (f"<VehicleRun {names} at {self.plan.speed_kmh:g} km/h, {self.plan.n_sleepers} "
                f"sleepers: max rail deflection {peak * 1e3:.4g} mm>")

    def _repr_html_(self) -> str:
        from html import escape

        head = "".join(f"<th>{h}</th>" for h in (
            "case", "set", "max rail deflection [mm]", "DAF", "max contact force [kN]"))
        rows = "".join(
            f"<tr><td>{escape(c.label)}</td><td>{escape(c.note)}</td>"
            f"<td>{r.max_rail_deflection * 1e3:.4f}</td><td>{r.amplification:.4f}</td>"
            f"<td>{r.max_contact_force / 1e3:.2f}</td></tr>"
            for c, r in zip(self.cases, self.results, strict=True))
        caption = escape(self.header_lines()[1])
        return f"<table><caption>{caption}</caption><tr>{head}</tr>{rows}</table>"

    def plot(self, ax=None):
        """The run's figure: :func:`~clmfit.run.plots.run_figure` for one case,
        Figure 11 (:func:`~clmfit.run.plots.comparison_figure`) for several; with
        ``ax``, the rail deflection of every case drawn into those axes.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw the rail deflections into; None makes a new figure.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from clmfit.run import plots

        if ax is not None:
            plots.draw_rail_deflection(ax, [(c.legend, r) for c, r in
                                            zip(self.cases, self.results, strict=True)])
            return ax.figure
        if len(self.results) == 1:
            return plots.run_figure(self.results[0])
        return plots.comparison_figure([(c.legend, c.ratio, r) for c, r in
                                        zip(self.cases, self.results, strict=True)])

    def summary(self) -> dict:
        """The JSON summary of ``clmfit simulate --json`` (SI, deflections positive down; with
        a train its layout and, per case, the largest contact force over all axles,
        ``max_contact_force_all_axles_n`` at ``max_contact_force_axle``, 1 the lead).

        Returns
        -------
        dict
            The summary.
        """
        from clmfit.run.run_summary import simulation_summary

        data = simulation_summary(self.cases, self.results, self.comparison, self.wall_s,
                                  self.irregularity, self.train)
        if self.provenance is not None:
            data["provenance"] = self.provenance.to_dict()
        if self.warnings:
            data["warnings"] = list(self.warnings)
        if self.train.n_axles > 1:  # the largest contact force over all axles, per case
            for d, r in zip(data.get("cases", [data]), self.results, strict=True):
                if getattr(r, "axle_contact_force", None) is not None:
                    k, peak = max_axle_force(r)
                    d["max_contact_force_all_axles_n"] = peak
                    d["max_contact_force_axle"] = k + 1
        return data

    def save_csv(self, path) -> None:
        """Write the time histories (``clmfit simulate -o``; ``-``: standard output).

        Parameters
        ----------
        path : str or os.PathLike
            The CSV file to write (replaced atomically; ``-`` for standard output).
        """
        from clmfit.files.formats import get_format

        get_format("run-csv").write(path, self)

    def save_json(self, path) -> None:
        """Write :meth:`summary` (``clmfit simulate --json``; ``-``: standard output).

        Parameters
        ----------
        path : str or os.PathLike
            The JSON file to write (replaced atomically; ``-`` for standard output).
        """
        from clmfit.files.formats import get_format

        get_format("run-json").write(path, self)

    def save(self, path) -> None:
        """Write the summary (a ``.json`` path) or the time histories (any other).

        Parameters
        ----------
        path : str or os.PathLike
            The JSON summary or CSV file to write (replaced atomically; ``-`` for standard output).
        """
        if str(path).lower().endswith(".json"):
            self.save_json(path)
        else:
            self.save_csv(path)

    to_dataframe = histories_frame


def excitation_text(irregularity) -> str:
    """What a run's rail and wheels were, as one line of JSON (the forces CSV's header).

    Parameters
    ----------
    irregularity : object or None
        The run's profile (None: a smooth rail).

    Returns
    -------
    str
        ``{"rail": "smooth"}`` or the profile's source, seed and what it states.
    """
    import json

    if irregularity is None:
        return json.dumps({"rail": "smooth"})
    return json.dumps(excitation_fields(irregularity), default=float)


def irregularity_line(irregularity) -> str:
    """One line naming a run's rail profile: its spectrum, seed, coherence, band and filter.

    Parameters
    ----------
    irregularity : clmfit.run.irregularity.Irregularity
        The profile.

    Returns
    -------
    str
        The line.
    """
    st = getattr(irregularity, "stated", None) or {}
    if "spectrum" in st:
        sp = st["spectrum"]
        flag = "" if sp["confirmed"] else " (coefficients not confirmed)"
        line = (f"rail: {sp['name']}{flag}, seed {st['seed']}, both rails with coherence "
                f"{st['coherence']:g} (the model runs on their mean, RMS "
                f"{st['rms_mean_profile_m'] * 1e3:.3g} mm); wavelengths "
                f"{st['shortest_wavelength_m']:.3g} to {st['longest_wavelength_m']:.3g} m, "
                f"contact filter a = {st['contact_half_length_m'] * 1e3:.2f} mm; cut below: "
                f"RMS {st['cut_rms_m'] * 1e3:.2g} mm")
    else:
        rail = st.get("rail", irregularity.source if "rail" not in st and not any(
            k in st for k in ("wheel_unevenness", "wheel_flat", "dipped_joint")) else None)
        seed = "" if irregularity.seed is None else f", seed {irregularity.seed}"
        line = f"rail: profile {rail}{seed}" if rail else "rail: smooth"
    if "default" in st:
        line += " [the default of a pass with soil forces; --irregularity smooth for none]"
    if start_words(irregularity) == AT_REST:
        line += "; vehicles start at rest above the wheels (a profile of samples only)"
    if "wheel_unevenness" in st:
        u = st["wheel_unevenness"]
        level = (f"RMS {u['rms_per_wheel_m'] * 1e3:.3g} mm per wheel"
                 if u["rms_per_wheel_m"] else "its level")
        line += (f"; wheels: {u['spectrum']} shape at {level}, {u['harmonics']} harmonics of "
                 f"{u['circumference_m']:.3g} m, both wheels independent")
    if "wheel_flat" in st:
        f = st["wheel_flat"]
        line += (f"; wheel flat {f['depth_m'] * 1e3:.3g} mm deep, {f['length_m'] * 1e3:.3g} mm "
                 f"long on axle {f['axle']} (1 - cos), first at {f['first_contact_m']:g} m")
    if "dipped_joint" in st:
        j = st["dipped_joint"]
        line += (f"; dipped joint {j['depth_m'] * 1e3:.3g} mm, {j['angle_rad'] * 1e3:.3g} mrad "
                 f"each side at {j['x_m']:g} m")
    return line


def max_axle_force(res) -> tuple[int, float]:
    """The axle (index) and the largest contact force over all axles of a run [N], each axle
    from the moment it has settled (``x_settled`` of the lead axle, behind by its offset).

    Parameters
    ----------
    res : SimulationResult
        A run (one or more axles).

    Returns
    -------
    axle : int
        The axle's index.
    force : float
        Its largest contact force [N].
    """
    forces = np.asarray(res.axle_contact_force)
    settled = np.asarray(res.x_wheel) >= res.x_settled
    if not settled.any():
        settled[:] = True
    peaks = forces[settled].max(axis=0)
    k = int(np.argmax(peaks))
    return k, float(peaks[k])


def run_vehicle(track, cases, settings: RunSettings | None = None, *, vehicle=None,
                train=None, progress=None) -> VehicleRun:
    """Plan the runs of ``cases``, run each and compare CLM with Lysmer.

    Parameters
    ----------
    track : clmfit.track.parameters.TrackParameters
    cases : sequence of clmfit.run.run_cases.RunCase
    settings : RunSettings, optional
        The runs' options (default ``RunSettings()``); a named spectrum (``fra-5``,
        ``german-low``, ...) gives both rails drawn with its ``seed`` and ``coherence`` over
        the whole track (:func:`clmfit.run.rail_profiles.profile_for_run`).
    vehicle, train : optional
        As :func:`clmfit.run.runs.plan_runs`.
    progress : callable, optional
        ``progress(n_steps, label=...)`` returns a context manager with an ``update(steps)``
        method for each case (e.g. :class:`clmfit.progress.Progress`).

    Returns
    -------
    VehicleRun
        The plan, the results of every case, the comparison and the wall time.

    Raises
    ------
    InputError
        Whatever :func:`~clmfit.run.runs.plan_runs` refuses, before any run.
    SolverError
        A run produced a non-finite value.
    """
    settings = RunSettings() if settings is None else settings
    plan = plan_runs(track, cases, settings, vehicle=vehicle, train=train)
    irregularity = settings.irregularity
    if isinstance(irregularity, str) and irregularity == "default" and not plan.force_sleepers:
        irregularity = None  # a run without soil forces: the smooth rail of the DAF
    if not (irregularity is None or callable(irregularity)):  # a spectrum: draw both rails
        from clmfit.run.rail_profiles import profile_for_run

        irregularity = profile_for_run(irregularity, plan, track.spacing, settings.seed,
                                       settings.coherence)
    from clmfit.run.rail_profiles import run_band
    from clmfit.run.wheel_defects import excitation

    irregularity = excitation(irregularity, settings, plan, track.spacing, run_band(plan))
    results, texts = [], []
    wall0 = time.perf_counter()
    for k, c in enumerate(plan.cases):
        bar = nullcontext() if progress is None else progress(plan.n_steps, label=c.label)
        with bar as b:
            results.append(run_case(plan, k, irregularity=irregularity,
                                    progress=None if b is None else b.update))
        if irregularity is None and plan.train.n_axles == 1 and not plan.force_sleepers:
            texts += filter(None, [length_warning(plan, k, results[-1])])
    wall = time.perf_counter() - wall0
    for text in texts:
        warnings.warn(text, ClmfitWarning, stacklevel=2)
    return VehicleRun(plan, tuple(results), compare_runs(plan.cases, results), wall,
                      irregularity, warnings=tuple(texts))

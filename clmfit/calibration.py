"""The result of a CLM or Lysmer calibration: it prints, shows in a notebook, plots, saves and
reloads itself.

:class:`CalibrationResult` is what :func:`clmfit.fit.fit_clm` and :func:`clmfit.fit.fit_lysmer`
return and what :func:`clmfit.io.calibration_json.load_calibration` reads back. ``print(r)``
gives the table ``clmfit calibrate`` prints (Table 1 units, band, misfits, verdict, solver);
``r.plot()`` the impedance fit figure; ``r.save(path)`` the calibration JSON (format
``clmfit-calibration`` version 1) with the fitted curves, so a reloaded result plots too.

The verdict of a fit comes from its largest relative RMS misfit: *good* up to
:data:`MISFIT_GOOD`, *fair* up to :data:`MISFIT_WARNING`, *poor* above (see :mod:`clmfit.fit`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from clmfit.frames import calibration_frame
from clmfit.model import PARAMETER_NAMES, CLMParameters, p1, p2

#: Name and version written into, and checked in, every calibration JSON.
CALIBRATION_FORMAT = "clmfit-calibration"
CALIBRATION_VERSION = 1
#: The model name of an extended CLM calibration (the same format, its own reader).
EXTENDED_MODEL = "clm-extended"
#: Relative RMS misfit up to which a fit is good, and above which it is poor and carries a
#: warning (see :mod:`clmfit.fit`).
MISFIT_GOOD = 0.10
MISFIT_WARNING = 0.25
#: The parameters each model fits (SI units).
MODEL_PARAMETERS = {"clm": PARAMETER_NAMES, "lysmer": ("m_f", "k_f", "d_f")}
#: The model's name in text.
MODEL_LABELS = {"clm": "CLM", "lysmer": "Lysmer"}
#: What the verdict says when the misfits are not known (a hand-written file).
NO_VERDICT = "not recorded"


def misfit_verdict(rel_rms: float) -> str:
    """The verdict on a relative RMS misfit: good (≤ 10 %), fair (≤ 25 %) or poor.

    Parameters
    ----------
    rel_rms : float
        Relative RMS misfit of a fit [-] (0.1 is 10 %).

    Returns
    -------
    str
        ``"good"``, ``"fair"`` or ``"poor"``.
    """
    if rel_rms <= MISFIT_GOOD:
        return "good"
    return "fair" if rel_rms <= MISFIT_WARNING else "poor"


def verdict_text(rel_rms: float) -> str:
    """The verdict with its thresholds, e.g. ``"fair (good up to 10 %, poor above 25 %)"``.

    Parameters
    ----------
    rel_rms : float
        Relative RMS misfit of a fit [-].

    Returns
    -------
    str
        The verdict followed by both thresholds in percent.
    """
    return (f"{misfit_verdict(rel_rms)} (good up to {100 * MISFIT_GOOD:g} %, poor above "
            f"{100 * MISFIT_WARNING:g} %)")


def model_impedances(params: CLMParameters, model: str, omega) -> dict:
    """The impedances a model fits [N/m] at ``omega`` [rad/s]: P1, P2 (CLM) or P0 (Lysmer).

    Parameters
    ----------
    params : clmfit.model.CLMParameters
        The fitted parameters [SI].
    model : {"clm", "lysmer"}
        The model fitted: CLM gives P1 and P2, Lysmer's analogue P0 only.
    omega : float or array_like
        Angular frequencies [rad/s].

    Returns
    -------
    dict of str to numpy.ndarray of complex
        The impedances keyed ``P1``, ``P2`` or ``P0``.
    """
    if model == "lysmer":
        return {"P0": p1(params, omega)}
    return {"P1": p1(params, omega), "P2": p2(params, omega)}


@dataclass(frozen=True)
class CalibrationResult:
    """Everything a calibration produced, enough to report it and to evaluate the fitted model.

    Attributes
    ----------
    parameters : CLMParameters
        The fitted parameters (SI). For a Lysmer fit k_c = d_c = 0.
    stderr : dict
        Standard error of each fitted parameter [SI], from the linearised least-squares
        covariance; NaN for a parameter held by an active constraint.
    covariance : numpy.ndarray
        Covariance of the fitted parameters [SI²], ordered as ``fitted``.
    fitted : tuple of str
        Names of the parameters that were fitted (five for CLM, three for Lysmer).
    model : str
        ``"clm"`` or ``"lysmer"``.
    freq_hz : numpy.ndarray
        Frequencies of the band used [Hz] (empty for a file that holds no curves).
    data : dict
        Measured impedances in the band [N/m]: ``"P1"``, ``"P2"`` (CLM) or ``"P0"`` (Lysmer).
    residuals : numpy.ndarray
        Weighted residuals (model − data) of the stacked real and imaginary rows.
    rel_rms : dict
        Relative RMS misfit of each impedance, sqrt(mean |P_fit − P|² / |P|²).
    active_constraints : tuple of str
        Constraints active at the optimum.
    solver : str
        The solver that answered: ``"exact active set"`` (:data:`clmfit.lsq.EXACT_SOLVER`) or
        the cvxpy solver (``"CLARABEL"``, …) when the exact solver did not apply.
    status : str
        Its status (``optimal``; for cvxpy ``+polished`` when the active-set polish was
        accepted).
    solver_failures : tuple of str
        Solvers tried first that did not answer, with their messages.
    fmin_hz, fmax_hz : float
        The band asked for [Hz].
    n : int
        Receivers each side of the loaded foundation (2n+1 foundations summed).
    weighting : str
        ``"relative"`` (each residual divided by |P|) or ``"absolute"``.
    bounds : dict
        User bounds per parameter, (lower, upper) [SI].
    spacing_m : float
        Pitch of the foundations [m].
    source : str
        Where the spectra came from.
    mirrored : bool
        Whether the spectra were mirrored from x ≥ 0.
    metadata : dict
        The spectra's header metadata.
    warnings : tuple of str
        What the user should know about the fit, one line each: a misfit above
        :data:`MISFIT_WARNING` (the standard errors are then conditional on the model).
    loaded_from : str
        The calibration JSON this result was read from ("" for a fit made in this run).
    recorded_band : tuple
        For a result read from a file without curves: the band used (lowest and highest
        frequency [Hz], number of frequencies) as the file records it; empty otherwise.
    recorded_provenance : dict
        For a result read from a file: the provenance the file records (its inputs, the
        version that wrote it); empty otherwise.
    """

    parameters: CLMParameters
    stderr: dict
    covariance: np.ndarray
    fitted: tuple
    model: str
    freq_hz: np.ndarray
    data: dict
    residuals: np.ndarray
    rel_rms: dict
    active_constraints: tuple
    solver: str
    status: str
    solver_failures: tuple
    fmin_hz: float
    fmax_hz: float
    n: int
    weighting: str
    bounds: dict = field(default_factory=dict)
    spacing_m: float = float("nan")
    source: str = ""
    mirrored: bool = False
    metadata: dict = field(default_factory=dict)
    warnings: tuple = ()
    loaded_from: str = ""
    recorded_band: tuple = ()
    recorded_provenance: dict = field(default_factory=dict)

    # --- what the fit says ----------------------------------------------------------------

    @property
    def poor_fit(self) -> bool:
        """Whether some impedance misfits by more than :data:`MISFIT_WARNING`."""
        return self.verdict == "poor"

    @property
    def verdict(self) -> str:
        """``"good"``, ``"fair"`` or ``"poor"`` from the largest relative RMS misfit
        (:data:`NO_VERDICT` when no misfit is known).
        """
        finite = [v for v in self.rel_rms.values() if math.isfinite(v)]
        return misfit_verdict(max(finite)) if finite else NO_VERDICT

    @property
    def rel_rms_p1(self) -> float:
        """Relative RMS misfit of P1 (of P0 for a Lysmer fit); NaN when not known."""
        return self.rel_rms.get("P1", self.rel_rms.get("P0", float("nan")))

    @property
    def rel_rms_p2(self) -> float:
        """Relative RMS misfit of P2 (NaN for a Lysmer fit)."""
        return self.rel_rms.get("P2", float("nan"))

    @property
    def has_curves(self) -> bool:
        """Whether the result holds the measured impedances (a file may hold only parameters)."""
        return bool(self.data) and self.freq_hz.size > 0

    @property
    def band_hz(self) -> tuple:
        """Lowest and highest frequency of the band used [Hz] and their number (NaN, NaN, 0
        when not known).
        """
        if self.freq_hz.size:
            return float(self.freq_hz.min()), float(self.freq_hz.max()), int(self.freq_hz.size)
        return self.recorded_band or (float("nan"), float("nan"), 0)

    @property
    def provenance(self):
        """Where the calibration came from (:class:`clmfit.provenance.Provenance`): the soil of
        its spectra, the set, the pitch, the band it was fitted on (also the band it holds
        for, ``valid``), the spectra file.
        """
        from clmfit.provenance import of_calibration

        lo, hi, _ = self.band_hz
        return of_calibration(
            "calibration", self.recorded_provenance,
            {"name": self.model, "values": self.parameters.as_dict()}, source=self.source,
            loaded_from=self.loaded_from, metadata=self.metadata, spacing_m=self.spacing_m,
            band=(lo, hi) if math.isfinite(lo) and math.isfinite(hi) else None)

    @property
    def held(self) -> frozenset:
        """Fitted parameters whose standard error is NaN: held by an active constraint (a file
        that records no standard error for a parameter holds none).
        """
        return frozenset(k for k in self.fitted
                         if k in self.stderr and not math.isfinite(self.stderr[k]))

    def evaluate(self, freq_hz) -> dict:
        """The fitted impedances [N/m] at ``freq_hz`` [Hz], keyed like :attr:`data`.

        Parameters
        ----------
        freq_hz : float or array_like
            Frequencies to evaluate the fitted model at [Hz].

        Returns
        -------
        dict of str to numpy.ndarray of complex
            ``P1``, ``P2`` (CLM) or ``P0`` (Lysmer) [N/m], each shaped like ``freq_hz``.
        """
        return model_impedances(self.parameters, self.model, 2 * np.pi * np.asarray(freq_hz))

    # --- presentation ----------------------------------------------------------------------

    @property
    def title(self) -> str:
        """``CLM calibration`` or ``Lysmer analogue (single foundation)``."""
        return "CLM calibration" if self.model == "clm" else "Lysmer analogue (single foundation)"

    def table(self, digits: int = 5, stderr_digits: int = 2):
        """The fitted parameters and standard errors as a
        :class:`clmfit.tables.ParameterTable` (rows ``fitted``, ``standard error``).

        Parameters
        ----------
        digits : int
            Significant digits of the fitted values (default 5).
        stderr_digits : int
            Significant digits of the standard errors (default 2).

        Returns
        -------
        clmfit.tables.ParameterTable
            Two rows in the units of the paper's Table 1.
        """
        from clmfit.tables import calibration_table

        return calibration_table(self.parameters, self.stderr, self.fitted, self.held,
                                 digits=digits, stderr_digits=stderr_digits,
                                 caption="Fitted parameters (units of the paper's Table 1)")

    def quality_lines(self) -> list:
        """Band, receivers, misfits with the verdict, active constraints and solver, one
        ``(label, text)`` pair each, as :meth:`__str__` prints them.

        Returns
        -------
        list of str
            The lines.
        """
        from clmfit.lsq import DEFAULT_SOLVERS, EXACT_SOLVER

        lo, hi, count = self.band_hz
        rows = [("band", f"{lo:g}–{hi:g} Hz ({count} frequencies), weighting {self.weighting}")]
        if self.model == "clm":
            sym = ", x<0 mirrored from x>0" if self.mirrored else ""
            rows.append(("receivers", f"2n+1 = {2 * self.n + 1} (n = {self.n}, pitch "
                                      f"{self.spacing_m:g} m{sym})"))
            misfit = (f"P1 {100 * self.rel_rms_p1:.3g} %, P2 {100 * self.rel_rms_p2:.3g} % "
                      "(relative RMS)")
        else:
            misfit = f"P0 {100 * self.rel_rms_p1:.3g} % (relative RMS)"
        finite = [v for v in self.rel_rms.values() if math.isfinite(v)]
        misfit += ": " + (verdict_text(max(finite)) if finite else f"verdict {NO_VERDICT}")
        rows.append(("misfit", misfit))
        rows.append(("active", ", ".join(self.active_constraints) or "none"))
        solver = f"{self.solver or 'not recorded'} ({self.status or 'status not recorded'})"
        if self.solver == EXACT_SOLVER:
            solver += f", the fallback (cvxpy: {', '.join(DEFAULT_SOLVERS)}) not used"
        rows.append(("solver", solver))
        rows += [("(failed first:", f"{failure})") for failure in self.solver_failures]
        return rows

    def __str__(self) -> str:
        """The result as ``clmfit calibrate`` prints it: Table 1 units, band, fit quality."""
        note = ("   (standard error, conditional on the model: poor fit)" if self.poor_fit
                else "   (standard error)")
        where = self.source + (f" (read from {self.loaded_from})" if self.loaded_from else "")
        lines = [f"{self.title}: {where}",
                 self.table(digits=4).text(indent="  ", labels=False,
                                           notes={"standard error": note})]
        lines += [f"  {label:<15} {text}" for label, text in self.quality_lines()]
        return "\n".join(lines)

    def __repr__(self) -> str:
        from clmfit.tables import in_table1_units, unit

        values = ", ".join(f"{k}={in_table1_units(k, getattr(self.parameters, k)):.4g} {unit(k)}"
                           for k in self.fitted)
        return f"<CalibrationResult {self.model}, {self.verdict} fit: {values}>"

    def _repr_html_(self) -> str:
        import html

        rows = "".join(f"<tr><th style='text-align:left'>{html.escape(label)}</th>"
                       f"<td style='text-align:left'>{html.escape(text)}</td></tr>"
                       for label, text in self.quality_lines())
        warn = "".join(f"<p><b>warning:</b> {html.escape(w)}</p>" for w in self.warnings)
        where = html.escape(self.source + (f" (read from {self.loaded_from})"
                                           if self.loaded_from else ""))
        return (f"<div><p><b>{html.escape(self.title)}</b>: {where}</p>{self.table().html()}"
                f"<table>{rows}</table>{warn}</div>")

    def plot(self, ax=None):
        """The impedance fit figure: real and imaginary parts of each impedance, data
        against the fitted model.

        Parameters
        ----------
        ax : matplotlib.axes.Axes or matplotlib.figure.Figure, optional
            None: a new figure of one row per impedance (P1 and P2, or P0), real part left,
            imaginary part right [MN/m]. A ``Figure`` (or ``SubFigure``): that layout drawn into
            it. An ``Axes``: every part of every impedance in those axes (the compact view).

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn into (for ``ax`` an Axes, ``ax.figure``).

        Raises
        ------
        InputError
            The result holds no curves (read from a file that has only the parameters).
        """
        from clmfit.fit_plots import impedance_axes_plot, impedance_fit_figure

        self._need_curves()
        if ax is None or not hasattr(ax, "plot"):
            return impedance_fit_figure(self, ax)
        impedance_axes_plot(self, ax)
        return ax.figure

    def _need_curves(self) -> None:
        from clmfit.errors import InputError

        if not self.has_curves:
            where = self.loaded_from or self.source or "this calibration"
            raise InputError(f"{where}: the file holds no curves (only the parameters), so "
                             "there is nothing to plot; save the calibration with "
                             "CalibrationResult.save to keep them")

    # --- files -------------------------------------------------------------------------------

    def save(self, path, curves: bool = True) -> None:
        """Write the calibration JSON atomically (format ``clmfit-calibration``,
        :func:`clmfit.io.calibration_json.save_calibration`); with ``curves`` the measured
        impedances too, so a reload plots.

        Parameters
        ----------
        path : str or os.PathLike
            The JSON file to write (replaced atomically).
        curves : bool
            Also write the measured impedances, residuals and covariance (default True).
        """
        from clmfit.files.formats import get_format

        get_format("clmfit-calibration").write(path, self, curves=curves)

    @classmethod
    def from_dict(cls, doc: dict, name: str = "calibration") -> CalibrationResult:
        """A result from a calibration JSON document already read (``name`` for messages).

        Checked as :func:`clmfit.io.calibration_json.load_calibration` checks a file.

        Parameters
        ----------
        doc : dict
            The parsed calibration JSON (format ``clmfit-calibration``).
        name : str
            What error messages call the document (usually its file name); default
            ``"calibration"``.

        Returns
        -------
        CalibrationResult
            The result the document describes.
        """
        from clmfit.files.formats import get_format

        return get_format("clmfit-calibration").decode(doc, name)

    def to_dict(self, curves: bool = False) -> dict:
        """The calibration JSON: ``parameters`` (SI) and ``fit`` (band, misfits, solver, …);
        with ``curves`` (and a result that has them) also ``curves``: ``freq_hz``, the
        measured impedances ``data`` {key: {re, im}} [N/m], ``residuals`` and ``covariance``
        (what :meth:`save` writes by default, so that a reloaded result can plot).

        Parameters
        ----------
        curves : bool
            Include the ``curves`` object when the result has curves (default False).

        Returns
        -------
        dict
            The JSON document, plain Python types only.
        """
        lo, hi, count = self.band_hz
        doc = {
            "format": CALIBRATION_FORMAT,
            "version": CALIBRATION_VERSION,
            "parameters": self.parameters.as_dict(),
            "fit": {
                "model": self.model,
                "fmin_hz": _num(lo),
                "fmax_hz": _num(hi),
                "band_requested_hz": [_num(self.fmin_hz), _num(self.fmax_hz)],
                "n_frequencies": count,
                "n": self.n,
                "receivers": 2 * self.n + 1,
                "spacing_m": _num(self.spacing_m),
                "weighting": self.weighting,
                "rel_rms_p1": _num(self.rel_rms_p1),
                "rel_rms_p2": _num(self.rel_rms_p2),
                "active_constraints": list(self.active_constraints),
                "stderr": {k: _num(v) for k, v in self.stderr.items()},
                "bounds": {k: [_num(lo), _num(hi)] for k, (lo, hi) in self.bounds.items()},
                "solver": self.solver,
                "status": self.status,
                "solver_failures": list(self.solver_failures),
                "mirrored": self.mirrored,
                "misfit_warning_above": MISFIT_WARNING,
                "verdict": self.verdict,
            },
            "source": {"file": self.source, "metadata": dict(self.metadata)},
            "warnings": list(self.warnings),
            "provenance": self.provenance.to_dict(),
        }
        if curves and self.has_curves:
            doc["curves"] = {
                "freq_hz": [float(f) for f in self.freq_hz],
                "data": {k: {"re": np.real(P).tolist(), "im": np.imag(P).tolist()}
                         for k, P in self.data.items()},
                "residuals": [float(v) for v in self.residuals],
                "covariance": [[_num(v) for v in row] for row in np.atleast_2d(self.covariance)],
            }
        return doc

    to_dataframe = calibration_frame


def _num(v):
    """A float for JSON: None where it is not finite."""
    v = float(v)
    return v if math.isfinite(v) else None

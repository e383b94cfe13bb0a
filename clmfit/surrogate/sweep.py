"""What a sweep does to one soil: its spectra from the soil solver, then the CLM calibration.

:class:`SweepSettings` (geometry, frequencies, band) say what each soil goes through;
:func:`calibrate_soil` computes one dataset row (replaceable by any function of the same
signature); :func:`run_one` makes the complete row, a ``failed`` one when the computation
raised. The sweep over many soils is :func:`clmfit.surrogate.dataset.sweep`.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from clmfit import __version__
from clmfit.errors import InputError
from clmfit.fit import _CLM_CONSTRAINTS, DEFAULT_FMAX_HZ, MIN_BAND_FREQUENCIES, fit_clm
from clmfit.surrogate.dataset_table import FAILED, RELEASED_MASS, RESULT_COLUMNS
from clmfit.surrogate.predictor import INPUT_NAMES


@dataclass(frozen=True)
class SweepSettings:
    """What each soil goes through: the soil model's geometry and frequencies, and the fit band.

    Attributes
    ----------
    geometry : dict
        The dimensions of the foundation geometry of the soil solver (spacing_m, n, patch_x_m,
        patch_y_m).
    freq_hz : tuple of float
        Frequencies of the spectra [Hz].
    fmin_hz, fmax_hz : float or None
        Band of the calibration [Hz] (None: from the lowest frequency).
    weighting : str
        Weighting of the calibration (see :func:`clmfit.fit.fit_clm`).
    model : str
        Name of the function that computes the spectra.
    foundation : dict
        The foundation model (foundation, receiver, footprint, rails; see
        :mod:`clmfit.surrogate.geometry`); empty: today's defaults.
    """

    geometry: dict = field(default_factory=dict)
    freq_hz: tuple = ()
    fmin_hz: float | None = None
    fmax_hz: float = DEFAULT_FMAX_HZ
    weighting: str = "relative"
    model: str = "clmfit.soil.foundation_spectra"
    foundation: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """JSON-ready dict (without ``foundation`` when it is today's default model, so that
        such settings read as they did before it).

        Returns
        -------
        dict
            The settings.
        """
        from clmfit.surrogate.geometry import MODEL_DEFAULTS

        d = asdict(self)
        if {**MODEL_DEFAULTS, **self.foundation} == MODEL_DEFAULTS:
            del d["foundation"]
        d["freq_hz"] = [float(f) for f in self.freq_hz]
        return d

    def validate(self) -> SweepSettings:
        """Raise :class:`InputError` unless the calibration band is a band of the frequencies.

        ``fmin_hz`` (if given) and ``fmax_hz`` must be finite, 0 <= fmin < fmax, and the band
        must hold at least :data:`clmfit.fit.MIN_BAND_FREQUENCIES` of ``freq_hz``.

        Returns
        -------
        SweepSettings
            ``self``.
        """
        fmin, fmax = self.fmin_hz, self.fmax_hz
        for option, v in (("--fit-fmin", fmin), ("--fit-fmax", fmax)):
            if v is None and option == "--fit-fmin":
                continue
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) \
                    or v < 0:
                raise InputError(f"{option} {v}: expected a finite frequency >= 0 [Hz]")
        if fmax <= 0:
            raise InputError(f"--fit-fmax {fmax:g}: expected a frequency above 0 Hz")
        if fmin is not None and fmin >= fmax:
            raise InputError(f"--fit-fmin {fmin:g} --fit-fmax {fmax:g}: the calibration band's "
                             "low end must be below its high end [Hz]")
        f = np.asarray(self.freq_hz, dtype=float)
        inside = int(((f >= (-np.inf if fmin is None else fmin)) & (f <= fmax)).sum())
        if inside < MIN_BAND_FREQUENCIES:
            lo = "" if fmin is None else f"--fit-fmin {fmin:g} "
            span = f" ({f.min():g}–{f.max():g} Hz)" if f.size else ""
            raise InputError(f"{lo}--fit-fmax {fmax:g}: the calibration band holds {inside} of "
                             f"the soil model's {f.size} frequencies{span}, expected at least "
                             f"{MIN_BAND_FREQUENCIES}")
        return self


def default_settings(fmin_hz=None, fmax_hz=DEFAULT_FMAX_HZ, weighting="relative",
                     geometry=None) -> SweepSettings:
    """Settings of ``clmfit soil``'s defaults: ``FoundationGeometry()``, ``DEFAULT_FREQ_HZ``
    (or the foundations ``geometry``, a :class:`clmfit.soil.FoundationGeometry`).

    Parameters
    ----------
    fmin_hz, fmax_hz : float, optional
        The calibration band [Hz] (default up to :data:`DEFAULT_FMAX_HZ`).
    weighting : {"relative", "absolute"}
        The fit's weighting (default ``"relative"``).
    geometry : FoundationGeometry, optional
        The foundations (default ``FoundationGeometry()``).

    Returns
    -------
    SweepSettings
        The settings.
    """
    try:
        from clmfit.soil import DEFAULT_FREQ_HZ, FoundationGeometry
    except ImportError as exc:  # pragma: no cover - only before the soil solver exists
        raise InputError(f"the soil solver is not available in this installation ({exc})") from None
    from clmfit.surrogate.geometry import split_geometry

    dims, model = split_geometry(FoundationGeometry() if geometry is None else geometry)
    return SweepSettings(
        geometry=dims, foundation=model,
        freq_hz=tuple(float(f) for f in np.asarray(DEFAULT_FREQ_HZ, dtype=float)),
        fmin_hz=fmin_hz, fmax_hz=float(fmax_hz), weighting=weighting,
        model="clmfit.soil.foundation_spectra",
    )


def soil_spectra(soil, settings: SweepSettings):
    """Foundation spectra of a homogeneous soil with the soil solver of :mod:`clmfit.soil`.

    Parameters
    ----------
    soil : sequence of 4 floats
        E [Pa], ρ [kg/m³], ν [-], β [s].
    settings : SweepSettings

    Returns
    -------
    Spectra
        The spectra X_j(ω) [m/N].
    """
    from clmfit.soil import FoundationGeometry, SoilProfile, foundation_spectra
    from clmfit.soil.foundations import FoundationRow

    E, rho, nu, beta = (float(v) for v in soil)
    geometry = (FoundationRow(**settings.geometry, **settings.foundation) if settings.foundation
                else FoundationGeometry(**settings.geometry))
    return foundation_spectra(
        SoilProfile.homogeneous(E, rho, nu, beta), geometry,
        np.asarray(settings.freq_hz, dtype=float),
    )


def calibrate_soil(soil, settings: SweepSettings, spectra_fn=soil_spectra) -> dict:
    """Spectra and calibration of one soil: one dataset row (without index and inputs).

    Parameters
    ----------
    soil : sequence of 4 floats
        E [Pa], ρ [kg/m³], ν [-], β [s].
    settings : SweepSettings
    spectra_fn : callable
        ``spectra_fn(soil, settings) -> Spectra``; the soil solver by default.

    Returns
    -------
    dict
        The five parameters [SI], ``m_f_unc`` (m_f of the fit without m_f ≥ 0) [kg], misfits,
        fit status, active constraints, solver, and the time spent in the spectra
        (``solver_s``) and in the (constrained) fit (``fit_s``) [s].
    """
    t0 = time.perf_counter()
    spectra = spectra_fn(soil, settings)
    t1 = time.perf_counter()
    res = fit_clm(spectra, settings.fmin_hz, settings.fmax_hz, settings.weighting)
    t2 = time.perf_counter()
    released = fit_clm(spectra, settings.fmin_hz, settings.fmax_hz, settings.weighting,
                       mass_nonnegative=False)
    row = res.parameters.as_dict()
    row[RELEASED_MASS] = released.parameters.m_f
    row.update(
        rel_rms_p1=res.rel_rms_p1, rel_rms_p2=res.rel_rms_p2, status=res.status,
        active_constraints=";".join(res.active_constraints), solver=res.solver,
        solver_s=t1 - t0, fit_s=t2 - t1, error="",
    )
    return row


def solver_header() -> dict:
    """What computes the result columns, for the dataset header.

    ``method`` and ``constraints`` must match for a sweep to resume; ``versions`` (of clmfit,
    cvxpy, Clarabel, NumPy, SciPy) are compared too, but a difference only warns: a solver
    update changes the answers at the solver's tolerance, not the problem solved.

    Returns
    -------
    dict
        The solver's name, version and settings.
    """
    from importlib import metadata

    from clmfit.lsq import DEFAULT_SOLVERS

    versions = {"clmfit": __version__}
    for pkg in ("cvxpy", "clarabel", "numpy", "scipy"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    return {
        "method": ("clmfit.fit.fit_clm: linear least squares on Re/Im of P1, P2; cvxpy, "
                   "solvers in order " + ", ".join(DEFAULT_SOLVERS)
                   + "; active-set polish"),
        "constraints": [name for name, _ in _CLM_CONSTRAINTS],
        RELEASED_MASS: "m_f of the same fit without m_f >= 0 (mass_nonnegative=False)",
        "versions": versions,
    }


def run_one(index: int, soil, settings: SweepSettings, compute=calibrate_soil) -> dict:
    """One complete row for soil ``index``; an exception becomes a ``failed`` row.

    Parameters
    ----------
    index : int
        The row's index in the dataset.
    soil : sequence of float
        E [Pa], ρ [kg/m³], ν [-], β [s].
    settings : SweepSettings
        What the soil goes through.
    compute : callable
        ``compute(soil, settings) -> dict`` (default :func:`calibrate_soil`).

    Returns
    -------
    dict
        The dataset row.
    """
    row = {"index": int(index), **dict(zip(INPUT_NAMES, map(float, soil), strict=True))}
    try:
        row.update(compute(tuple(map(float, soil)), settings))
    except Exception as exc:
        msg = " ".join(f"{type(exc).__name__}: {exc}".split())
        row.update(dict.fromkeys(RESULT_COLUMNS, ""), status=FAILED, error=msg)
    return row

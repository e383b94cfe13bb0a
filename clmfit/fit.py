"""Calibration of the CLM (and Lysmer) foundation parameters from soil spectra.

Both impedances of the paper's Eqs. (2)–(3) are linear in θ = (m_f, k_f, d_f, k_c, d_c):

    Re P1 = k_f − ω² m_f                Im P1 = ω d_f
    Re P2 = k_f + 4 k_c − ω² m_f        Im P2 = ω (d_f + 4 d_c)

so the calibration is one linear least-squares problem on the real and imaginary parts of P1 and
P2 together, under the stability and passivity constraints m_f, k_f, d_f ≥ 0, k_f + 4k_c ≥ 0,
d_f + 4d_c ≥ 0 (k_c and d_c otherwise free: d_c < 0 expresses the wave delay through the soil).

The Lysmer analogue fits (m_f, k_f, d_f) to the single-foundation impedance P0 = F / X_0.

A poor fit says so. Each fit gets a verdict from its largest relative RMS misfit (on P1 or
P2, on P0 for Lysmer): *good* up to :data:`MISFIT_GOOD` (10 %), *fair* up to
:data:`MISFIT_WARNING` (25 %), *poor* above it, when the result carries a warning
(:attr:`CalibrationResult.warnings`). Why these: the fit of spectra the model can represent is
exact to round-off, so every misfit is model error, not noise, and the standard errors, which
treat the residuals as noise, are conditional on the model being right. Up to 10 % that model
error is below the uncertainty on the soil itself (|P| is proportional to E, rarely known
better than 10–20 %); up to 25 % it is of that size, and the parameters are sound band averages
(the Table 1 soil over 1–100 Hz, 18 % on P1, where P1's static value depends on n); above 25 %
the model error exceeds any plausible uncertainty on the soil and the model, not the data,
limits what the parameters mean (the layered soil, 28 % on P1).

The result, :class:`clmfit.calibration.CalibrationResult`, prints, plots, saves and reloads
itself; it is re-exported here with its constants.
"""

from __future__ import annotations

import numpy as np

from clmfit.calibration import (  # noqa: F401 (the result and its constants, re-exported)
    CALIBRATION_FORMAT,
    CALIBRATION_VERSION,
    MISFIT_GOOD,
    MISFIT_WARNING,
    CalibrationResult,
    misfit_verdict,
    model_impedances,
    verdict_text,
)
from clmfit.checks import check_integer, check_number
from clmfit.errors import InputError
from clmfit.lsq import covariance, solve_constrained_lstsq
from clmfit.model import CONSTRAINTS, PARAMETER_NAMES, CLMParameters
from clmfit.spectra import (
    Spectra,
    check_direction,
    check_symmetry,
    spectra_arg,
    spectra_impedances,
)

WEIGHTINGS = ("relative", "absolute")
DEFAULT_FMAX_HZ = 100.0
MIN_BAND_FREQUENCIES = 3
#: The constraints of the CLM fit (:data:`clmfit.model.CONSTRAINTS`); Lysmer's are the first three.
_CLM_CONSTRAINTS = CONSTRAINTS

def _band(spectra: Spectra, fmin_hz, fmax_hz, n):
    fmin = -np.inf if fmin_hz is None else check_number(fmin_hz, "fmin_hz", unit="Hz")
    fmax = DEFAULT_FMAX_HZ if fmax_hz is None else check_number(fmax_hz, "fmax_hz", unit="Hz")
    if n is not None:
        n = check_integer(n, "n", lo=0)
    if fmin >= fmax:
        raise InputError(f"band: fmin {fmin:g} Hz must be below fmax {fmax:g} Hz")
    s = spectra if n is None else spectra.truncate(int(n))
    s = s.select(fmin, fmax)
    if s.freq_hz.size < MIN_BAND_FREQUENCIES:
        raise InputError(
            f"{spectra.source}: the band {fmin:g}–{fmax:g} Hz holds {s.freq_hz.size} "
            f"frequencies, expected at least {MIN_BAND_FREQUENCIES}"
        )
    return s, fmin, fmax


def _bounds_arrays(bounds, names):
    bounds = dict(bounds or {})
    unknown = set(bounds) - set(names)
    if unknown:
        raise InputError(f"bounds: unknown parameter(s) {sorted(unknown)}; expected {names}")
    lo = np.array([bounds.get(k, (None, None))[0] for k in names], dtype=float)
    hi = np.array([bounds.get(k, (None, None))[1] for k in names], dtype=float)
    lo[np.isnan(lo)] = -np.inf
    hi[np.isnan(hi)] = np.inf
    used = {k: (float(lo[i]), float(hi[i])) for i, k in enumerate(names) if k in bounds}
    return used, lo, hi


def _rows(omega, kind):
    """Real and imaginary design rows of one impedance; unknowns (m_f, k_f, d_f, k_c, d_c)."""
    z, one = np.zeros_like(omega), np.ones_like(omega)
    c = 4.0 if kind == "P2" else 0.0
    re = np.column_stack([-(omega**2), one, z, c * one, z])
    im = np.column_stack([z, z, omega, z, c * omega])
    return re, im


def _weighted_system(omega, data: dict, weighting: str, n_unknowns: int):
    blocks_A, blocks_b = [], []
    for kind, P in data.items():
        re, im = _rows(omega, kind)
        w = 1.0 / np.abs(P) if weighting == "relative" else np.ones_like(omega)
        blocks_A += [re[:, :n_unknowns] * w[:, None], im[:, :n_unknowns] * w[:, None]]
        blocks_b += [P.real * w, P.imag * w]
    return np.vstack(blocks_A), np.concatenate(blocks_b)


def _fit(spectra, data, names, constraints, model, fmin, fmax, weighting, bounds, solvers):
    if weighting not in WEIGHTINGS:
        raise InputError(f"weighting {weighting!r}: expected one of {', '.join(WEIGHTINGS)}")
    p = len(names)
    omega = spectra.omega
    A, b = _weighted_system(omega, data, weighting, p)
    bounds, lo, hi = _bounds_arrays(bounds, names)
    G = np.array([row[:p] for _, row in constraints], dtype=float)
    sol = solve_constrained_lstsq(
        A, b, G, [c for c, _ in constraints], lo, hi, x_names=names, solvers=solvers
    )
    x = sol.x
    residual = A @ x - b
    cov = covariance(A, residual, sol.active_rows)
    se = np.sqrt(np.clip(np.diag(cov), 0, None))
    held = np.zeros(p, bool)
    if sol.active_rows.size:
        held = np.any(np.abs(sol.active_rows) > 0, axis=0)
    stderr = {k: (float("nan") if held[i] else float(se[i])) for i, k in enumerate(names)}
    full = dict.fromkeys(PARAMETER_NAMES, 0.0)
    full.update(zip(names, map(float, x), strict=True))
    params = CLMParameters(**full)
    fitted = model_impedances(params, model, omega)
    rel = {
        k: float(np.sqrt(np.mean(np.abs(fitted[k] - P) ** 2 / np.abs(P) ** 2)))
        for k, P in data.items()
    }
    return CalibrationResult(
        warnings=_misfit_warnings(rel, model, spectra),
        parameters=params, stderr=stderr, covariance=cov, fitted=tuple(names), model=model,
        freq_hz=spectra.freq_hz.copy(), data=data, residuals=residual, rel_rms=rel,
        active_constraints=sol.active, solver=sol.solver, status=sol.status,
        solver_failures=sol.failed, fmin_hz=fmin, fmax_hz=fmax, n=spectra.n,
        weighting=weighting, bounds=bounds, spacing_m=spectra.spacing_m,
        source=spectra.source, mirrored=spectra.mirrored, metadata=dict(spectra.metadata),
    )


def _misfit_warnings(rel: dict, model: str, spectra: Spectra) -> tuple:
    """One line when some impedance misfits by more than :data:`MISFIT_WARNING`."""
    poor = {k: v for k, v in rel.items() if v > MISFIT_WARNING}
    if not poor:
        return ()
    what = " and ".join(f"{k} by {100 * v:.3g} %" for k, v in poor.items())
    name = "CLM" if model == "clm" else "Lysmer"
    band = f"{spectra.freq_hz.min():g}–{spectra.freq_hz.max():g} Hz"
    return (
        f"{spectra.source}: poor fit: the {name} model misses {what} (relative RMS over "
        f"{band}, above the {100 * MISFIT_WARNING:g} % threshold); the model cannot follow "
        "these spectra, so its standard errors are conditional on the model",
    )


#: Impedances a soil can have [N/m]: 1/|P| beyond 1 m/N, or below 1e-15 m/N, is a unit or
#: export error (soils under a sleeper are 1e6–1e10 N/m), and would overflow the fit's weights.
PLAUSIBLE_IMPEDANCE_N_M = (1.0, 1e15)


def _check_impedances(spectra: Spectra, data: dict) -> None:
    """Refuse impedances that are not finite, nonzero and plausible, naming the first one."""
    lo, hi = PLAUSIBLE_IMPEDANCE_N_M
    sums = {"P0": "X_0", "P1": "the sum of X_j", "P2": "the alternating sum of X_j"}
    for kind, P in data.items():
        size = np.abs(P)
        bad = np.flatnonzero(~np.isfinite(P) | (P == 0))
        if bad.size:
            k = bad[0]
            raise InputError(
                f"{spectra.source}: at {spectra.freq_hz[k]:g} Hz {kind} = F / {sums[kind]} is "
                f"not a finite impedance ({kind} = {P[k]:g} N/m); the displacements at that "
                "frequency are zero, or too small or too large to invert"
            )
        bad = np.flatnonzero((size < lo) | (size > hi))
        if bad.size:
            k = bad[0]
            raise InputError(
                f"{spectra.source}: at {spectra.freq_hz[k]:g} Hz |{kind}| = |F / {sums[kind]}| "
                f"= {size[k]:.3g} N/m, outside the {lo:g}–{hi:g} N/m a soil can have; check "
                "the displacements' unit and the force (force_N) at that frequency"
            )


def _impedances(spectra: Spectra, model: str) -> dict:
    """The measured impedances of a fit [N/m], checked finite and nonzero."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if model == "lysmer":
            data = {"P0": 1.0 / spectra.at(0)}
        else:
            P1, P2 = spectra_impedances(spectra)
            data = {"P1": P1, "P2": P2}
    _check_impedances(spectra, data)
    return data


def fit_clm(
    spectra: Spectra,
    fmin_hz: float | None = None,
    fmax_hz: float | None = DEFAULT_FMAX_HZ,
    weighting: str = "relative",
    bounds: dict | None = None,
    n: int | None = None,
    solvers=None,
    mass_nonnegative: bool = True,
) -> CalibrationResult:
    """Fit the five CLM parameters to the sums P1, P2 of the spectra.

    Parameters
    ----------
    spectra : Spectra
        Soil spectra X_j(ω) [m/N], j = −n…n.
    fmin_hz, fmax_hz : float, optional
        The band [Hz]; default all frequencies up to 100 Hz.
    weighting : {"relative", "absolute"}
        ``relative`` divides each residual by |P| at its frequency, so every frequency counts
        alike; ``absolute`` fits the impedances in N/m, dominated by the highest frequencies.
    bounds : dict, optional
        Extra bounds ``{name: (lower, upper)}`` [SI], None for no bound on that side.
    n : int, optional
        Sum only the 2n+1 central foundations (default: all in the spectra).
    solvers : sequence of str, optional
        Solvers to try in order (default the exact active-set solver, then cvxpy with
        Clarabel, OSQP, SCS; see :func:`clmfit.lsq.solve_constrained_lstsq`).
    mass_nonnegative : bool
        Keep the constraint m_f ≥ 0 (default). False drops it (every other constraint and
        bound is kept): the *released* fit, whose m_f may be negative. The problem is a
        strictly convex least-squares problem (the design has full column rank), so the
        constrained m_f is exactly max(0, released m_f): a released minimiser with m_f ≥ 0 is
        feasible, hence also the constrained one; one with m_f < 0 puts the constrained
        minimiser on m_f = 0. The other four parameters agree only when the released m_f ≥ 0.

    Returns
    -------
    CalibrationResult
    """
    spectra = spectra_arg(spectra)
    check_direction(spectra)
    s, fmin, fmax = _band(spectra, fmin_hz, fmax_hz, n)
    check_symmetry(s)
    if s.n == 0:
        raise InputError(
            f"{spectra.source}: only the loaded foundation (x = 0) is given; with no "
            "neighbours P1 = P2 and the coupling k_c, d_c is not determined; give receivers at "
            "x = ±pitch, ±2 pitch, … (or fit Lysmer's single-foundation model)"
        )
    constraints = _CLM_CONSTRAINTS if mass_nonnegative else _CLM_CONSTRAINTS[1:]
    return _fit(s, _impedances(s, "clm"), list(PARAMETER_NAMES), constraints, "clm",
                fmin, fmax, weighting, bounds, solvers)


def fit_lysmer(
    spectra: Spectra,
    fmin_hz: float | None = None,
    fmax_hz: float | None = DEFAULT_FMAX_HZ,
    weighting: str = "relative",
    bounds: dict | None = None,
    solvers=None,
) -> CalibrationResult:
    """Fit Lysmer's analogue (m_f, k_f, d_f) to the single-foundation impedance F / X_0.

    Parameters are as for :func:`fit_clm`; the coupling parameters of the result are zero.

    Parameters
    ----------
    spectra : Spectra
        Soil spectra X_j(ω) [m/N]; only X_0 is used.
    fmin_hz, fmax_hz : float, optional
        The band [Hz]; default all frequencies up to 100 Hz.
    weighting : {"relative", "absolute"}
        ``relative`` divides each residual by |P0| at its frequency; ``absolute`` fits the
        impedance in N/m.
    bounds : dict, optional
        Extra bounds ``{name: (lower, upper)}`` on m_f, k_f, d_f [SI], None for no bound on that
        side.
    solvers : sequence of str, optional
        Solvers to try in order (default as for :func:`fit_clm`).

    Returns
    -------
    CalibrationResult
        m_f, k_f, d_f [SI] with k_c = d_c = 0, the fit's misfit, standard errors and solver.
    """
    spectra = spectra_arg(spectra)
    check_direction(spectra)
    s, fmin, fmax = _band(spectra, fmin_hz, fmax_hz, None)
    names = ["m_f", "k_f", "d_f"]
    return _fit(s, _impedances(s, "lysmer"), names, _CLM_CONSTRAINTS[:3], "lysmer",
                fmin, fmax, weighting, bounds, solvers)

"""Calibration of the extended CLM from soil spectra: :func:`fit_sized`.

The public :func:`clmfit.fit_clm_extended` (:mod:`clmfit.track.extended_fit`) checks the
arguments here (:func:`checked_band`), takes the track and gives the fit its error.

The soil's Floquet impedance 1/C(θ, ω), C = Σ_j X_j e^{ijθ}, is fitted over θ ∈ [0, π] and the
band by P(θ, ω) = P_0(ω) + Σ_{k=1..K} 2(1 − cos kθ) P_k(ω) (:mod:`clmfit.extended.model`):

1. the poles of every P_k, shared, by vector fitting P_k(ω) free at every frequency
   (:mod:`clmfit.extended.vectfit`), reflected into the stable half-plane;
2. with those poles, every coefficient by the least squares of the relative impedance error
   |P − 1/C|/|1/C| on the (ω, θ) grid, under the passivity conditions (Im P ≥ 0 for ω > 0 with
   e^{iωt}, P(θ, 0) ≥ 0, m_f ≥ 0, the damping limits), linear in the coefficients, so a convex
   programme (Clarabel) (:mod:`clmfit.extended.fit_core`), checked on a grid 4× denser;
3. the size (K, order) chosen for the user: the smallest whose track feels the soil to
   ``tolerance`` (:mod:`clmfit.track.extended_fit`: rail receptance of the track on the model
   against the same track on the soil, RMS ≤ tolerance and largest ≤ 3·tolerance over the band,
   above a sleeper and at mid-span). K grows first from 1; a K is tried with poles only when the
   chain with P_k free at every frequency (the best any order can do, to the fit's weighting)
   meets the tolerance, then the orders 0, 2, 4, … in turn. Every candidate tried is recorded.
"""

from __future__ import annotations

import numpy as np

from clmfit.checks import check_integer, check_number
from clmfit.errors import InputError, SolverError
from clmfit.extended.candidate import Candidate
from clmfit.extended.design import soil_impedance
from clmfit.extended.fit_core import fit_fixed, free_terms
from clmfit.extended.model import theta_factors
from clmfit.extended.result import ExtendedCalibrationResult
from clmfit.spectra import Spectra, check_direction, check_symmetry
from clmfit.threads import single_threaded_blas

#: Most coupling orders K and most poles tried when the user leaves them open.
MAX_NEIGHBOURS = 6
MAX_ORDER = 8
#: Orders tried at each K (complex pairs; vector fitting splits a pair into two real poles when
#: the responses ask for it).
ORDERS = tuple(range(0, MAX_ORDER + 1, 2))
#: Floquet phases of the fit grid on [0, π].
N_THETA_FIT = 33
#: The largest error may be this many times the tolerance (the issue's 1 % RMS, 3 % max).
MAX_TO_RMS = 3.0
DEFAULT_FMAX_HZ = 100.0
#: Most memory a fit may take [bytes], and its model [bytes per column of the design]: 12
#: copies of the (frequencies x phases) rows and the passivity grids' rows (measured peak 0.6
#: to 0.7 of it, nf = 200 to 1600, (K, order) = (3, 8) and (6, 16)).
MAX_FIT_BYTES = 2 * 2**30
FIT_COPIES = 12
PASSIVITY_ROWS = 190_000

#: Fewest frequencies of the band, and its least top-to-bottom ratio (an octave): the size is
#: chosen, and the tolerance judged, on the band's frequencies alone, and 3 frequencies of a
#: narrow band are met by almost any chain.
MIN_FREQUENCIES = 10
MIN_BAND_RATIO = 2.0
WEIGHTING = ("relative impedance error |P - 1/C|/|1/C| (to first order that of the compliance), "
             "uniform over the band's frequencies and theta in [0, pi]")


def _checked(spectra: Spectra, fmin, fmax, neighbours, order, tolerance) -> Spectra:
    check_direction(spectra)
    fmin = -np.inf if fmin is None else check_number(fmin, "fit_fmin_hz", lo=0, unit="Hz")
    fmax = (DEFAULT_FMAX_HZ if fmax is None
            else check_number(fmax, "fit_fmax_hz", lo=0, above=True, unit="Hz"))
    if neighbours is not None:
        neighbours = check_integer(neighbours, "neighbours")
    if order is not None:
        order = check_integer(order, "order")
    tolerance = check_number(tolerance, "tolerance")
    if not fmin < fmax:
        raise InputError(f"fit_fmin_hz {fmin:g}: must be below fit_fmax_hz {fmax:g} [Hz]",
                         field="fit_fmin_hz")
    band = spectra.select(fmin, fmax)
    f = band.freq_hz
    if f.size < MIN_FREQUENCIES or f[-1] < MIN_BAND_RATIO * f[0]:
        held = f" ({f[0]:g}–{f[-1]:g} Hz)" if f.size else ""
        raise InputError(f"fit_fmin_hz {fmin:g}: the band {fmin:g}–{fmax:g} Hz of "
                         f"{spectra.source} holds {f.size} frequencies{held}, too few or too "
                         f"close to judge the track error on; expected at least {MIN_FREQUENCIES} "
                         f"frequencies over at least an octave (top >= {MIN_BAND_RATIO:g} x "
                         "bottom)", field="fit_fmin_hz")
    if spectra.n < 1:
        raise InputError(f"{spectra.source}: only the loaded foundation is given; the extended "
                         "CLM needs receivers at x = ±pitch, ±2 pitch, …")
    if neighbours is not None and not 1 <= int(neighbours) <= spectra.n:
        raise InputError(f"neighbours {neighbours}: expected 1 to {spectra.n} (the spectra's "
                         "receivers on each side)", field="neighbours")
    if order is not None and not 0 <= int(order) <= 2 * MAX_ORDER:
        raise InputError(f"order {order}: expected 0 to {2 * MAX_ORDER} poles", field="order")
    if not (np.isfinite(tolerance) and 0 < tolerance < 1):
        raise InputError(f"tolerance {tolerance:g}: expected a fraction in (0, 1), e.g. 0.01",
                         field="tolerance")
    check_fit_memory(band, min(MAX_NEIGHBOURS, band.n) if neighbours is None else int(neighbours),
                     MAX_ORDER if order is None else int(order))
    C = band.X.sum(axis=1)
    if np.any(~np.isfinite(band.X)) or np.any(C == 0):
        raise InputError(f"{spectra.source}: the spectra hold non-finite or zero compliances "
                         "in the band")
    check_symmetry(band)
    return band


def _checked_impedance(band: Spectra, theta) -> np.ndarray:
    """The soil's Floquet impedance 1/C on the fit grid [N/m], refused (naming the first
    frequency and phase) where it is not finite or outside the impedances a soil can have
    (:data:`clmfit.fit.PLAUSIBLE_IMPEDANCE_N_M`): the fit's weights 1/|1/C|² would overflow.
    """
    from clmfit.fit import PLAUSIBLE_IMPEDANCE_N_M

    lo, hi = PLAUSIBLE_IMPEDANCE_N_M
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        P = soil_impedance(band.X, band.j, theta)
        size = np.abs(P)
    bad = ~np.isfinite(P) | ~(size >= lo) | ~(size <= hi)
    if np.any(bad):
        i, t = np.argwhere(bad)[0]
        raise InputError(f"{band.source}: at {band.freq_hz[i]:g} Hz, theta = {theta[t]:.4g} rad "
                         f"|1/C| = |1 / the sum of X_j e^(i j theta)| = {size[i, t]:.3g} N/m, "
                         f"outside the {lo:g}–{hi:g} N/m a soil can have; check the "
                         "displacements' unit and the force (force_N) at that frequency")
    return P


def fit_memory(n_freq: int, neighbours: int, order: int) -> float:
    """Estimated peak memory [bytes] of fitting K = ``neighbours``, ``order`` poles on
    ``n_freq`` frequencies: every copy of the design's (K+1)(2+order) columns counted.

    Parameters
    ----------
    n_freq : int
        Frequencies in the band.
    neighbours : int
        K, the neighbours coupled.
    order : int
        Number of poles.

    Returns
    -------
    float
        The estimate [bytes].
    """
    cols = (neighbours + 1) * (2 + order)
    return 8.0 * cols * (FIT_COPIES * n_freq * N_THETA_FIT + PASSIVITY_ROWS)


def check_fit_memory(band: Spectra, neighbours: int, order: int) -> None:
    """Raise :class:`InputError`, before any work, for a fit estimated above
    :data:`MAX_FIT_BYTES` (the largest size it would try).

    Parameters
    ----------
    band : Spectra
        The spectra in the fit's band.
    neighbours : int
        Largest K tried.
    order : int
        Largest number of poles tried.
    """
    need = fit_memory(band.freq_hz.size, neighbours, order)
    if need > MAX_FIT_BYTES:
        raise InputError(
            f"{band.source}: an extended fit of {band.freq_hz.size} frequencies up to K = "
            f"{neighbours}, order {order} would take ~{need / 2**30:.3g} GiB, more than the "
            f"{MAX_FIT_BYTES / 2**30:g} GiB limit: a narrower band or a coarser frequency step, "
            "fewer neighbours or poles")


def checked_band(spectra, fit_fmin_hz, fit_fmax_hz, neighbours, order, tolerance) -> Spectra:
    """The band of ``spectra`` (a :class:`Spectra` or its file) the extended CLM is fitted on,
    the arguments of :func:`clmfit.fit_clm_extended` checked (:class:`InputError` otherwise).

    Parameters
    ----------
    spectra : Spectra, str or os.PathLike
        Soil spectra X_j(ω) [m/N], or their file (any spectra format).
    fit_fmin_hz : float or None
        Lowest frequency of the band [Hz]; None for the spectra's lowest.
    fit_fmax_hz : float or None
        Highest frequency of the band [Hz]; None for :data:`DEFAULT_FMAX_HZ` (100 Hz).
    neighbours : int or None
        Coupling orders K, 1 to the spectra's receivers on each side (at most
        :data:`MAX_NEIGHBOURS` when None: chosen by the fit).
    order : int or None
        Number of poles of every P_k, 0 to 2 · :data:`MAX_ORDER` (at most :data:`MAX_ORDER` when
        None: chosen by the fit).
    tolerance : float
        Largest RMS relative error of the track's receptance, a fraction in (0, 1) [-].

    Returns
    -------
    Spectra
        The spectra between ``fit_fmin_hz`` and ``fit_fmax_hz``: at least
        :data:`MIN_FREQUENCIES` frequencies over at least an octave, finite compliances whose
        sum is not zero, two sides alike, and the largest size the fit would try estimated
        within :data:`MAX_FIT_BYTES`.

    Raises
    ------
    InputError
        A number out of range, a band too narrow, spectra of the loaded foundation alone,
        sign-flipped or with two sides that differ, a fit too large, or compliances that are
        not finite or sum to zero.
    """
    from clmfit.spectra import spectra_arg

    spectra = spectra_arg(spectra)
    return _checked(spectra, fit_fmin_hz, fit_fmax_hz, neighbours, order, tolerance)


def fit_sized(band: Spectra, error_of, track, neighbours: int | None = None,
              order: int | None = None, tolerance: float = 0.01,
              fit_fmin_hz: float | None = None,
              fit_fmax_hz: float | None = DEFAULT_FMAX_HZ) -> ExtendedCalibrationResult:
    """The extended CLM of a band (:func:`checked_band`), its size chosen by a track's error.

    Parameters
    ----------
    band : Spectra
        The checked band of the soil spectra X_j(ω) [m/N].
    error_of : callable
        ``error_of(band)`` gives ``error(stiffness) -> (rms, largest)``, the relative error of
        what the track feels of a foundation against the same track on the soil; the
        foundation is ``stiffness(theta)``, its P(θ, ω) [N/m] of shape (nf, nθ) at the
        Floquet phases ``theta`` [rad] the error's rule takes
        (:func:`clmfit.track.extended_fit.receptance_error`).
    track : TrackParameters
        The track of the error, recorded in the result.
    neighbours, order, tolerance, fit_fmin_hz, fit_fmax_hz
        As :func:`clmfit.fit_clm_extended`.

    Returns
    -------
    ExtendedCalibrationResult
    """
    omega = band.omega
    theta = np.linspace(0.0, np.pi, N_THETA_FIT)
    P = _checked_impedance(band, theta)
    track_error = error_of(band)

    def meets(rms, top):
        return rms <= tolerance and top <= MAX_TO_RMS * tolerance

    k_range = [int(neighbours)] if neighbours is not None else range(
        1, min(MAX_NEIGHBOURS, band.n) + 1)
    orders = [int(order)] if order is not None else ORDERS
    candidates, fits, screened = [], {}, {}

    def record(K, M, core) -> bool:
        rms, top = track_error(lambda t: core.model.stiffness(omega, t))
        candidates.append(Candidate(K, M, core.model.coefficients.size + 1, core.rel_rms,
                                    core.rel_max, rms, top, core.margin, core.solver))
        return meets(rms, top)

    def constrain(K, M, poles) -> bool:
        try:
            core = fit_fixed(omega, theta, P, K, M, poles=poles)
        except SolverError as exc:
            candidates.append(Candidate(K, M, None, *[float("nan")] * 5, str(exc)))
            return False
        fits[len(candidates)] = core
        return record(K, M, core)

    def screen_then_constrain(K, M) -> bool:
        # the unconstrained fit screens a size cheaply; only one that meets the tolerance is
        # solved under the passivity constraints (or every size, when the user fixed it)
        try:
            screen = fit_fixed(omega, theta, P, K, M, constrained=False)
        except SolverError:
            return False
        screened[len(candidates)] = (K, M, screen.model.poles)
        if not record(K, M, screen) and not fixed:
            return False
        return constrain(K, M, screen.model.poles)

    fixed = neighbours is not None and order is not None
    with single_threaded_blas():
        for K in k_range:
            if len(k_range) > 1 and K < k_range[-1]:
                free = free_terms(P, theta, K)
                e = np.abs(free @ theta_factors(theta, K).T / P - 1)
                rms, top = track_error(lambda t, free=free, K=K: free @ theta_factors(t, K).T)
                candidates.append(Candidate(K, None, None, float(np.sqrt(np.mean(e**2))),
                                            float(e.max()), rms, top, float("nan"), "free"))
                if not meets(rms, top):
                    continue
            if any(screen_then_constrain(K, M) for M in orders):
                break
        if not fits and screened:  # nothing met the tolerance: the best screened size
            constrain(*screened[min(screened, key=lambda i: candidates[i].track_rms)])
    if not fits:
        raise SolverError("extended CLM fit: no candidate size could be fitted: "
                          + "; ".join(c.solver for c in candidates))
    chosen = next((i for i in fits if meets(candidates[i].track_rms, candidates[i].track_max)),
                  min(fits, key=lambda i: candidates[i].track_rms))
    return ExtendedCalibrationResult.from_fit(
        fits[chosen], candidates, chosen, band, tolerance, WEIGHTING, track,
        met=meets(candidates[chosen].track_rms, candidates[chosen].track_max),
        fmin_hz=fit_fmin_hz, fmax_hz=fit_fmax_hz, theta=theta, P=P)


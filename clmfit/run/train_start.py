"""The vehicles' state at the start of a run: their steady response to the rail already ridden.

A run starts in static equilibrium with every wheel on the profile under it, and the car
bodies and bogie frames at rest above their wheels (:mod:`clmfit.run.integrate`). On an
irregular rail that is not the state of a train that has been running: the bodies ride the
long wavelengths of the rail with a phase and an amplitude of their own. The difference is a
free vibration of the vehicle that decays with its slowest mode: the paper's car body bounces
at 0.84 Hz with a damping ratio of 0.06, which at 300 km/h falls by 1/e every 260 m
(:func:`start_decay_m`). Two runs whose starts lie at different distances from the same rail
then give different forces there (docs/vibration.md, *Where the pass starts*).

Where the rail and the wheels are sums of cosines (a drawn profile, wheel unevenness), the
start is instead the vehicles' steady state: the response of the bodies and bogies (every
vehicle dof but the wheelsets) to wheelsets that have followed the profile for ever on a
rigid rail. Per cosine A cos(Ω x + φ), at ω = vΩ, with D(ω) = K + iωC − ω²M of the vehicles
and W_a = −A e^{i(Ω x_a + φ)} the complex displacement of wheelset a (positive down; a bump
lifts it),

    X_f = −D_ff(ω)⁻¹ D_fw(ω) W,

and the start departs from the static state (−K_ff⁻¹ K_fw W, the bodies at rest above their
wheels) by Re Σ (X_f − X_qs) e^{iωt}, at t = 0 and one step back. What is left of the start
is the track's share of the wheel's motion (its dynamic deflection under the wheel, 1e-5 m
against millimetres of profile) and the fast modes of the wheel on the track.
"""

from __future__ import annotations

import math

import numpy as np

from clmfit.run.whole_vehicle import damped_eigen

#: What a run states about its start when it is the steady state.
STEADY = "steady: the car bodies and bogie frames in their steady response to the profile"
#: What a run states when it starts from rest above the wheels (a profile of samples only).
AT_REST = "at rest above the wheels (a profile without cosines: its start transient is kept)"


def profile_cosines(irregularity, n_axles: int) -> tuple | None:
    """The cosines of a run's profile, per axle: what its wheels follow.

    Parameters
    ----------
    irregularity : object
        The run's profile (:class:`~clmfit.run.irregularity.Irregularity` with ``cosines``,
        or a :class:`~clmfit.run.wheel_defects.Excitation`), or None.
    n_axles : int
        Axles of the run.

    Returns
    -------
    tuple or None
        Per axle, (amplitudes [m], wavenumbers [rad/m], phases [rad] at x = 0): the height is
        Σ A cos(Ω x + φ), positive up. None when the rail is not a sum of cosines.
    """
    if irregularity is None:
        return None
    rail = getattr(irregularity, "rail", irregularity)  # an Excitation carries its rail
    wheels = getattr(irregularity, "unevenness", ()) if rail is not irregularity else ()
    base = None if rail is None else getattr(rail, "cosines", None)
    if rail is not None and base is None:
        return None
    empty = (np.zeros(0),) * 3
    out = []
    for a in range(n_axles):
        parts = [base or empty]
        if wheels:
            parts.append(wheels[min(a, len(wheels) - 1)])
        out.append(tuple(np.concatenate([np.asarray(p[k], dtype=float) for p in parts])
                         for k in range(3)))
    return tuple(out)


def start_words(irregularity) -> str:
    """How a run over ``irregularity`` starts its vehicles (:data:`STEADY` or :data:`AT_REST`).

    Parameters
    ----------
    irregularity : object or None
        The run's profile (None: a smooth rail, on which rest is the steady state).

    Returns
    -------
    str
        The words a result states.
    """
    if irregularity is None or profile_cosines(irregularity, 1) is not None:
        return STEADY
    return AT_REST


def _free(parts) -> tuple:
    n = parts.M.shape[0]
    wheel = np.asarray(parts.wheel, dtype=int)
    free = np.setdiff1d(np.arange(n), wheel)
    mats = [np.asarray(m.toarray() if hasattr(m, "toarray") else m, dtype=float)
            for m in (parts.M, parts.C, parts.K)]
    return free, wheel, mats


def steady_departure(parts, cosines, x_lead_m: float, offsets, speed_ms: float,
                     times_s) -> np.ndarray:
    """The vehicles' steady departure from their static state on the profile [m].

    Parameters
    ----------
    parts : clmfit.run.vehicle_parts.VehicleParts
        The vehicles' matrices and wheelset dofs.
    cosines : tuple
        Per axle, (amplitudes [m], wavenumbers [rad/m], phases [rad]) (:func:`profile_cosines`).
    x_lead_m : float
        The lead axle's position at t = 0 [m].
    offsets : array_like
        Each axle's distance behind the lead axle [m].
    speed_ms : float
        Train speed [m/s].
    times_s : array_like
        Times [s] (0: the start).

    Returns
    -------
    numpy.ndarray, shape (len(times_s), n_vehicle_dofs)
        Departure of every vehicle dof from the static state on the wheels' positions at those
        times (zero at the wheelsets) [m], positive down.
    """
    free, wheel, (M, C, K) = _free(parts)
    times = np.atleast_1d(np.asarray(times_s, dtype=float))
    out = np.zeros((times.size, M.shape[0]))
    if free.size == 0:
        return out
    x_axle = x_lead_m - np.asarray(offsets, dtype=float)
    # every (axle, cosine) as one input column: the frequency and the wheelset's amplitude
    omega, col, amp = [], [], []
    for a, (A, k, phi) in enumerate(cosines):
        omega.append(speed_ms * k)
        col.append(np.full(k.size, a))
        amp.append(-A * np.exp(1j * (k * x_axle[a] + phi)))
    omega, col, amp = (np.concatenate(v) for v in (omega, col, amp))
    kff, kfw = K[np.ix_(free, free)], K[np.ix_(free, wheel)]
    quasi = -np.linalg.solve(kff, kfw)  # bodies at rest above their wheels, per unit wheel
    for w in np.unique(omega):
        on = omega == w
        d = K + 1j * w * C - w**2 * M
        x_dyn = -np.linalg.solve(d[np.ix_(free, free)], d[np.ix_(free, wheel)])
        gain = (x_dyn - quasi)[:, col[on]] * amp[on]  # (free, inputs)
        out[:, free] += (gain.sum(axis=1)[None, :] * np.exp(1j * w * times)[:, None]).real
    return out


def start_decay_m(parts, speed_ms: float) -> float:
    """The e-folding length of the vehicles' slowest free vibration on wheels held still [m]:
    how far a start from rest is remembered.

    Parameters
    ----------
    parts : clmfit.run.vehicle_parts.VehicleParts
        The vehicles' matrices and wheelset dofs.
    speed_ms : float
        Train speed [m/s].

    Returns
    -------
    float
        v / min(−Re λ) over the eigenvalues λ of the bodies and bogies [m] (inf without them).
    """
    free, _, (M, C, K) = _free(parts)
    if free.size == 0:
        return math.inf
    rate = -damped_eigen(*(X[np.ix_(free, free)] for X in (M, C, K)))[0].real
    return float(speed_ms / rate.min()) if rate.min() > 0 else math.inf

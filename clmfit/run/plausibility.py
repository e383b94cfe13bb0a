"""Whether a finished run's results are physically possible, before anything is written.

The checks before a run (stable foundation sets, passive chains on the finite track, the time
step against the highest local mode) are sufficient conditions on what they see; this one looks
at what came out. A run whose contact force, soil force or track deflection is far beyond what
a wheel on a rail can produce is refused in one line (:class:`~clmfit.errors.SolverError`,
exit 2) instead of being written with exit 0.

A train is checked as it is read: :func:`warn_light_damping` warns in one line when one of its
vehicles' body or bogie modes is damped less than :data:`LIGHT_DAMPING` (a missing damper in
the data, as the shipped Thalys's trailers had), and says what that does to a run.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from clmfit.errors import ClmfitWarning, SolverError

#: Least damping ratio ζ of a vehicle's body or bogie mode (wheelsets held) read without a
#: warning. Secondary and primary suspensions with dampers give ζ of 0.05 to 0.3 (the shipped
#: trains' 0.059 to 0.46; the metro's bodies, from its source, 0.016); the springs alone, with
#: the primary dampers seen through the bogies, gave the Thalys's undamped trailers 0.0002 to
#: 0.006. Below 0.01 a mode rings for more than 16 periods per 1/e and its resonance is
#: amplified more than 1/(2ζ) = 50 times.
LIGHT_DAMPING = 0.01
#: The speed at which the warning states how far a light mode rings [m/s] (100 km/h).
SPEED_STATED_MS = 100 / 3.6

#: Most |wheel–rail force| and |soil force under a rail seat| as a multiple of the static
#: wheel load (the sum of the axles' for the soil). Measured impact forces of wheel flats and
#: dipped joints, the harshest a track sees, are 2 to 5 times the static load (P1/P2 forces);
#: 20 times would raise the Hertz contact stress 20^(1/3) ≈ 2.7 times, to 3–4 GPa, beyond what
#: rail steel carries: a result above it is a numerical failure, not a train.
FORCE_FACTOR = 20.0
#: Most |rail, sleeper or foundation deflection| as a multiple of the static rail deflection
#: under one wheel load, times the number of axles: a dynamic amplification of 1 to 2, the
#: superposed axles of a train, and an impact each well within it.
DEFLECTION_FACTOR = 50.0

#: The result arrays that must be finite after a run.
_CHECKED = ("rail_ref", "sleeper_ref", "foundation_ref", "rail_wheel", "contact_force",
            "z_vehicle")
_DEFLECTIONS = {"rail_ref": "rail deflection at the reference sleeper",
                "sleeper_ref": "sleeper deflection at the reference sleeper",
                "foundation_ref": "foundation deflection at the reference sleeper",
                "rail_wheel": "rail deflection under the wheel"}


def check_plausible(res, label: str) -> None:
    """Raise :class:`~clmfit.errors.SolverError` unless the run's results are finite and its
    forces and deflections within :data:`FORCE_FACTOR` and :data:`DEFLECTION_FACTOR` of the
    static ones.

    Parameters
    ----------
    res : clmfit.run.simulation_result.SimulationResult
    label : str
        The case, for the message.
    """
    for name in _CHECKED:
        if not np.all(np.isfinite(getattr(res, name))):
            raise SolverError(f"{label}: the run gave a non-finite {name}; "
                              "nothing written (check the irregularity and the parameters)")
    loads = np.atleast_1d(np.asarray(res.axle_static_loads, dtype=float))
    forces = np.asarray(res.axle_contact_force, dtype=float).reshape(len(res.t), -1)
    ratio = np.max(np.abs(forces), axis=0) / np.abs(loads)
    i = int(np.argmax(ratio))
    if ratio[i] > FORCE_FACTOR:
        _refuse(label, f"a wheel-rail force of {np.max(np.abs(forces[:, i])):.4g} N on axle "
                f"{i + 1}, {ratio[i]:.3g} x its static load {loads[i]:.4g} N", FORCE_FACTOR)
    soil = np.asarray(getattr(res, "soil_force", np.zeros((0, 0))), dtype=float)
    if soil.size and np.max(np.abs(soil)) > FORCE_FACTOR * np.sum(np.abs(loads)):
        _refuse(label, f"a soil force of {np.max(np.abs(soil)):.4g} N under a rail seat, over "
                f"the axles' static loads {np.sum(np.abs(loads)):.4g} N", FORCE_FACTOR)
    bound = DEFLECTION_FACTOR * abs(res.static_deflection) * loads.size
    for name, what in _DEFLECTIONS.items():
        u = np.max(np.abs(getattr(res, name)))
        if u > bound:
            _refuse(label, f"a {what} of {u:.4g} m, "
                    f"{u / abs(res.static_deflection):.3g} x the static "
                    f"{abs(res.static_deflection):.4g} m", DEFLECTION_FACTOR)


def _refuse(label: str, what: str, factor: float) -> None:
    raise SolverError(f"{label}: the run gave {what}, beyond the {factor:g} x a track can "
                      "produce; nothing written (the run is numerically unstable: check the "
                      "foundation set, the irregularity and the time step)")


def warn_light_damping(model, where: str) -> list:
    """Warn (:class:`~clmfit.errors.ClmfitWarning`, one line) when a vehicle's body or bogie
    mode is damped less than :data:`LIGHT_DAMPING`.

    A mode of natural frequency ω and damping ratio ζ, once excited (a start, a joint), rings
    for 1/(ζω) [s], over v/(ζω) [m] of track; ridden at rail wavelengths near v/f its steady
    response is amplified about 1/(2ζ) times.

    Parameters
    ----------
    model : clmfit.run.whole_vehicle.VehicleModel
        The whole vehicles.
    where : str
        The train (its file), for the message.

    Returns
    -------
    list of (str, str, float, float)
        The light modes (:meth:`~clmfit.run.whole_vehicle.VehicleModel.damped_modes`), empty
        when there are none.
    """
    modes = model.damped_modes()
    light = [mode for mode in modes if mode[3] < LIGHT_DAMPING]
    if not light:
        return light
    kind, who, hz, zeta = min(light, key=lambda mode: mode[3])
    omega = 2 * math.pi * hz
    more = (f"; {len(light)} of the train's {len(modes)} body and bogie modes "
            f"are below {LIGHT_DAMPING:g}" if len(light) > 1 else "")
    if zeta * omega > 0:
        rings = (f"rings for 1/(ζω) = {1 / (zeta * omega):.3g} s, v/(ζω) = "
                 f"{SPEED_STATED_MS / (zeta * omega) / 1e3:.3g} km at 100 km/h, and its steady "
                 f"response near {hz:.3g} Hz (rail wavelengths v/f) is amplified about 1/(2ζ) = "
                 f"{1 / (2 * zeta):.0f} times")
    else:
        rings = "never decays, and its steady response near that frequency is unbounded"
    warnings.warn(f"{where}: {who}: {kind} at {hz:.3g} Hz has a damping ratio ζ = {zeta:.2g}, "
                  f"below {LIGHT_DAMPING:g}: once excited it {rings}; check the suspension's "
                  f"dampings (d_1, d_2{more})", ClmfitWarning, stacklevel=3)
    return light

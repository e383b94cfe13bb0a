"""Time-domain run of the one-rail vehicle over the finite track, with Hertz contact.

Track (:mod:`clmfit.run.fe`) and vehicle (:mod:`clmfit.run.vehicle`) are integrated together
by the implicit Newmark scheme with average acceleration [1]_ (γ = 1/2, β = 1/4:
unconditionally stable, second order, no numerical damping, no Rayleigh damping; all damping is
physical). The effective matrix A = K + 2C/dt + 4M/dt² does not change during the run, so it is
factorised once: by a banded Cholesky for the reference loop (:mod:`clmfit.run.newmark`; a
banded LU on a ``clm-extended`` track, whose A is indefinite), by blocks for the compiled one
(:mod:`clmfit.run.stepping`). Only the contact couples track and
vehicle. Per step,

1. the step without the new contact force is one solve, u*;
2. the response g to a unit contact pair (down on the rail at the wheel, up on the wheelset) is
   a combination of four precomputed columns of A⁻¹, recomputed when the wheel enters a new
   element, so the contact reduces to one scalar equation δ = δ* − h C_H δ^{3/2} (Hertz [2]_),
   solved by Newton's method (:func:`clmfit.run.contact.solve_contact`, monotone
   convergence);
3. u = u* − F g.

The run starts in static equilibrium under gravity (vehicle weights on the track, wheel at its
start position); the step before the start is the static state one step back, so the track
starts with the velocities of its static deflection convected at the vehicle speed. The
rail's own weight is left out: displacements are measured from the unloaded track, positive
downwards. The time step is chosen and checked in :mod:`clmfit.run.time_step`; the result is
a :class:`~clmfit.run.simulation_result.SimulationResult`.

References
----------
.. [1] N. M. Newmark, "A method of computation for structural dynamics", Journal of the
   Engineering Mechanics Division (ASCE), vol. 85, no. EM3, pp. 67-94, 1959.
.. [2] H. Hertz, "Über die Berührung fester elastischer Körper", Journal für die reine und
   angewandte Mathematik, vol. 92, pp. 156-171, 1882.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np
import scipy.sparse as sp

from clmfit.errors import InputError
from clmfit.run import stepping
from clmfit.run.contact import hertz_constant
from clmfit.run.fe import FETrack
from clmfit.run.fe_chains import stepped_mass, without_neighbours
from clmfit.run.force_record import ForceRecord
from clmfit.run.newmark import BandedCholesky, _march_reference, _Marching, banded_factor
from clmfit.run.simulation_result import SimulationResult
from clmfit.run.time_step import (
    FMAX_HZ,
    MIN_STEPS_HIGHEST_MODE,
    STEPS_PER_PERIOD,
    LocalModes,
    check_time_step,
    choose_time_step,
    local_modes,
)
from clmfit.run.train_start import profile_cosines, steady_departure
from clmfit.run.vehicle import VehicleParameters
from clmfit.run.vehicle_parts import vehicle_parts

__all__ = [
    "FMAX_HZ",
    "MIN_STEPS_HIGHEST_MODE",
    "STEPS_PER_PERIOD",
    "BandedCholesky",
    "LocalModes",
    "SimulationResult",
    "check_time_step",
    "choose_time_step",
    "integrate",
    "local_modes",
    "step_count",
]


def step_count(x_start: float, x_end: float, speed: float, dt: float) -> int:
    """Steps of a run from ``x_start`` to ``x_end`` [m] at ``speed`` [m/s], ending at or
    before ``x_end``; raises :class:`InputError` when the run is shorter than one step.

    Parameters
    ----------
    x_start, x_end : float
        Start and end of the run along the track [m].
    speed : float
        Speed [m/s].
    dt : float
        Time step [s].

    Returns
    -------
    int
        The number of steps, ≥ 1.
    """
    n = math.floor((x_end - x_start) / (speed * dt) + 1e-9)
    if n < 1:
        raise InputError(
            f"run of {x_end - x_start:g} m at {speed:g} m/s is shorter than one time step"
        )
    return n


def _static_state(fe: FETrack, parts, loads, track: np.ndarray, xs, rs, c_h: float
                  ) -> np.ndarray:
    """Track and vehicles at rest under gravity, axle a's wheel at ``xs[a]`` [m] on the rail
    irregularity ``rs[a]`` [m], given the track's static response ``track`` to all the static
    wheel loads there (the sum of each load's: the track is linear).
    """
    z_w = np.array([fe.rail_deflection(track, x) for x in xs]) + (loads / c_h) ** (2.0 / 3.0) - rs
    return np.concatenate([track, parts.static(z_w)])


def _contacts(fe: FETrack, xs, loads) -> tuple:
    """The static contact of every axle at ``xs`` [m]: (dofs (na, 4), shape functions (na, 4),
    forces (na,) [N]).
    """
    located = [fe.locate(x) for x in xs]
    dofs = np.array([fe.element_dofs(e) for e, _ in located], dtype=np.int64)
    shapes = np.array([fe.shape(xi) for _, xi in located])
    return dofs, shapes, np.asarray(loads, dtype=float)


def _check_axles(vehicle, vehicles, axle_offsets, x_start) -> tuple:
    """The axles' vehicles and offsets behind the lead axle [m], checked."""
    vehicles = (vehicle,) if vehicles is None else tuple(vehicles)
    offsets = np.zeros(1) if axle_offsets is None else np.asarray(axle_offsets, dtype=float)
    if offsets.ndim != 1 or len(offsets) != len(vehicles) or not len(vehicles):
        raise InputError(f"{len(vehicles)} vehicles and {offsets.size} axle offsets: expected "
                         "one offset per axle", field="axle_offsets")
    if not (np.all(np.isfinite(offsets)) and offsets[0] == 0 and np.all(np.diff(offsets) >= 0)):
        raise InputError("axle offsets: expected 0 for the lead axle, then distances behind it "
                         "that do not decrease [m]", field="axle_offsets")
    if x_start - offsets[-1] < 0:
        raise InputError(f"the last axle starts {offsets[-1]:g} m behind the lead axle at "
                         f"{x_start:g} m, off the rail: start the run at least {offsets[-1]:g} m "
                         "from the rail's left end", field="axle_offsets")
    return vehicles, offsets


def integrate(
    fe: FETrack,
    vehicle: VehicleParameters,
    speed_ms: float,
    dt: float,
    x_start: float,
    x_end: float,
    reference_sleeper: int | None = None,
    irregularity: Callable[[np.ndarray], np.ndarray] | None = None,
    c_h: float | None = None,
    n_frames: int = 0,
    run_in: float = 4.0,
    progress: Callable[[int], None] | None = None,
    method: str = "auto",
    vehicles=None,
    axle_offsets=None,
    soil_force_sleepers=None,
    vehicle_model=None,
    soil_force_every: int = 1,
) -> SimulationResult:
    """Run the vehicle (one axle, or several at fixed distances) from ``x_start`` to ``x_end``
    at constant ``speed_ms``.

    Parameters
    ----------
    fe : FETrack
        The track.
    vehicle : VehicleParameters
        The axle (its one-rail half is used); the lead axle when ``vehicles`` is given.
    speed_ms : float
        Speed [m/s], > 0 (the public :func:`clmfit.simulate` takes km/h).
    dt : float
        Time step [s], checked by :func:`check_time_step` for every axle.
    x_start, x_end : float
        Lead wheel positions at the start and the end [m], inside the rail.
    reference_sleeper : int, optional
        Sleeper whose deflections are recorded; the middle one by default.
    irregularity : callable, optional
        Rail-top irregularity r(x) [m] (positive up) for an array of positions [m]; with a
        ``wheel_height(axle, x)`` method (:class:`clmfit.run.wheel_defects.Excitation`) each
        axle's wheel surface is added to it.
    c_h : float, optional
        Hertz constant [N/m^1.5]; from the lead vehicle's radii by default.
    n_frames : int
        Snapshots of the whole rail and foundation to keep (for an animation).
    run_in : float
        Length of the start transient [m]: the contact-force maximum is taken once the wheel is
        ``run_in`` past the start, or over the reference sleeper if that comes first.
    progress : callable, optional
        Called with the number of steps done since the last call.
    method : str
        ``numpy``: the reference loop, one Python iteration per step; ``compiled``: the same
        scheme compiled by numba (:mod:`clmfit.run.stepping`), equal to round-off;
        ``auto``: compiled.
    vehicles : sequence of VehicleParameters, optional
        One per axle, the lead axle first (default: ``(vehicle,)``). Every axle is its own
        half-bogie; the axles interact only through the track.
    axle_offsets : sequence of float, optional
        Distance of each axle behind the lead axle [m]: 0 first, then non-decreasing. Every axle
        must be on the rail all along (``x_start`` ≥ the last offset).
    soil_force_sleepers : sequence of int, optional
        Sleepers under which the force of the ballast on the foundation (winkler: on the ground)
        is recorded at every step (:attr:`SimulationResult.soil_force`).
    vehicle_model : clmfit.run.whole_vehicle.VehicleModel, optional
        Whole vehicles (car bodies and bogie frames that bounce and pitch) on the axles of
        ``vehicles`` and ``axle_offsets`` instead of independent half-bogies; ``vehicles``
        then give each axle's wheel radius and the time-step check.
    soil_force_every : int
        Keep the soil forces of every this many steps only, low-pass filtered as the run goes
        (:class:`clmfit.run.force_record.ForceRecord`: equal to
        :func:`clmfit.run.soil_forces.decimate` of the whole record, in a fraction of its
        memory); 1 (default): every step.

    Returns
    -------
    SimulationResult
    """
    wall0 = time.perf_counter()
    if method == "auto":
        method = "compiled"
    if method not in ("compiled", "numpy"):
        raise InputError(f"method {method!r}: expected auto, compiled or numpy", field="method")
    if not (speed_ms > 0 and math.isfinite(speed_ms)):
        raise InputError(f"speed_ms = {speed_ms!r} m/s: expected a positive speed",
                         field="speed_ms")
    vehicles, offsets = _check_axles(vehicle, vehicles, axle_offsets, x_start)
    if c_h is None:
        c_h = hertz_constant(vehicles[0].wheel_radius, vehicles[0].rail_radius)
    for v in dict.fromkeys(vehicles):
        check_time_step(dt, local_modes(fe, v, c_h))
    if not (0 <= x_start < x_end <= fe.length):
        raise InputError(
            f"run from {x_start:g} m to {x_end:g} m: must lie on the rail (0 to {fe.length:g} m)"
        )
    ref = fe.n_sleepers // 2 if reference_sleeper is None else int(reference_sleeper)
    if not 0 <= ref < fe.n_sleepers:
        raise InputError(f"reference sleeper {ref}: expected 0 to {fe.n_sleepers - 1}",
                         field="reference_sleeper")
    soil = _soil_force_sleepers(fe, soil_force_sleepers)
    if not (isinstance(soil_force_every, int | np.integer) and soil_force_every >= 1):
        raise InputError(f"soil_force_every {soil_force_every!r}: expected a whole number of "
                         "steps, 1 or more", field="soil_force_every")

    n_steps = step_count(x_start, x_end, speed_ms, dt)
    t = np.arange(n_steps + 1) * dt
    x = x_start + speed_ms * t
    na = len(vehicles)
    r = np.zeros((n_steps + 1, na))
    wheel = getattr(irregularity, "wheel_height", None)  # wheel features (wheel_defects)
    if irregularity is not None:
        for a in range(na):
            r[:, a] = np.asarray(irregularity(x - offsets[a]), dtype=float)
            if wheel is not None:
                r[:, a] += wheel(a, x - offsets[a])

    # global matrices: track, then the vehicles (three bodies z_c, z_b, z_w of every axle, or
    # the whole vehicles' bodies, bogies and wheelsets)
    parts = vehicle_parts(vehicles, vehicle_model, offsets)
    nt = fe.n_dof
    n = nt + parts.M.shape[0]
    iw = nt + parts.wheel
    # (the chains' mass M′ of clmfit.run.fe_chains: their neighbour terms stepped explicitly)
    M, C, K = (sp.block_diag([base, v], format="csr")
               for base, v in ((stepped_mass(fe, dt), parts.M), (fe.C, parts.C),
                               (fe.K, parts.K)))
    # Newmark average acceleration in its equivalent three-level displacement form:
    #   A u_{n+1} = B u_n + D u_{n-1} + f_{n+1} + 2 f_n + f_{n-1},
    #   A = K + 2C/dt + 4M/dt², B = 8M/dt² − 2K, D = −(K − 2C/dt + 4M/dt²),
    # obtained by eliminating velocities and accelerations from the Newmark relations written at
    # three consecutive steps (exact for any forces f_k, hence for the nonlinear contact). It is
    # written for the departure Δu = u − u_s from the static start u_s (K u_s = f_s, so
    # A − B − D = 4K removes it): the large static offsets of the vehicle (~0.4 m) would
    # otherwise bring round-off of order eps·|u|/(ω dt)² into the slow car-body mode.
    a_mat = without_neighbours(fe, K + (2 / dt) * C + (4 / dt**2) * M)
    definite = fe.foundation != "clm-extended"  # see fe_extended: elements may be negative
    if method == "compiled":
        solver = stepping.prepare(a_mat, K, C, nt, block_size(fe), dt, definite,
                                  condensed_dofs(fe), block_band(fe), iw, parts.groups)
    else:
        solver = banded_factor(a_mat, definite)

    # static start (gravity is balanced by the static contact forces; only contact changes); the
    # step before the start is the static state with the train one step back: the static
    # deflection bowls already move with the wheels, which shortens the start transient
    loads = (np.array([v.static_wheel_load for v in vehicles]) if vehicle_model is None
             else vehicle_model.static_wheel_loads())
    x_ref = float(fe.x_sleepers[ref])
    xs0 = x[0] - offsets
    xs_back = np.maximum(xs0 - speed_ms * dt, 0.0)
    r_back = (np.zeros(na) if irregularity is None
              else np.asarray(irregularity(xs_back), dtype=float))
    if wheel is not None:
        r_back = r_back + np.array([wheel(a, xs_back[a]) for a in range(na)])
    # one factorisation of K: unit loads at every wheel, at the start and one step back, and at
    # the reference sleeper
    unit = fe.static_responses([*xs0, *xs_back, x_ref], 1.0)
    u_s = _static_state(fe, parts, loads, loads @ unit[:na], xs0, r[0], c_h)
    du_back = _static_state(fe, parts, loads, loads @ unit[na:2 * na], xs_back, r_back,
                            c_h) - u_s  # Δu_{-1}
    static_defl = loads[0] * fe.rail_deflection(unit[-1], x_ref)
    static_contact = _contacts(fe, xs0, loads)
    f_const = np.zeros(n)  # −4 c_s: the static contact pairs, four times
    for a in range(na):
        f_const[static_contact[0][a]] -= 4 * loads[a] * static_contact[1][a]
    f_const[iw] += 4 * loads
    cosines = profile_cosines(irregularity, na)
    if cosines is not None:  # the bodies' steady ride on the rail before the start
        moved = np.zeros((2, n))
        moved[:, nt:] = steady_departure(parts, cosines, x[0], offsets, speed_ms, (0.0, -dt))
        u_s += moved[0]
        du_back += moved[1] - moved[0]
        f_const -= 4 * (K @ moved[0])  # the constant −4 K u_s of the Δu form

    rec = [fe.rail_w[fe.elements_per_bay * ref], fe.sleeper_dof[ref]]
    has_f = len(fe.foundation_dof) > 0
    if has_f:
        rec.append(fe.foundation_dof[ref])
    rec = np.array([*rec, *(nt + np.array(parts.lead))])
    rec_s = u_s[rec]
    chain_dofs = fe.foundation_dof if has_f else fe.sleeper_dof
    record = None
    if soil.size and soil_force_every > 1:
        record = ForceRecord(n_steps, int(soil_force_every), fe.track.k_b, fe.track.d_b, dt,
                             fe.ballast_compression(u_s, soil),
                             fe.ballast_compression(u_s + du_back, soil))
    run = _Marching(
        fe=fe, n=n, iw=iw, dt=dt, x=x, offsets=offsets, r=r, u_s=u_s, c_h=float(c_h),
        delta0=(loads / c_h) ** (2.0 / 3.0), solver=solver, M=M, K=K, C=C, f_const=f_const,
        du_back=du_back, past=(_contacts(fe, xs_back, loads), static_contact), rec=rec,
        soil_sleepers=soil, last_element=len(fe.x_nodes) - 2,
        frame_every=max(n_steps // n_frames, 1) if n_frames > 0 else 0,
        frame_dofs=(fe.rail_w, chain_dofs), progress=progress,
        soil_record=record if method == "compiled" else None,
    )
    load_s = 0.0
    if method == "compiled":
        hist, w_wheel, force, elong, frames, max_it, lost, load_s = stepping.march(run)
    else:
        hist, w_wheel, force, elong, frames, max_it, lost = _march_reference(run)
        if record is not None:
            record.add(elong)
    if record is None:
        soil_force = ballast_force(fe, soil, elong, u_s, du_back, dt)
    else:
        del elong
        soil_force = record.finish()
    frames_t, frames_rail, frames_found = frames
    u_rec = hist + rec_s
    return SimulationResult(
        foundation=fe.foundation, speed=float(speed_ms), dt=float(dt), t=t, x_wheel=x,
        rail_ref=u_rec[:, 0].copy(), sleeper_ref=u_rec[:, 1].copy(),
        foundation_ref=u_rec[:, 2].copy() if has_f else np.zeros(n_steps + 1),
        rail_wheel=w_wheel, contact_force=force[:, 0].copy(), z_vehicle=u_rec[:, -3:].copy(),
        irregularity=r[:, 0].copy(), x_ref=x_ref, reference_sleeper=ref,
        static_wheel_load=float(loads[0]),
        static_deflection=float(static_defl), c_h=float(c_h), newton_max_iter=max_it,
        contact_loss_steps=lost, n_dof=n, wall_s=time.perf_counter() - wall0 - load_s,
        load_s=load_s,
        frames_t=frames_t, frames_rail=frames_rail, frames_foundation=frames_found,
        x_nodes=fe.x_nodes, x_sleepers=fe.x_sleepers,
        x_settled=min(x_start + max(run_in, 0.0), x_ref),
        axle_contact_force=force, axle_offsets=offsets, axle_static_loads=loads,
        soil_force_sleepers=soil,
        soil_force=soil_force, soil_force_every=int(soil_force_every) if record else 1,
    )


def block_size(fe: FETrack) -> int:
    """Dofs of one block of the compiled solve: one sleeper bay (see :func:`block_band`).

    Parameters
    ----------
    fe : FETrack
        The assembled finite track.

    Returns
    -------
    int
        Dofs per block.
    """
    return int(fe.sleeper_dof[1] - fe.sleeper_dof[0])


def condensed_dofs(fe: FETrack) -> np.ndarray:
    """The dofs the compiled solve eliminates before its blocks: an extended chain's internal
    dofs and the rail's nodes between sleepers (then only the rail's sleeper node and the
    foundation of a bay carry its couplings to the K bays either side: shorter recurrences;
    with one bay per block, as for the other foundations, this would gain nothing).

    Parameters
    ----------
    fe : FETrack
        The assembled finite track.

    Returns
    -------
    numpy.ndarray of int
        The dofs eliminated.
    """
    if fe.foundation != "clm-extended":
        return fe.internal_dof.ravel()
    ne = fe.elements_per_bay
    between = np.ones(len(fe.rail_w), dtype=bool)
    between[::ne] = False
    return np.sort(np.concatenate([fe.internal_dof.ravel(), fe.rail_w[between],
                                   fe.rail_theta[between]]))


def block_band(fe: FETrack) -> int:
    """How many blocks (sleeper bays) apart the compiled solve's blocks couple: K for an
    extended chain coupled to K neighbours, one for every other foundation (and for an
    extended chain with K = 0, an extended Lysmer: the rail still joins neighbouring bays).

    Parameters
    ----------
    fe : FETrack
        The assembled finite track.

    Returns
    -------
    int
        The band, in blocks.
    """
    return max(fe.soil.K, 1) if fe.foundation == "clm-extended" else 1


def _soil_force_sleepers(fe: FETrack, sleepers) -> np.ndarray:
    """The sleepers whose soil force is recorded, checked."""
    idx = np.zeros(0, dtype=np.int64) if sleepers is None else np.asarray(sleepers)
    if idx.ndim != 1 or (idx.size and not np.issubdtype(idx.dtype, np.integer)):
        raise InputError("soil_force_sleepers: expected a sequence of sleeper indices",
                         field="soil_force_sleepers")
    idx = idx.astype(np.int64)
    if idx.size and not (idx.min() >= 0 and idx.max() < fe.n_sleepers):
        raise InputError(f"soil_force_sleepers: expected sleepers 0 to {fe.n_sleepers - 1}",
                         field="soil_force_sleepers")
    return idx


def ballast_force(fe: FETrack, sleepers, elong, u_s, du_back, dt: float) -> np.ndarray:
    """Force of the ballast on what lies under it [N], positive down, from its compressions.

    Parameters
    ----------
    fe : FETrack
        The track: its k_b [N/m] and d_b [N s/m], and where each ballast's ends are.
    sleepers : numpy.ndarray of int
        The sleepers of the recorded compressions.
    elong : numpy.ndarray, shape (n_steps + 1, len(sleepers))
        Δ(u_sleeper − u_below) at every step, from the static start [m]; overwritten (the
        record is the largest array of a run: one more array is made, not six).
    u_s, du_back : numpy.ndarray
        The static start and Δu one step before it [m].
    dt : float
        Time step [s].

    Returns
    -------
    numpy.ndarray, shape (n_steps + 1, len(sleepers))
        k_b e + d_b ė, the compression rate ė by central differences (second order, like the
        integrator; the step before the start is the static state one step back, the last
        step a backward difference).
    """
    if not len(sleepers):
        return np.zeros((len(elong), 0))
    e = np.asarray(elong, dtype=float)
    e += fe.ballast_compression(u_s, sleepers)
    before = fe.ballast_compression(u_s + du_back, sleepers)
    # 2 dt ė: central differences, the sample before the start the static state one step back,
    # after the end 2 e[-1] − e[-2] (a backward difference)
    out = np.empty_like(e)
    if len(e) > 1:
        np.subtract(e[2:], e[:-2], out=out[1:-1])
        out[0] = e[1] - before
        out[-1] = 2 * (e[-1] - e[-2])
    else:
        out[0] = e[0] - before
    out *= fe.track.d_b / (2 * dt)
    e *= fe.track.k_b
    out += e
    return out

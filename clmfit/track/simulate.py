"""Time-domain run of the one-rail vehicle over the finite track, with Hertz contact.

Track (:mod:`clmfit.track.fe`) and vehicle (:mod:`clmfit.track.vehicle`) are integrated together
by the implicit Newmark scheme with average acceleration (γ = 1/2, β = 1/4: unconditionally
stable, second order, no numerical damping, no Rayleigh damping; all damping is physical). The
effective matrix A = K + 2C/dt + 4M/dt² does not change during the run: it is symmetric positive
definite and banded (the numbering runs along the track), so it is factorised once by a banded
Cholesky (LAPACK ``dpbtrf``) and every solve is one banded back-substitution (``dpbtrs``),
several times faster than a general sparse LU on this small band. Only the contact couples
track and vehicle. Per step,

1. the step without the new contact force is one back-substitution, u*;
2. the response g to a unit contact pair (down on the rail at the wheel, up on the wheelset) is
   a combination of four precomputed columns of A⁻¹, recomputed when the wheel enters a new
   element, so the contact reduces to one scalar equation δ = δ* − h C_H δ^{3/2}, solved by
   Newton's method (:func:`clmfit.track.contact.solve_contact`, monotone convergence);
3. u = u* − F g.

The run starts in static equilibrium under gravity (vehicle weights on the track, wheel at its
start position); the step before the start is the static state one step back, so the track
starts with the velocities of its static deflection convected at the vehicle speed. The
rail's own weight is left out: displacements are measured from the unloaded track, positive
downwards.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.linalg import lapack

from clmfit.errors import InputError, SolverError
from clmfit.track import stepping
from clmfit.track.contact import hertz_constant, linearised_stiffness, solve_contact
from clmfit.track.fe import FETrack, hermite
from clmfit.track.vehicle import VehicleParameters

#: Default highest frequency of interest [Hz] and steps per period there.
FMAX_HZ = 500.0
STEPS_PER_PERIOD = 20
#: Fewest steps per period of the highest local mode (contact, sleeper, foundation mass).
MIN_STEPS_HIGHEST_MODE = 10


@dataclass(frozen=True)
class LocalModes:
    """Frequencies of the track's and contact's highest local modes [Hz].

    Attributes
    ----------
    contact_hz : float
        Wheelset against the rail mass of one sleeper bay through the linearised Hertz spring.
    sleeper_hz : float
        Sleeper between pad and ballast, √((k_p + k_b)/m_s)/2π.
    foundation_hz : float
        Foundation mass between ballast and soil, √((k_b + k_f + 4 k_c)/m_f)/2π (0 for winkler
        and for a massless foundation, m_f = 0, whose degrees of freedom are first order).
    """

    contact_hz: float
    sleeper_hz: float
    foundation_hz: float

    @property
    def highest_hz(self) -> float:
        """The highest of the three [Hz]."""
        return max(self.contact_hz, self.sleeper_hz, self.foundation_hz)

    @property
    def highest_name(self) -> str:
        """Which mode is the highest."""
        d = {"contact": self.contact_hz, "sleeper": self.sleeper_hz,
             "foundation": self.foundation_hz}
        return max(d, key=d.get)


def local_modes(fe: FETrack, vehicle: VehicleParameters, c_h: float) -> LocalModes:
    """Estimate the highest local modes of the coupled system (see :class:`LocalModes`)."""
    t = fe.track
    k_h = linearised_stiffness(c_h, vehicle.static_wheel_load)
    m_rail = t.mass_per_length * t.spacing
    contact = math.sqrt(k_h * (2.0 / vehicle.m_w + 1.0 / m_rail)) / (2 * math.pi)
    sleeper = math.sqrt((t.k_p + t.k_b) / t.m_s) / (2 * math.pi)
    found = 0.0
    if fe.soil is not None and fe.soil.m_f > 0:  # a massless foundation (m_f = 0) has no mode
        s = fe.soil
        found = math.sqrt((t.k_b + s.k_f + 4 * max(s.k_c, 0.0)) / s.m_f) / (2 * math.pi)
    return LocalModes(contact, sleeper, found)


def _round_down(x: float) -> float:
    """Largest 1, 2 or 5 × 10^k not above x."""
    p = 10.0 ** math.floor(math.log10(x))
    for m in (5.0, 2.0, 1.0):
        if m * p <= x * (1 + 1e-12):
            return m * p
    return p


def choose_time_step(modes: LocalModes, fmax_hz: float = FMAX_HZ) -> float:
    """Time step [s]: ``STEPS_PER_PERIOD`` steps per period at ``fmax_hz`` [Hz], and at least
    ``MIN_STEPS_HIGHEST_MODE`` per period of the highest local mode, rounded down to 1, 2, 5·10^k.
    """
    if not (fmax_hz > 0 and math.isfinite(fmax_hz)):
        raise InputError(f"--dt-fmax {fmax_hz!r}: expected a positive frequency in Hz")
    dt = min(1.0 / (STEPS_PER_PERIOD * fmax_hz),
             1.0 / (MIN_STEPS_HIGHEST_MODE * modes.highest_hz))
    return _round_down(dt)


def check_time_step(dt: float, modes: LocalModes) -> None:
    """Raise :class:`InputError` when dt resolves the highest local mode by fewer than
    ``MIN_STEPS_HIGHEST_MODE`` steps per period, suggesting a time step that does."""
    if not (dt > 0 and math.isfinite(dt)):
        raise InputError(f"--dt {dt!r}: expected a positive time step in s")
    limit = 1.0 / (MIN_STEPS_HIGHEST_MODE * modes.highest_hz)
    if dt > limit * (1 + 1e-9):
        raise InputError(
            f"--dt {dt:g} s is too large for the track's highest mode ({modes.highest_name}, "
            f"{modes.highest_hz:.0f} Hz, needs {MIN_STEPS_HIGHEST_MODE} steps per period); "
            f"use --dt {_round_down(limit):g} or smaller"
        )


@dataclass(frozen=True)
class SimulationResult:
    """Time histories and summary of one run.

    Attributes
    ----------
    foundation : str
        Foundation of the track.
    speed : float
        Vehicle speed [m/s].
    dt : float
        Time step [s].
    t : numpy.ndarray
        Times [s], from 0 (static start) to the end of the run.
    x_wheel : numpy.ndarray
        Wheel position along the rail [m].
    rail_ref, sleeper_ref, foundation_ref : numpy.ndarray
        Rail, sleeper and foundation deflection at the reference sleeper [m], positive down
        (foundation_ref is zero for a winkler track).
    rail_wheel : numpy.ndarray
        Rail deflection under the wheel [m].
    contact_force : numpy.ndarray
        Wheel–rail force [N], positive in compression.
    z_vehicle : numpy.ndarray, shape (n, 3)
        Car body, bogie frame and wheelset displacements [m], positive down.
    irregularity : numpy.ndarray
        Rail irregularity under the wheel [m], positive up (0 on a smooth rail).
    x_ref : float
        Position of the reference sleeper [m].
    reference_sleeper : int
        Its index.
    static_wheel_load : float
        Static wheel load on the rail [N].
    static_deflection : float
        Static rail deflection at the reference sleeper with the static wheel load on it [m].
    c_h : float
        Hertz constant [N/m^1.5].
    newton_max_iter : int
        Most Newton iterations of the contact in one step.
    contact_loss_steps : int
        Steps with the wheel off the rail.
    n_dof : int
        Degrees of freedom of track and vehicle.
    wall_s : float
        Wall time of the time stepping [s] (set-up and factorisation included; not ``load_s``).
    load_s : float
        Wall time of loading the compiled stepping's kernels [s]: once per process (from
        numba's on-disk cache, a fraction of a second; compiling them, after an install or a
        change of the code, ~10 s); 0 for the reference loop and later runs.
    frames_t : numpy.ndarray
        Times of the stored snapshots [s].
    frames_rail, frames_foundation : numpy.ndarray, shape (n_frames, n_nodes or n_sleepers)
        Rail deflection at every node and foundation (winkler: sleeper) deflection under every
        sleeper at the snapshot times [m].
    x_nodes, x_sleepers : numpy.ndarray
        Rail node and sleeper positions [m].
    x_settled : float
        Wheel position from which the start transient is taken as over [m]; the contact-force
        maximum is taken from there on.
    """

    foundation: str
    speed: float
    dt: float
    t: np.ndarray
    x_wheel: np.ndarray
    rail_ref: np.ndarray
    sleeper_ref: np.ndarray
    foundation_ref: np.ndarray
    rail_wheel: np.ndarray
    contact_force: np.ndarray
    z_vehicle: np.ndarray
    irregularity: np.ndarray
    x_ref: float
    reference_sleeper: int
    static_wheel_load: float
    static_deflection: float
    c_h: float
    newton_max_iter: int
    contact_loss_steps: int
    n_dof: int
    wall_s: float
    load_s: float
    frames_t: np.ndarray
    frames_rail: np.ndarray
    frames_foundation: np.ndarray
    x_nodes: np.ndarray
    x_sleepers: np.ndarray
    x_settled: float

    @property
    def simulated_s(self) -> float:
        """Simulated time [s]."""
        return float(self.t[-1])

    @property
    def steps(self) -> int:
        """Number of time steps."""
        return len(self.t) - 1

    @property
    def max_rail_deflection(self) -> float:
        """Largest rail deflection at the reference sleeper [m]."""
        return float(self.rail_ref.max())

    @property
    def max_contact_force(self) -> float:
        """Largest contact force once the start transient is over (wheel past x_settled) [N]."""
        return float(self.contact_force[self.x_wheel >= self.x_settled].max())

    @property
    def amplification(self) -> float:
        """Dynamic amplification factor: max rail deflection over the static deflection [-]."""
        return self.max_rail_deflection / self.static_deflection

    def summary(self) -> dict:
        """The figures a report or a JSON file needs (SI; deflections positive down)."""
        return {
            "foundation": self.foundation,
            "speed_m_s": self.speed,
            "max_rail_deflection_down_m": self.max_rail_deflection,
            "static_rail_deflection_down_m": self.static_deflection,
            "dynamic_amplification": self.amplification,
            "max_contact_force_n": self.max_contact_force,
            "static_wheel_load_n": self.static_wheel_load,
            "contact_force_ratio": self.max_contact_force / self.static_wheel_load,
            "contact_loss_steps": self.contact_loss_steps,
            "hertz_constant_n_m1_5": self.c_h,
            "newton_max_iter": self.newton_max_iter,
            "dt_s": self.dt,
            "steps": self.steps,
            "n_dof": self.n_dof,
            "simulated_s": self.simulated_s,
            "wall_s": self.wall_s,
            "reference_sleeper_x_m": self.x_ref,
            "settled_from_x_m": self.x_settled,
            "max_contact_force_whole_run_n": float(self.contact_force.max()),
        }


def _upper_band(a, bw: int) -> np.ndarray:
    """Upper band storage (LAPACK/BLAS, ``lower=0``) of a symmetric sparse matrix."""
    a = sp.triu(a, format="coo")
    if a.nnz and int((a.col - a.row).max()) > bw:
        raise ValueError("matrix band wider than bw")
    ab = np.zeros((bw + 1, a.shape[0]))
    np.add.at(ab, (bw - (a.col - a.row), a.col), a.data)
    return ab


def step_count(x_start: float, x_end: float, speed: float, dt: float) -> int:
    """Steps of a run from ``x_start`` to ``x_end`` [m] at ``speed`` [m/s], ending at or
    before ``x_end``; raises :class:`InputError` when the run is shorter than one step."""
    n = math.floor((x_end - x_start) / (speed * dt) + 1e-9)
    if n < 1:
        raise InputError(
            f"run of {x_end - x_start:g} m at {speed:g} m/s is shorter than one time step"
        )
    return n


def _static_state(fe: FETrack, vehicle: VehicleParameters, track: np.ndarray, x: float,
                  r: float, c_h: float) -> np.ndarray:
    """Track and vehicle (z_c, z_b, z_w) at rest under gravity, wheel at ``x`` [m], given the
    track's static response ``track`` to the static wheel load there."""
    w_load = vehicle.static_wheel_load
    u = np.zeros(fe.n_dof + 3)
    u[: fe.n_dof] = track
    z_w = fe.rail_deflection(u[: fe.n_dof], x) + (w_load / c_h) ** (2.0 / 3.0) - r
    u[fe.n_dof:] = z_w + vehicle.static_offsets()
    return u


class BandedCholesky:
    """Cholesky factor of a sparse symmetric positive definite banded matrix.

    Parameters
    ----------
    a : scipy.sparse matrix
        Symmetric positive definite; only its upper band is read.
    """

    def __init__(self, a):
        upper = sp.triu(a, format="coo")
        bw = int((upper.col - upper.row).max()) if upper.nnz else 0
        cb, info = lapack.dpbtrf(_upper_band(upper, bw))
        if info != 0:
            raise SolverError(
                f"the effective Newmark matrix is not positive definite (LAPACK info {info}): "
                "check masses, stiffnesses and the passivity of the foundation damping"
            )
        self.factor = cb
        self.bandwidth = bw
        self._solve = lapack.dpbtrs

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Solve A x = b for a vector or a matrix of right-hand sides."""
        x, info = self._solve(self.factor, b)
        if info != 0:  # pragma: no cover - only for malformed input
            raise SolverError(f"banded back-substitution failed (LAPACK info {info})")
        return x


@dataclass(frozen=True)
class _Marching:
    """What the time stepping of one run needs, shared by the reference and compiled paths.

    ``x``, ``r``: wheel position and irregularity at every step [m]; ``u_s``: the static start;
    ``du_back``: Δu at the step before the start; ``past``: the contact (dofs, shape functions,
    force [N]) at steps −1 and 0; ``M``, ``K``, ``C``: the global matrices; ``solver``: A
    factorised for the path that runs (a :class:`BandedCholesky`, or
    :func:`clmfit.track.stepping.prepare`'s); ``f_const``: −4 times the static contact pair;
    ``frame_dofs``: rail deflections and the chain (foundation or sleeper) of a snapshot.
    """

    fe: FETrack
    n: int
    iw: int
    dt: float
    x: np.ndarray
    r: np.ndarray
    u_s: np.ndarray
    c_h: float
    delta0: float
    solver: object
    M: sp.csr_matrix
    K: sp.csr_matrix
    C: sp.csr_matrix
    f_const: np.ndarray
    du_back: np.ndarray
    past: tuple
    rec: np.ndarray
    last_element: int
    frame_every: int
    frame_dofs: tuple
    progress: Callable[[int], None] | None

    @property
    def n_steps(self) -> int:
        """Number of time steps."""
        return len(self.x) - 1

    def frame_times(self) -> np.ndarray:
        """Step indices of the snapshots."""
        if not self.frame_every:
            return np.zeros(0, dtype=int)
        return np.arange(0, self.n_steps + 1, self.frame_every)

    def frames(self, du: np.ndarray, steps: np.ndarray) -> tuple:
        """Snapshots (times, rail, chain) from Δu at the frame dofs, shape (n_frames, n)."""
        du = du.reshape(len(steps), self.n)
        rail, chain = (self.u_s[d] + du[:, d] for d in self.frame_dofs)
        return steps * self.dt, rail, chain


def _march_reference(run: _Marching):
    """The reference time stepping (numpy and LAPACK, one Python iteration per step).

    Returns
    -------
    (hist, w_wheel, force, frames, max_it, lost)
        Δu at the recorded dofs, rail deflection under the wheel [m], contact force [N] at
        every step, the snapshots (see :meth:`_Marching.frames`), most Newton iterations and
        steps without contact.
    """
    fe, n, iw, x, r, u_s, c_h = run.fe, run.n, run.iw, run.x, run.r, run.u_s, run.c_h
    lu = run.solver
    nt = fe.n_dof
    le = fe.element_length
    n_steps = run.n_steps
    dt, M, K, C = run.dt, run.M, run.K, run.C
    b_mat = ((8 / dt**2) * M - 2 * K).tocsr()
    d_mat = (-(K - (2 / dt) * C + (4 / dt**2) * M)).tocsr()
    # Δu_n and Δu_{n-1} live in one buffer whose halves swap roles every step, so the
    # right-hand side is one sparse product with [B D] or [D B]
    rhs_mat = (sp.hstack([b_mat, d_mat], format="csr"), sp.hstack([d_mat, b_mat], format="csr"))
    unit_w = np.zeros(n)
    unit_w[iw] = 1.0
    g_w = lu.solve(unit_w)
    h_w = float(g_w[iw])
    hist = np.empty((n_steps + 1, len(run.rec)))  # Δu at the recorded dofs
    w_wheel = np.empty(n_steps + 1)
    force = np.empty(n_steps + 1)
    frame_steps = run.frame_times()
    frame_du = []
    buf = np.zeros(2 * n)
    buf[n:] = run.du_back
    halves = (buf[:n], buf[n:])
    hist[0] = 0.0
    w_wheel[0] = fe.rail_deflection(u_s[:nt], x[0])
    force[0] = run.past[1][2]
    if run.frame_every:
        frame_du.append(halves[0].copy())
    e_cur = -1
    g_e = h_e = dofs = None
    past = list(run.past)  # (dofs, N, F) at n−1, n
    delta = run.delta0
    z_ws = u_s[iw]
    max_it = 0
    lost = 0
    since = 0
    progress = run.progress
    for i in range(1, n_steps + 1):
        e = min(max(int(x[i] // le), 0), run.last_element)
        if e != e_cur:
            dofs = fe.element_dofs(e)
            unit = np.zeros((n, 4))
            unit[dofs, np.arange(4)] = 1.0
            g_e = lu.solve(unit)
            h_e = g_e[dofs, :]
            us_e = u_s[dofs]
            e_cur = e
        nvec = hermite((x[i] - e * le) / le, le)
        # step i: Δu_{i-1} is in half (i - 1) % 2, Δu_{i-2} in half i % 2 (overwritten)
        rhs = rhs_mat[(i - 1) % 2] @ buf
        rhs += run.f_const
        (d1, n1, f1), (d0, n0, f0) = past
        rhs[d0] += (2 * f0) * n0
        rhs[d1] += f1 * n1
        rhs[iw] -= 2 * f0 + f1
        du_star = lu.solve(rhs)
        d_star = z_ws + du_star[iw] - nvec @ (us_e + du_star[dofs]) + r[i]
        h = float(nvec @ h_e @ nvec) + h_w
        delta, f, it = solve_contact(c_h, d_star, h, delta)
        max_it = max(max_it, it)
        du_now = halves[i % 2]
        if f > 0.0:
            np.subtract(du_star, f * (g_w - g_e @ nvec), out=du_now)
        else:
            lost += 1
            du_now[:] = du_star
        past = [past[1], (dofs, nvec, f)]
        hist[i] = du_now[run.rec]
        w_wheel[i] = nvec @ (us_e + du_now[dofs])
        force[i] = f
        if run.frame_every and i % run.frame_every == 0:
            frame_du.append(du_now.copy())
        since += 1
        if progress is not None and since >= 500:
            progress(since)
            since = 0
    if progress is not None and since:
        progress(since)
    frames = run.frames(np.array(frame_du), frame_steps)
    return hist, w_wheel, force, frames, max_it, lost


def simulate(
    fe: FETrack,
    vehicle: VehicleParameters,
    speed: float,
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
) -> SimulationResult:
    """Run the vehicle from ``x_start`` to ``x_end`` at constant ``speed``.

    Parameters
    ----------
    fe : FETrack
        The track.
    vehicle : VehicleParameters
        The axle (its one-rail half is used).
    speed : float
        Speed [m/s], > 0.
    dt : float
        Time step [s], checked by :func:`check_time_step`.
    x_start, x_end : float
        Wheel positions at the start and the end [m], inside the rail.
    reference_sleeper : int, optional
        Sleeper whose deflections are recorded; the middle one by default.
    irregularity : callable, optional
        Rail-top irregularity r(x) [m] (positive up) for an array of positions [m].
    c_h : float, optional
        Hertz constant [N/m^1.5]; from the vehicle's radii by default.
    n_frames : int
        Snapshots of the whole rail and foundation to keep (for an animation).
    run_in : float
        Length of the start transient [m]: the contact-force maximum is taken once the wheel is
        ``run_in`` past the start, or over the reference sleeper if that comes first.
    progress : callable, optional
        Called with the number of steps done since the last call.
    method : str
        ``numpy``: the reference loop, one Python iteration per step; ``compiled``: the same
        scheme compiled by numba (:mod:`clmfit.track.stepping`), equal to round-off;
        ``auto``: compiled when numba is installed.

    Returns
    -------
    SimulationResult
    """
    wall0 = time.perf_counter()
    if method == "auto":
        method = "compiled" if stepping.available() else "numpy"
    if method not in ("compiled", "numpy"):
        raise InputError(f"method {method!r}: expected auto, compiled or numpy")
    if method == "compiled" and not stepping.available():
        raise InputError("method 'compiled' needs numba, which is not installed")
    if not (speed > 0 and math.isfinite(speed)):
        raise InputError(f"speed {speed!r} m/s: expected a positive speed")
    if c_h is None:
        c_h = hertz_constant(vehicle.wheel_radius, vehicle.rail_radius)
    check_time_step(dt, local_modes(fe, vehicle, c_h))
    if not (0 <= x_start < x_end <= fe.length):
        raise InputError(
            f"run from {x_start:g} m to {x_end:g} m: must lie on the rail (0 to {fe.length:g} m)"
        )
    ref = fe.n_sleepers // 2 if reference_sleeper is None else int(reference_sleeper)
    if not 0 <= ref < fe.n_sleepers:
        raise InputError(f"reference sleeper {ref}: expected 0 to {fe.n_sleepers - 1}")

    n_steps = step_count(x_start, x_end, speed, dt)
    t = np.arange(n_steps + 1) * dt
    x = x_start + speed * t
    r = np.zeros_like(x) if irregularity is None else np.asarray(irregularity(x), dtype=float)

    # global matrices: track, then the three vehicle bodies (z_c, z_b, z_w)
    mv, cv, kv = vehicle.matrices()
    nt = fe.n_dof
    n = nt + 3
    iw = nt + 2
    M = sp.block_diag([fe.M, sp.csr_matrix(mv)], format="csr")
    C = sp.block_diag([fe.C, sp.csr_matrix(cv)], format="csr")
    K = sp.block_diag([fe.K, sp.csr_matrix(kv)], format="csr")
    # Newmark average acceleration in its equivalent three-level displacement form:
    #   A u_{n+1} = B u_n + D u_{n-1} + f_{n+1} + 2 f_n + f_{n-1},
    #   A = K + 2C/dt + 4M/dt², B = 8M/dt² − 2K, D = −(K − 2C/dt + 4M/dt²),
    # obtained by eliminating velocities and accelerations from the Newmark relations written at
    # three consecutive steps (exact for any forces f_k, hence for the nonlinear contact). It is
    # written for the departure Δu = u − u_s from the static start u_s (K u_s = f_s, so
    # A − B − D = 4K removes it): the large static offsets of the vehicle (~0.4 m) would
    # otherwise bring round-off of order eps·|u|/(ω dt)² into the slow car-body mode.
    a_mat = K + (2 / dt) * C + (4 / dt**2) * M
    if method == "compiled":
        bay = int(fe.sleeper_dof[1] - fe.sleeper_dof[0])
        solver = stepping.prepare(a_mat, K, C, nt, bay, dt)
    else:
        solver = BandedCholesky(a_mat)

    # static start (gravity is balanced by the static contact force; only contact changes); the
    # step before the start is the static state with the wheel one step back: the static
    # deflection bowl already moves with the wheel, which shortens the start transient
    w_load = vehicle.static_wheel_load
    x_ref = float(fe.x_sleepers[ref])
    x_back = max(x[0] - speed * dt, 0.0)
    statics = fe.static_responses([x[0], x_back, x_ref], w_load)
    u_s = _static_state(fe, vehicle, statics[0], x[0], r[0], c_h)
    delta0 = (w_load / c_h) ** (2.0 / 3.0)
    static_defl = fe.rail_deflection(statics[2], x_ref)
    le = fe.element_length
    e0, xi0 = fe.locate(x[0])
    static_contact = (fe.element_dofs(e0), hermite(xi0, le), w_load)
    f_const = np.zeros(n)  # −4 c_s: the static contact pair, four times
    f_const[static_contact[0]] -= 4 * w_load * static_contact[1]
    f_const[iw] += 4 * w_load

    last_element = len(fe.x_nodes) - 2
    rec = [fe.rail_w[fe.elements_per_bay * ref], fe.sleeper_dof[ref]]
    has_f = len(fe.foundation_dof) > 0
    if has_f:
        rec.append(fe.foundation_dof[ref])
    rec = np.array([*rec, nt, nt + 1, nt + 2])
    rec_s = u_s[rec]
    chain_dofs = fe.foundation_dof if has_f else fe.sleeper_dof

    r_back = float(irregularity(np.array([x_back]))[0]) if irregularity is not None else 0.0
    du_back = _static_state(fe, vehicle, statics[1], x_back, r_back, c_h) - u_s  # Δu_{-1}
    e_back, xi_back = fe.locate(x_back)
    back_contact = (fe.element_dofs(e_back), hermite(xi_back, le), w_load)
    run = _Marching(
        fe=fe, n=n, iw=iw, dt=dt, x=x, r=r, u_s=u_s, c_h=float(c_h), delta0=delta0, solver=solver,
        M=M, K=K, C=C, f_const=f_const, du_back=du_back,
        past=(back_contact, static_contact), rec=rec, last_element=last_element,
        frame_every=max(n_steps // n_frames, 1) if n_frames > 0 else 0,
        frame_dofs=(fe.rail_w, chain_dofs), progress=progress,
    )
    load_s = 0.0
    if method == "compiled":
        hist, w_wheel, force, frames, max_it, lost, load_s = stepping.march(run)
    else:
        hist, w_wheel, force, frames, max_it, lost = _march_reference(run)
    frames_t, frames_rail, frames_found = frames
    u_rec = hist + rec_s
    return SimulationResult(
        foundation=fe.foundation, speed=float(speed), dt=float(dt), t=t, x_wheel=x,
        rail_ref=u_rec[:, 0].copy(), sleeper_ref=u_rec[:, 1].copy(),
        foundation_ref=u_rec[:, 2].copy() if has_f else np.zeros(n_steps + 1),
        rail_wheel=w_wheel, contact_force=force, z_vehicle=u_rec[:, -3:].copy(),
        irregularity=r, x_ref=x_ref, reference_sleeper=ref, static_wheel_load=w_load,
        static_deflection=float(static_defl), c_h=float(c_h), newton_max_iter=max_it,
        contact_loss_steps=lost, n_dof=n, wall_s=time.perf_counter() - wall0 - load_s,
        load_s=load_s,
        frames_t=frames_t, frames_rail=frames_rail, frames_foundation=frames_found,
        x_nodes=fe.x_nodes, x_sleepers=fe.x_sleepers,
        x_settled=min(x_start + max(run_in, 0.0), x_ref),
    )

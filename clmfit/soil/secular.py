"""The Rayleigh secular function of an elastic layered half-space, and its roots.

A Rayleigh mode of horizontal wavenumber k at circular frequency ω is a motion of the free
surface without any traction on it: the 2×2 surface impedance Z(k, ω) of
:func:`clmfit.soil.kernel.surface_impedance` (the layers' stiffness matrices condensed onto the
surface) is singular. For an undamped profile and a phase velocity c = ω/k below the
half-space's shear speed (waves that decay into the half-space: trapped, not leaky modes),
Z₀₀ and Z₁₁ are real and Z₀₁ = −Z₁₀ imaginary, so

    F(k, ω) = det Z(k, ω) / (G_hs k)²

is real (G_hs the half-space's shear modulus: F is dimensionless and of order one). Its zeros
are the modes; it also has poles (where a layer clamped on both faces resonates), across which
it changes sign too. The roots are bracketed on a grid of phase velocities per frequency that
is dense where the layers' vertical phases turn quickly, refined together (a vectorised
Illinois false position, bisection-safeguarded), and kept only where |F| vanishes (a pole's
|F| grows instead). Where |F| has a local minimum between grid points without a sign change
(two roots closer than the grid), that stretch is sampled again more finely.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from clmfit.soil.kernel import surface_impedance
from clmfit.soil.profile import SoilProfile

#: Lowest phase velocity searched, as a fraction of the slowest shear speed: below every
#: layer's Rayleigh speed (0.874 c_s at ν = 0), where no mode exists.
LOW_FRACTION = 0.8
#: The search stops this far (relative) below the half-space's shear speed, where ν_s = 0.
TOP_GAP = 1e-9
#: Grid points over the phase-velocity range, and per radian of the layers' vertical phase.
BASE_POINTS = 48
POINTS_PER_RADIAN = 4.0
#: Points put into a grid interval suspected of holding two roots, and how often.
SPLIT_POINTS = 12
SPLIT_PASSES = 3
#: Relative width of a bracket at which its root is taken as found.
ROOT_RTOL = 1e-12
MAX_ITERATIONS = 100
#: Every this many steps of the false position, one bisection (so that every bracket shrinks).
BISECT_EVERY = 4
#: A bracket whose F grows by this factor over its ends' is a pole: its refinement stops.
POLE_GROWTH = 100.0
#: Relative steps of the central differences of F in k and ω (group velocity).
DIFF_STEP = 1e-6


def elastic(profile: SoilProfile) -> SoilProfile:
    """The profile without damping (β = ξ = 0 in every layer): the dispersion curves are those
    of the elastic soil."""
    layers = tuple(dataclasses.replace(layer, beta_s=0.0, xi=0.0) for layer in profile.layers)
    return SoilProfile(layers, profile.damping)


def speed_range(profile: SoilProfile) -> tuple[float, float]:
    """(lowest, highest) phase velocity of a trapped Rayleigh mode searched [m/s]."""
    cs = [layer.cs_ms for layer in profile.layers]
    return LOW_FRACTION * min(cs), cs[-1] * (1.0 - TOP_GAP)


def secular(profile: SoilProfile, k, omega) -> np.ndarray:
    """F(k, ω) = Re det Z(k, ω) / (G_hs k)² of an elastic profile [-] (see the module)."""
    Z = surface_impedance(profile, k, omega)
    det = Z[..., 0, 0] * Z[..., 1, 1] - Z[..., 0, 1] * Z[..., 1, 0]
    scale = profile.halfspace.mu_pa * np.asarray(k, dtype=float)
    return det.real / (scale * scale)


def _secular_c(profile, c, omega):
    return secular(profile, omega / c, omega)


def phase_grid(profile: SoilProfile, omega: float, lo: float, hi: float) -> np.ndarray:
    """Phase velocities at which F is sampled at one ω [m/s], increasing from ``lo`` to ``hi``.

    Evenly spaced in t(c) = BASE_POINTS·(c − lo)/(hi − lo) + POINTS_PER_RADIAN·Φ(c), with Φ the
    sum over the layers of the vertical phases ω h √(1/c_w² − 1/c²) of their propagating S and
    P waves: consecutive roots are about π apart in Φ, and Φ turns steeply just above each
    layer's wave speeds, where the roots crowd.
    """
    c = np.linspace(lo, hi, 4001)
    slow2 = 1.0 / (c * c)
    phase = np.zeros_like(c)
    for layer in profile.layers[:-1]:
        for speed in (layer.cs_ms, layer.cp_ms):
            phase += omega * layer.thickness_m * np.sqrt(np.maximum(speed**-2 - slow2, 0.0))
    t = BASE_POINTS * (c - lo) / (hi - lo) + POINTS_PER_RADIAN * phase
    n = int(np.ceil(t[-1])) + 1
    return np.interp(np.linspace(0.0, t[-1], n), t, c)


def find_roots(profile: SoilProfile, omega: np.ndarray, modes: int) -> np.ndarray:
    """Phase velocities of the first ``modes`` Rayleigh modes at each ω [m/s], NaN where the
    mode does not exist (below its cut-off), shape (modes, nω).

    Parameters
    ----------
    profile : SoilProfile
        An elastic profile (:func:`elastic`).
    omega : numpy.ndarray, shape (nω,)
        Circular frequencies [rad/s] > 0.
    modes : int
        How many modes, the fundamental first.
    """
    lo, hi = speed_range(profile)
    grids = [phase_grid(profile, w, lo, hi) for w in omega]
    values = _evaluate(profile, grids, np.arange(omega.size), omega)
    roots = _roots_in_order(profile, grids, values, omega, modes)
    # Only below the last mode wanted: resample where two roots may share an interval.
    limit = np.array([r[modes - 1] if len(r) >= modes else hi for r in roots])
    extra = _close_pairs(profile, grids, values, omega, limit)
    out = np.full((modes, omega.size), np.nan)
    for i in range(omega.size):
        found = np.sort(np.concatenate([roots[i], extra[i]]))[:modes]
        out[:found.size, i] = found
    return out


def _evaluate(profile, grids, which, omega) -> list:
    """F on the grids of the frequencies ``which`` (indices into ``omega``), in one call of the
    kernel."""
    sizes = [grids[i].size for i in which]
    if not sizes:
        return []
    c = np.concatenate([grids[i] for i in which])
    F = _secular_c(profile, c, np.repeat(omega[which], sizes))
    return np.split(F, np.cumsum(sizes)[:-1])


def _brackets(grids, values):
    """(a, b, F(a), F(b), frequency index, rank within the frequency) of every sign change."""
    parts = []
    for i, (c, F) in enumerate(zip(grids, values, strict=True)):
        cells = np.flatnonzero(np.signbit(F[:-1]) != np.signbit(F[1:]))
        parts.append((c[cells], c[cells + 1], F[cells], F[cells + 1],
                      np.full(cells.size, i), np.arange(cells.size)))
    return tuple(np.concatenate(v) for v in zip(*parts, strict=True))


def _roots_in_order(profile, grids, values, omega, modes) -> list:
    """The roots of each frequency's sign changes, lowest first, until ``modes`` are found:
    the brackets are refined a few per frequency at a time (poles are refined too, then
    dropped), so that the many above the last mode wanted cost nothing."""
    a, b, fa, fb, owner, rank = _brackets(grids, values)
    roots = [np.empty(0) for _ in omega]
    done = np.zeros(omega.size, int)  # brackets refined per frequency
    while True:
        need = np.array([modes - len(r) for r in roots])
        take = (rank >= done[owner]) & (rank < done[owner] + need[owner] + 1) & (need[owner] > 0)
        if not take.any():
            return roots
        x, ok = _refine(profile, a[take], b[take], fa[take], fb[take], omega[owner[take]])
        for i in np.unique(owner[take]):
            mine = owner[take] == i
            roots[i] = np.concatenate([roots[i], np.sort(x[mine & ok])])
            done[i] += int(mine.sum())


def _close_pairs(profile, grids, values, omega, limit) -> list:
    """Roots missed by the grid below ``limit`` (per frequency).

    Where |F| has a local minimum with no sign change on either side, two roots (or none: an
    osculation) may share an interval: the two intervals beside it are sampled again with
    :data:`SPLIT_POINTS` points each, and so on inside the new samples, :data:`SPLIT_PASSES`
    times; every sign change found is refined. The intervals resampled never held a sign
    change, so no root is found twice.
    """
    found = [np.empty(0) for _ in omega]
    rows = [(c[None, :], F[None, :]) for c, F in zip(grids, values, strict=True)]
    t = np.linspace(0.0, 1.0, SPLIT_POINTS + 2)
    for _ in range(SPLIT_PASSES):
        new = []
        for i, (c, F) in enumerate(rows):
            mag, change = np.abs(F), np.signbit(F[:, :-1]) != np.signbit(F[:, 1:])
            dip = ((mag[:, 1:-1] < mag[:, :-2]) & (mag[:, 1:-1] < mag[:, 2:])
                   & ~change[:, :-1] & ~change[:, 1:] & (c[:, 1:-1] < limit[i]))
            r, j = np.nonzero(dip)
            j = j + 1
            left, mid, right = c[r, j - 1, None], c[r, j, None], c[r, j + 1, None]
            new.append(np.concatenate([left + (mid - left) * t[:-1], mid + (right - mid) * t],
                                      axis=1))
        which = np.array([i for i, rc in enumerate(new) if rc.size], dtype=int)
        if which.size == 0:
            break
        flat = [rc.ravel() for rc in new]
        rows = [(rc, np.empty(rc.shape)) for rc in new]
        for i, F in zip(which, _evaluate(profile, flat, which, omega), strict=True):
            rows[i] = (new[i], F.reshape(new[i].shape))
        parts = []
        for i in which:
            c, F = rows[i]
            cell = np.nonzero(np.signbit(F[:, :-1]) != np.signbit(F[:, 1:]))
            after = (cell[0], cell[1] + 1)
            parts.append((c[cell], c[after], F[cell], F[after], np.full(cell[0].size, i)))
        a, b, fa, fb, owner = (np.concatenate(v) for v in zip(*parts, strict=True))
        if a.size:
            x, ok = _refine(profile, a, b, fa, fb, omega[owner])
            for i in np.unique(owner[ok]):
                found[i] = np.concatenate([found[i], x[ok & (owner == i)]])
    return found


def _refine(profile, a, b, fa, fb, omega):
    """The sign change inside each bracket [a, b] of F(·, ω), all at once, and whether it is a
    root (|F| vanishing there) rather than a pole.

    Illinois false position (the end kept twice has its value halved, so both ends close in),
    with a bisection where the step falls outside the bracket and every
    :data:`BISECT_EVERY`-th step. A bracket is done when it, or the last step, is narrower than
    :data:`ROOT_RTOL` of the speed, or when F grows :data:`POLE_GROWTH` times above its first ends'
    (a pole).
    """
    a, b, fa, fb = (np.array(v, dtype=float) for v in (a, b, fa, fb))
    start = np.minimum(np.abs(fa), np.abs(fb))
    top = POLE_GROWTH * np.maximum(np.abs(fa), np.abs(fb))
    pole = np.zeros(a.shape, bool)
    active = np.ones(a.shape, bool)
    for it in range(MAX_ITERATIONS):
        active &= np.abs(b - a) > ROOT_RTOL * np.abs(b)
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        ai, bi, fai, fbi = a[idx], b[idx], fa[idx], fb[idx]
        with np.errstate(invalid="ignore", divide="ignore"):
            x = bi - fbi * (bi - ai) / (fbi - fai)
        bad = ~np.isfinite(x) | (x <= np.minimum(ai, bi)) | (x >= np.maximum(ai, bi))
        bad |= it % BISECT_EVERY == BISECT_EVERY - 1
        x = np.where(bad, 0.5 * (ai + bi), x)
        fx = _secular_c(profile, x, omega[idx])
        grows = np.abs(fx) > top[idx]
        pole[idx[grows]] = True
        converged = (np.abs(x - bi) <= ROOT_RTOL * np.abs(x)) | (fx == 0.0)
        swap = np.signbit(fx) != np.signbit(fbi)
        # swap: the sign change lies between b and x; otherwise between a (kept, its value
        # halved after a false-position step) and x
        a[idx] = np.where(swap, bi, ai)
        fa[idx] = np.where(swap, fbi, np.where(bad, fai, 0.5 * fai))
        b[idx], fb[idx] = x, fx
        active[idx[grows | converged]] = False
    root = b
    return root, (np.abs(fb) < 1e-3 * start) & ~pole


def group_velocity(profile: SoilProfile, c: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """dω/dk = −(∂F/∂k)/(∂F/∂ω) at the roots c (implicit differentiation of F(k, ω) = 0,
    central differences) [m/s]; NaN where c is NaN. ``c`` and ``omega`` broadcast."""
    c, omega = np.broadcast_arrays(np.asarray(c, dtype=float), np.asarray(omega, dtype=float))
    ok = np.isfinite(c)
    out = np.full(c.shape, np.nan)
    if not ok.any():
        return out
    w, k = omega[ok], omega[ok] / c[ok]
    hk, hw = DIFF_STEP * k, DIFF_STEP * w
    kk = np.concatenate([k + hk, k - hk, k, k])
    ww = np.concatenate([w, w, w + hw, w - hw])
    F = secular(profile, kk, ww).reshape(4, -1)
    dk = (F[0] - F[1]) / (2 * hk)
    dw = (F[2] - F[3]) / (2 * hw)
    out[ok] = -dk / dw
    return out

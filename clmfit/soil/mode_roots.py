"""The roots of the secular functions: the phase velocities of the Rayleigh modes.

At each frequency both secular functions of :mod:`clmfit.soil.secular` are sampled on a grid
of phase velocities that is dense where the layers' vertical phases turn quickly; every sign
change of either is refined (all brackets of all frequencies at once: a vectorised Illinois
false position, bisection-safeguarded) and kept only where the function vanishes (a pole's
value grows instead). A root found in both functions is one mode. Where |F| has a local
minimum between grid points without a sign change (two roots closer than the grid), that
stretch is sampled again more finely.

Refining one bracket at a time with :func:`scipy.optimize.brentq` would cost one call of the
kernel per step (about 2 ms for five layers, for 10⁵ steps); together, a step of every
bracket is one call.
"""

from __future__ import annotations

import numpy as np

from clmfit.soil.profile import SoilProfile
from clmfit.soil.secular import secular, speed_range

#: Grid points over the phase-velocity range, and per radian of the layers' vertical phase.
BASE_POINTS = 48
POINTS_PER_RADIAN = 4.0
#: Points put into each of the two intervals beside a dip of |F|, and how many times.
SPLIT_POINTS = 12
SPLIT_PASSES = 3
#: Relative width of a bracket (or of the last step) at which its root is taken as found.
ROOT_RTOL = 1e-12
MAX_ITERATIONS = 100
#: Every this many steps of the false position, one bisection (so that every bracket shrinks).
BISECT_EVERY = 4
#: A bracket whose F grows by this factor over its first ends' is a pole: its refinement stops.
POLE_GROWTH = 100.0
#: Two roots closer than this (relative) are one mode found in both functions.
SAME_ROOT = 1e-8


def find_roots(profile: SoilProfile, omega: np.ndarray, modes: int,
               every_dip: bool = False) -> np.ndarray:
    """Phase velocities of the first ``modes`` Rayleigh modes at each ω [m/s], NaN where the
    mode does not exist (below its cut-off), shape (modes, nω).

    Parameters
    ----------
    profile : SoilProfile
        An elastic profile (:func:`clmfit.soil.secular.elastic`).
    omega : numpy.ndarray, shape (nω,)
        Circular frequencies [rad/s] > 0.
    modes : int
        How many modes, the fundamental first.
    every_dip : bool
        Resample every place where two roots may share an interval of the grid, not only
        those below the last mode wanted, so that their sign changes are refined in the same
        round as the grid's (the same roots: fewer calls of the kernel where about every
        mode that exists is wanted, more samples where only a few are).
    """
    lo, hi = speed_range(profile)
    grids = phase_grids(profile, omega, lo, hi)
    values = _evaluate(profile, grids, np.arange(omega.size), omega)
    # resample where two roots may share an interval (any found above the last mode wanted
    # is dropped with the others)
    if every_dip:
        close = _close_pairs(profile, grids, values, omega, np.full(omega.size, hi))
        roots, extra = _roots_in_order(profile, grids, values, omega, modes, close)
    else:
        roots, _ = _roots_in_order(profile, grids, values, omega, modes, None)
        x, owner = roots
        rank = _ranks(owner)
        limit = np.full(omega.size, hi)
        limit[owner[rank == modes - 1]] = x[rank == modes - 1]
        close = _close_pairs(profile, grids, values, omega, limit)
        extra = (np.empty(0), np.empty(0, dtype=np.intp))
        if close is not None:
            x, ok = _refine(profile, *close[:5], omega[close[5]])
            extra = (x[ok], close[5][ok])
    x, owner = _distinct_by(np.concatenate([roots[0], extra[0]]),
                            np.concatenate([roots[1], extra[1]]))
    rank = _ranks(owner)
    out = np.full((modes, omega.size), np.nan)
    first = rank < modes
    out[rank[first], owner[first]] = x[first]
    return out


def phase_grids(profile: SoilProfile, omega, lo: float, hi: float) -> list:
    """:func:`phase_grid` at each ω of ``omega`` [m/s] (the layers' phases per unit ω found
    once).

    Parameters
    ----------
    profile : SoilProfile
        The soil.
    omega : numpy.ndarray, shape (nω,)
        Circular frequencies [rad/s].
    lo, hi : float
        The range of phase velocities [m/s] (:func:`clmfit.soil.secular.speed_range`).

    Returns
    -------
    list of numpy.ndarray
        The phase velocities of each ω [m/s].
    """
    c = np.linspace(lo, hi, 4001)
    slow2 = 1.0 / (c * c)
    per_omega = np.zeros_like(c)  # Φ(c)/ω
    for layer in profile.layers[:-1]:
        for speed in (layer.cs_ms, layer.cp_ms):
            per_omega += layer.thickness_m * np.sqrt(np.maximum(speed**-2 - slow2, 0.0))
    base = BASE_POINTS * (c - lo) / (hi - lo)
    grids = []
    for w in np.atleast_1d(omega):
        t = base + (POINTS_PER_RADIAN * float(w)) * per_omega
        n = int(np.ceil(t[-1])) + 1
        grids.append(np.interp(np.linspace(0.0, t[-1], n), t, c))
    return grids


def phase_grid(profile: SoilProfile, omega: float, lo: float, hi: float) -> np.ndarray:
    """Phase velocities at which F is sampled at one ω [m/s], increasing from ``lo`` to ``hi``.

    Evenly spaced in t(c) = BASE_POINTS·(c − lo)/(hi − lo) + POINTS_PER_RADIAN·Φ(c), with Φ the
    sum over the layers of the vertical phases ω h √(1/c_w² − 1/c²) of their propagating S and
    P waves: consecutive roots are about π apart in Φ, and Φ turns steeply just above each
    layer's wave speeds, where the roots crowd.

    Parameters
    ----------
    profile : SoilProfile
        The soil.
    omega : float
        Circular frequency [rad/s].
    lo, hi : float
        The range of phase velocities [m/s] (:func:`clmfit.soil.secular.speed_range`).

    Returns
    -------
    numpy.ndarray
        The phase velocities [m/s].
    """
    return phase_grids(profile, np.array([omega], dtype=float), lo, hi)[0]


def _distinct_by(x: np.ndarray, owner: np.ndarray) -> tuple:
    """The roots x of each frequency ``owner`` sorted (by frequency, then root), with those of
    one frequency closer than :data:`SAME_ROOT` (relative) taken once: (roots, owners).
    """
    order = np.lexsort((x, owner))
    x, owner = x[order], owner[order]
    keep = np.ones(x.size, dtype=bool)
    keep[1:] = (owner[1:] != owner[:-1]) | (np.diff(x) > SAME_ROOT * x[1:])
    return x[keep], owner[keep]


def _ranks(owner: np.ndarray) -> np.ndarray:
    """Each entry's place among those of its frequency, for ``owner`` sorted."""
    if owner.size == 0:
        return np.empty(0, dtype=np.intp)
    start = np.flatnonzero(np.concatenate([[True], owner[1:] != owner[:-1]]))
    return np.arange(owner.size) - np.repeat(start, np.diff(np.append(start, owner.size)))


def _evaluate(profile, grids, which, omega) -> list:
    """Both secular functions, shape (2, n), on the grids of the frequencies ``which``
    (indices into ``omega``), in one call.
    """
    sizes = [grids[i].size for i in which]
    if not sizes:
        return []
    c = np.concatenate([grids[i] for i in which])
    w = np.repeat(omega[which], sizes)
    F = secular(profile, w / c, w)
    return np.split(F, np.cumsum(sizes)[:-1], axis=1)


def _changes(F):
    """Where consecutive values along the last axis change sign (both finite)."""
    ok = np.isfinite(F[..., :-1]) & np.isfinite(F[..., 1:])
    return ok & (np.signbit(F[..., :-1]) != np.signbit(F[..., 1:]))


def _brackets(grids, values):
    """(a, b, F(a), F(b), function, frequency index, rank) of every sign change of either
    function; ranked by speed within each frequency (the grids end to end, the changes
    across two grids' ends left out).
    """
    c = np.concatenate(grids)
    F = np.concatenate(values, axis=1)
    owner = np.repeat(np.arange(len(grids)), [g.size for g in grids])
    kind, cell = np.nonzero(_changes(F) & (owner[:-1] == owner[1:]))
    # by frequency, then speed (stable: F₀'s before F₁'s in one cell)
    order = np.lexsort((c[cell], owner[cell]))
    kind, cell = kind[order], cell[order]
    mine = owner[cell]
    return (c[cell], c[cell + 1], F[kind, cell], F[kind, cell + 1], kind, mine, _ranks(mine))


def _roots_in_order(profile, grids, values, omega, modes, close) -> tuple:
    """The roots of each frequency's sign changes, lowest first, until ``modes`` are found:
    the brackets are refined a few per frequency at a time (poles are refined too, then
    dropped), so that the many above the last mode wanted cost nothing; and the roots of
    the brackets ``close`` (:func:`_close_pairs`), refined with the first round. Two pairs
    (roots, their frequencies' indices), the first sorted by frequency and root.
    """
    a, b, fa, fb, kind, owner, rank = _brackets(grids, values)
    total = np.bincount(owner, minlength=omega.size)  # brackets per frequency
    roots = (np.empty(0), np.empty(0, dtype=np.intp))  # (roots, their frequencies), sorted
    extra = (np.empty(0), np.empty(0, dtype=np.intp))
    done = np.zeros(omega.size, int)  # brackets refined per frequency
    while True:
        need = modes - np.bincount(roots[1], minlength=omega.size)
        # each mode is a sign change of both functions (and poles are some more); where no
        # more than another batch would be left, all at once (a round of refinement costs
        # its iterations' calls of the kernel whatever its size)
        upto = done + 2 * need + 2
        upto = np.where(total - upto <= 2 * need + 2, total, upto)
        take = (rank >= done[owner]) & (rank < upto[owner]) & (need[owner] > 0)
        if not take.any() and close is None:
            return roots, extra
        parts = [(a[take], b[take], fa[take], fb[take], kind[take], owner[take])]
        if close is not None:
            parts.append(close)
        a_, b_, fa_, fb_, kind_, owner_ = (np.concatenate(v) for v in zip(*parts, strict=True))
        x, ok = _refine(profile, a_, b_, fa_, fb_, kind_, omega[owner_])
        n = int(take.sum())
        if close is not None:
            extra = (x[n:][ok[n:]], owner_[n:][ok[n:]])
            close = None
        x, ok = x[:n], ok[:n]
        roots = _distinct_by(np.concatenate([roots[0], x[ok]]),
                             np.concatenate([roots[1], owner[take][ok]]))
        done += np.bincount(owner[take], minlength=omega.size)


def _close_pairs(profile, grids, values, omega, limit):
    """The brackets (a, b, F(a), F(b), function, frequency index) of the roots the grid
    missed below ``limit`` (per frequency), or None.

    Where |F| of either function has a local minimum with no sign change on either side, two
    roots (or none: an osculation) may share an interval: the two intervals beside it are
    sampled again with :data:`SPLIT_POINTS` points each, and so on inside the new samples,
    :data:`SPLIT_PASSES` times; every sign change found is a bracket (of all passes
    together). The intervals resampled held no sign change of that function. Every
    frequency's rows of samples are handled together (the grids end to end, then rows of
    equal length).
    """
    # the first pass on the grids end to end: a dip's three samples of one frequency
    sizes = np.array([c.size for c in grids])
    c = np.concatenate(grids)
    F = np.concatenate(values, axis=1)
    owner = np.repeat(np.arange(len(grids)), sizes)
    inside = (owner[:-2] == owner[2:])[None, :]
    kinds, rows, owners = _dips(np.broadcast_to(c, F.shape), F, owner[1:-1], limit, inside)
    t = np.linspace(0.0, 1.0, SPLIT_POINTS + 2)
    brackets = []
    for _ in range(SPLIT_PASSES):
        if kinds.size == 0:
            break
        left, mid, right = (rows[:, j, None] for j in range(3))
        c = np.concatenate([left + (mid - left) * t[:-1], mid + (right - mid) * t], axis=1)
        w = omega[owners][:, None]
        F = secular(profile, w / c, np.broadcast_to(w, c.shape))[kinds, np.arange(kinds.size)]
        cell = np.nonzero(_changes(F))
        after = (cell[0], cell[1] + 1)
        brackets.append((c[cell], c[after], F[cell], F[after], kinds[cell[0]],
                         owners[cell[0]]))
        kinds, rows, owners = _dips(c, F, owners[:, None], limit, True, kinds)
    if not brackets:
        return None
    out = tuple(np.concatenate(v) for v in zip(*brackets, strict=True))
    return out if out[0].size else None


def _dips(c, F, owner, limit, inside, kinds=None):
    """The local minima of |F| along each row with no sign change on either side, below the
    row's frequency's ``limit`` (and where ``inside``): their functions, their three samples
    of c (dips × 3) and their frequencies. ``kinds``: each row's function (None: row r is
    function r).
    """
    mag, change = np.abs(F), _changes(F)
    dip = ((mag[:, 1:-1] < mag[:, :-2]) & (mag[:, 1:-1] < mag[:, 2:])
           & ~change[:, :-1] & ~change[:, 1:] & inside
           & (c[:, 1:-1] < limit[np.broadcast_to(owner, c[:, 1:-1].shape)]))
    r, j = np.nonzero(dip)
    samples = np.stack([c[r, j], c[r, j + 1], c[r, j + 2]], axis=1)
    owners = np.broadcast_to(owner, dip.shape)[r, j]
    return (r if kinds is None else kinds[r]), samples, owners


def _refine(profile, a, b, fa, fb, kind, omega):
    """The sign change inside each bracket [a, b] of F_kind(·, ω), all at once, and whether it
    is a root (F vanishing there) rather than a pole.

    Illinois false position (the end kept twice has its value halved, so both ends close in),
    with a bisection where the step falls outside the bracket and every
    :data:`BISECT_EVERY`-th step. A bracket is done when it, or the last step, is narrower than
    :data:`ROOT_RTOL` of the speed, or when F grows :data:`POLE_GROWTH` times above its first
    ends' (a pole).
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
        fx = secular(profile, omega[idx] / x, omega[idx])[kind[idx], np.arange(idx.size)]
        grows = ~(np.abs(fx) <= top[idx])  # NaN too
        pole[idx[grows]] = True
        converged = (np.abs(x - bi) <= ROOT_RTOL * np.abs(x)) | (fx == 0.0)
        swap = np.signbit(fx) != np.signbit(fbi)
        # swap: the sign change lies between b and x; otherwise between a (kept, its value
        # halved after a false-position step) and x
        a[idx] = np.where(swap, bi, ai)
        fa[idx] = np.where(swap, fbi, np.where(bad, fai, 0.5 * fai))
        b[idx], fb[idx] = x, fx
        active[idx[grows | converged]] = False
    return b, (np.abs(fb) < 1e-3 * start) & ~pole

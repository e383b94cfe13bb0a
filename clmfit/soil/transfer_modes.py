"""The guided-mode poles of a layered soil's kernel, for the free-field transfer functions.

The surface compliance G(k, ω) = Z₀₀/det Z of a layered half-space (:mod:`clmfit.soil.kernel`)
has a pole at each trapped Rayleigh mode. Its real wavenumber ω/c for the elastic profile is a
root of the secular functions (:func:`clmfit.soil.mode_roots.find_roots`, the dispersion
curves); with damping the pole moves below the real axis. It is found from the elastic root by
Newton's method on D(k) = det Z(k, ω)/(G_hs k)² with the complex moduli, at complex k
(derivative by a central difference, D being analytic near the trapped modes, where k > k_s of
the half-space and no branch cut is near); where that does not converge, or goes more than
half the way to a neighbouring mode's root (it may jump to that mode's pole where the damping
is large), by continuation: the damping raised from 0 in :data:`CONTINUATION_STEPS` steps,
Newton at each. Every pole goes through these stages on its own; one call of the kernel per
iteration serves them all, whatever stage each is at (the kernel's cost is mostly per call).
Its residue is Res G = Z₀₀/(dD/dk (G_hs k)²).

A mode is kept as a pole of the transfer functions where the elastic root exists (above its
cut-off) and its damped pole is found; the others of the stack (leaky modes, a mode just above
its cut-off whose damped pole has left the sheet of decaying waves, the half-space's branch
points) stay in the real-axis remainder (:mod:`clmfit.soil.transfer_rest`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from clmfit.errors import InputError
from clmfit.soil.kernel import _condense, _halfspace_impedance, _layer_stiffness, materials
from clmfit.soil.mode_roots import find_roots
from clmfit.soil.profile import SoilProfile
from clmfit.soil.secular import elastic

#: Most guided modes subtracted as poles (the fundamental first); the rest of the modes, if
#: any, are left to the real-axis remainder.
MAX_POLES = 6
#: Newton's iterations on the complex pole, and its relative tolerance.
NEWTON_STEPS = 40
NEWTON_RTOL = 1e-13
#: Steps of the damping from 0 to its value, and the relative tolerance of those on the way
#: (the next one starts near enough).
CONTINUATION_STEPS = 8
CONTINUATION_RTOL = 1e-4
#: A damped pole farther than this (relative) from its elastic root is not that mode's.
MAX_SHIFT = 0.3
#: Relative step of the central difference of D in k.
DIFF_STEP = 1e-6


def _impedance(profile: SoilProfile, k, omega):
    """Surface impedance entries (Z00, Z01, Z10, Z11) of the damped stack at complex k."""
    mats = materials(profile, omega)
    Z = _halfspace_impedance(k, *mats[-1])
    for (mu, ks2, kp2), layer in zip(mats[-2::-1], profile.layers[-2::-1], strict=True):
        K11, K12 = _layer_stiffness(k, mu, ks2, kp2, layer.thickness_m)
        Z = _condense(K11, K12, Z)
    return Z


def _determinant(profile, k, omega):
    """D = det Z/(G_hs k)² and Z₀₀ at complex k."""
    Z = _impedance(profile, k, omega)
    scale = profile.halfspace.mu_pa * k
    return (Z[0] * Z[3] - Z[1] * Z[2]) / (scale * scale), Z[0]


def _residue_terms(profile, k, omega):
    """Z₀₀ and dD/dk (a central difference) at complex k, in one call of the kernel."""
    h = DIFF_STEP * np.abs(k)
    D, Z00 = _determinant(profile, np.concatenate([k, k + h, k - h]),
                          np.concatenate([omega, omega, omega]))
    n = k.size
    return Z00[:n], (D[n:2 * n] - D[2 * n:]) / (2 * h)


def _stage_materials(profile: SoilProfile, omega) -> list:
    """(G*, k_s², k_p²) of every layer at each stage of the search, arrays of shape
    (stages, n): stage 0 the damping itself (Newton from the elastic root), stage j the
    share j/:data:`CONTINUATION_STEPS` of it (the continuation; its last stage is the
    damping itself again).
    """
    shares = np.concatenate([[1.0], np.linspace(0.0, 1.0, CONTINUATION_STEPS + 1)[1:]])
    stages = [materials(_damped(profile, share), omega) for share in shares]
    return [tuple(np.stack([stage[i][q] for stage in stages]) for q in range(3))
            for i in range(len(profile.layers))]


def _determinant_of(profile, k, mats):
    """D = det Z/(G_hs k)² at complex k with the layers' materials ``mats`` (per node)."""
    Z = _halfspace_impedance(k, *mats[-1])
    for (mu, ks2, kp2), layer in zip(mats[-2::-1], profile.layers[-2::-1], strict=True):
        K11, K12 = _layer_stiffness(k, mu, ks2, kp2, layer.thickness_m)
        Z = _condense(K11, K12, Z)
    scale = profile.halfspace.mu_pa * k
    return (Z[0] * Z[3] - Z[1] * Z[2]) / (scale * scale)


def _followed(profile: SoilProfile, start, w, gaps):
    """The damped poles from the elastic roots ``start`` at the frequencies w (NaN: lost).

    Newton's method from the elastic root with the damping itself (stage 0); where it does not
    converge in :data:`NEWTON_STEPS` or ends farther than half the way to a neighbouring
    mode's root (``gaps``), the continuation: Newton again from the elastic root at each
    share j/:data:`CONTINUATION_STEPS` of the damping in turn (stage j; on the way to
    :data:`CONTINUATION_RTOL`, at the end exactly; a pole not found at a stage is lost).
    Each node goes through its own stages; one call of the kernel per iteration serves every
    node at whatever stage it is (the kernel's cost is mostly per call).

    A node's continuation does not depend on its direct Newton's path: it starts alongside as
    soon as the direct one looks like failing (a step limited, half the way to a neighbouring
    root, or not finite), and is dropped if that succeeds after all, so that the two share
    their calls of the kernel instead of taking them one after the other.
    """
    # every layer's (G*, k_s², k_p²) of every stage and node, flat: stage j of node i at j·n + i
    flat = [tuple(q.ravel() for q in layer) for layer in _stage_materials(profile, w)]
    last, n = CONTINUATION_STEPS, start.size
    # the tracks: node i's direct Newton at i, its continuation at n + i
    k = np.concatenate([start, start]).astype(complex)
    stage = np.repeat([0, 1], n)
    steps = np.zeros(2 * n, dtype=int)
    active = np.concatenate([np.isfinite(start), np.zeros(n, dtype=bool)])
    started = np.zeros(n, dtype=bool)  # the node's continuation (running or done)
    failed = np.zeros(n, dtype=bool)  # the node's direct Newton (its continuation's result)
    node, origin, gap = np.tile(np.arange(n), 2), np.tile(start, 2), np.tile(gaps, 2)
    while active.any():
        idx = np.flatnonzero(active)
        kt, st = k[idx], stage[idx]
        h = DIFF_STEP * np.abs(kt)
        # D at k and k + h, every track with its stage's materials, in one call of the kernel
        at = np.tile(st * n + node[idx], 2)
        both = _determinant_of(profile, np.concatenate([kt, kt + h]),
                               [tuple(q[at] for q in layer) for layer in flat])
        D, up = both[:idx.size], both[idx.size:]
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            # a forward difference: its error (~1e-6) only slows the last step's convergence
            step = D * h / (up - D)
        # a step of more than a tenth of k is not towards this mode's pole: limit it
        big = np.abs(step) > 0.1 * np.abs(kt)
        step[big] *= 0.1 * np.abs(kt[big]) / np.abs(step[big])
        k[idx] = kt - step
        steps[idx] += 1
        rtol = np.where((st == 0) | (st == last), NEWTON_RTOL, CONTINUATION_RTOL)
        converged = np.abs(step) < rtol * np.abs(kt)
        finite = np.isfinite(k[idx])
        far = ~(np.abs(k[idx] - origin[idx]) <= 0.5 * gap[idx])
        over = converged | (steps[idx] >= NEWTON_STEPS) | ~finite
        direct = st == 0
        # a direct Newton that failed, or looks like failing: its node's continuation runs
        doubt = idx[direct & (big | far | ~finite | (over & ~converged))]
        fresh = doubt[~started[doubt]]
        started[fresh], active[fresh + n] = True, True
        e, c, st = idx[over], converged[over], st[over]
        direct = st == 0
        bad = direct & (~c | far[over])
        failed[e[bad]] = True
        active[e[direct & ~bad] + n] = False  # (its continuation not needed)
        on = ~direct & c & (st < last)
        stage[e[on]] += 1
        steps[e[on]] = 0
        k[e[~direct & ~c]] = np.nan
        active[e[~on]] = False
    return np.where(failed, k[n:], k[:n])


def _damped(profile: SoilProfile, share: float) -> SoilProfile:
    """The profile with its damping times ``share``."""
    layers = tuple(dataclasses.replace(x, beta_s=share * x.beta_s, xi=share * x.xi)
                   for x in profile.layers)
    return SoilProfile(layers, profile.damping)


def _gaps(k0):
    """Distance from each root to the nearest other root of its column (inf if none)."""
    if k0.ndim < 2 or k0.shape[0] < 2:
        return np.full(k0.shape, np.inf)
    d = np.abs(k0[:, None, :] - k0[None, :, :])
    d[np.arange(k0.shape[0]), np.arange(k0.shape[0])] = np.inf
    return np.nan_to_num(np.nanmin(np.where(np.isnan(d), np.inf, d), axis=1), nan=np.inf)


def complex_poles(profile: SoilProfile, k0, omega):
    """The damped poles k (Im k < 0) from the elastic roots k0, and A = 2k Res G [m²/N].

    Parameters
    ----------
    profile : SoilProfile
        The damped layered soil.
    k0 : numpy.ndarray
        Real wavenumbers of the elastic profile's modes [1/m] (NaN: no mode); of shape
        (modes, nf), each column a frequency's modes.
    omega : numpy.ndarray
        Circular frequencies [rad/s], broadcast against ``k0``.

    Returns
    -------
    k, A : numpy.ndarray of complex
        The poles [1/m] and their residue factors [m²/N]; NaN where ``k0`` is NaN or where
        the pole is not found: Newton's method (with continuation) does not converge, or ends
        more than :data:`MAX_SHIFT` from k0 or above the real axis (a mode near its cut-off
        whose damped pole has left the sheet of decaying waves: leaky).
    """
    k0, omega = np.broadcast_arrays(np.asarray(k0, dtype=float), np.asarray(omega, dtype=float))
    ok = np.isfinite(k0)
    w, start = omega[ok], k0[ok]
    # where Newton's method from the elastic root does not converge or goes farther than half
    # the way to a neighbouring mode (it may jump to that mode's pole where the damping is
    # large), the pole is followed from the elastic root as the damping grows
    k = _followed(profile, start, w, _gaps(k0)[ok])
    bad = ~np.isfinite(k)
    bad |= (k.imag > 0) | (np.abs(k - start) > MAX_SHIFT * start)
    k[bad] = np.nan
    at = np.where(bad, start, k)
    Z00, slope = _residue_terms(profile, at, w)
    scale = profile.halfspace.mu_pa * at
    with np.errstate(invalid="ignore"):
        residue = Z00 / (slope * scale * scale)
    kk = np.full(k0.shape, np.nan, dtype=complex)
    AA = np.full(k0.shape, np.nan, dtype=complex)
    kk[ok], AA[ok] = k, np.where(bad, np.nan, 2 * at * residue)
    return kk, AA


def guided_poles(profile: SoilProfile, freq_hz, modes: int = MAX_POLES):
    """The poles of the first ``modes`` guided Rayleigh modes at each frequency.

    Parameters
    ----------
    profile : SoilProfile
        A layered soil with damping.
    freq_hz : numpy.ndarray, shape (nf,)
        Frequencies [Hz].
    modes : int
        Most modes.

    Returns
    -------
    k, A : numpy.ndarray of complex, shape (m, nf)
        Poles [1/m] and residue factors [m²/N] (:func:`complex_poles`); a mode below its
        cut-off (or whose pole is not found) has A = 0 and k equal to the fundamental's (a
        term that vanishes). Rows empty at every frequency are dropped (m ≤ ``modes``).

    Raises
    ------
    InputError
        The fundamental mode is not found at a frequency (naming it): the profile has no
        trapped Rayleigh wave there (every mode leaks into the half-space), or its damped
        pole is not found.
    """
    f = np.asarray(freq_hz, dtype=float)
    omega = 2 * np.pi * f
    c = find_roots(elastic(profile), omega, modes, every_dip=True)
    missing = np.isnan(c[0])
    if missing.any():
        raise InputError(f"profile: no trapped Rayleigh mode at {f[missing][0]:g} Hz (the "
                         "fundamental mode is faster than the half-space's shear speed, "
                         f"{profile.halfspace.cs_ms:.4g} m/s, and leaks into it); the transfer "
                         "functions need the guided modes' poles at every frequency: a "
                         "narrower band (freq_hz), or a profile with a stiffer half-space",
                         field="profile")
    c = c[np.isfinite(c).any(axis=1)]
    k, A = complex_poles(profile, omega[None, :] / c, omega[None, :])
    if np.isnan(k[0]).any():
        raise InputError(f"profile: the damped pole of the fundamental Rayleigh mode at "
                         f"{f[np.isnan(k[0])][0]:g} Hz was not found (Newton's method from the "
                         "elastic mode does not converge); the transfer functions of this "
                         "profile cannot be computed there", field="profile")
    for m in range(1, k.shape[0]):  # a higher mode that converged onto a lower one's pole
        same = (np.abs(k[:m] - k[m]) < 1e-6 * np.abs(k[m])).any(axis=0)
        k[m, same] = np.nan
    absent = np.isnan(k)
    A[absent] = 0.0
    k[absent] = np.broadcast_to(k[0], k.shape)[absent]
    keep = ~absent.all(axis=1)
    return k[keep], A[keep]

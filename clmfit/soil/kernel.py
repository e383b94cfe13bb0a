"""The wavenumber-domain kernel: vertical surface compliance of a layered viscoelastic half-space.

For a vertical traction p e^{i(ωt − k·x)} on the surface (horizontal wavenumber k = |k|), the
vertical surface displacement is G(k, ω) p. The same G serves the 3D (axisymmetric) problem and
plane strain. Time dependence e^{iωt}; the vertical wavenumbers ν = √(k² − k_{p,s}²) take the
branch Re ν ≥ 0 (waves decaying with depth), so with damping the Rayleigh pole and the branch
points lie just below the positive real k axis.

- Homogeneous half-space: the closed form G = −k_s² ν_p / (G* F(k)), with the Rayleigh function
  F = (2k² − k_s²)² − 4k² ν_p ν_s (rationalised at large k, where its two terms nearly cancel).
- Layers over a half-space: the direct stiffness method of Kausel & Roësset [1]_. Each layer's
  4×4 stiffness is built from down- and up-going P and SV waves, each referred to the face it
  leaves, so only the decaying exponentials e^{−νh} ≤ 1 appear: thick layers and large k are as
  stable as thin ones. The stack is condensed onto the surface from the bottom up with 2×2
  blocks (Schur complements), vectorised over every (k, ω) pair.

Static limit: G → 2(1 − ν²)/(E k) = (1 − ν)/(G k) of the top layer, also the large-k asymptote
at any frequency (see :func:`asymptote`).

References
----------
.. [1] E. Kausel and J. M. Roësset, "Stiffness matrices for layered soils", Bulletin of the
   Seismological Society of America, vol. 71, no. 6, pp. 1743-1761, 1981.
"""

from __future__ import annotations

import numpy as np

from clmfit.soil.heap import retain_freed_memory
from clmfit.soil.profile import SoilProfile


def surface_compliance(profile: SoilProfile, k, omega) -> np.ndarray:
    """Vertical surface displacement per unit vertical surface traction, G(k, ω) [m³/N].

    Parameters
    ----------
    profile : SoilProfile
        The soil (validated).
    k : array_like
        Horizontal wavenumbers [1/m], real and ≥ 0 (k = 0 allowed for ω > 0).
    omega : array_like
        Circular frequencies [rad/s] > 0, broadcast against ``k``.

    Returns
    -------
    numpy.ndarray of complex
        G(k, ω) [m/Pa per 1/m², i.e. m³/N], the shape of ``k`` and ``omega`` broadcast.
    """
    k, omega = np.broadcast_arrays(np.asarray(k, dtype=float), np.asarray(omega, dtype=float))
    if profile.is_homogeneous:
        return _homogeneous(k, *materials(profile, omega)[0])
    Z00, Z01, Z10, Z11 = _stack_impedance(profile, k, omega)
    return Z00 / (Z00 * Z11 - Z01 * Z10)


def surface_impedance(profile: SoilProfile, k, omega) -> np.ndarray:
    """The 2×2 surface impedance Z(k, ω) of the stack: tractions (τ_xz, σ_zz) = Z (u_x, u_z).

    Tractions are the loads applied on the surface, (u_x, u_z) the displacement amplitudes of
    e^{i(ωt − kx)}, z downwards [Pa/m]. Reciprocity makes Z₀₁ = −Z₁₀ (the coupling terms are
    odd in k), and G = (Z⁻¹)₁₁ is :func:`surface_compliance`.

    Parameters
    ----------
    profile : SoilProfile
        The soil.
    k, omega : array_like
        Wavenumbers [1/m] and circular frequencies [rad/s], broadcast together.

    Returns
    -------
    numpy.ndarray of complex, shape (..., 2, 2)
    """
    k, omega = np.broadcast_arrays(np.asarray(k, dtype=float), np.asarray(omega, dtype=float))
    Z = _stack_impedance(profile, k, omega)
    return np.stack([np.stack(Z[:2], -1), np.stack(Z[2:], -1)], -2)


#: One-way decay, Σ Re ν h from the surface, beyond which the rest of the stack is invisible:
#: its effect on the surface impedance is of order e^{−2·20} ≈ 4e-18 times the contrast of the
#: interfaces, below round-off (against the whole stack, at most 4e-15 relative measured on
#: five layers and on a soft-stiff-soft stack with 200-fold moduli jumps).
OPAQUE = 20.0


#: Nodes condensed at once: the fifty or so temporaries of a layer then stay in the cache
#: (twice as fast per node as 30 000 at once; Python's overhead per operation is still small).
KERNEL_BLOCK = 4096


def _stack_impedance(profile, k, omega):
    """Surface impedance entries (Z00, Z01, Z10, Z11), condensed from the bottom up, in blocks
    of :data:`KERNEL_BLOCK` nodes.
    """
    retain_freed_memory()  # the blocks' temporaries reuse the heap (clmfit.soil.heap)
    kf, wf = np.ravel(k), np.ravel(omega)
    Z = np.empty((4, kf.size), dtype=complex)
    for start in range(0, kf.size, KERNEL_BLOCK):
        sl = slice(start, start + KERNEL_BLOCK)
        Z[:, sl] = _stack_block(profile, kf[sl], wf[sl])
    return tuple(z.reshape(np.shape(omega)) for z in Z)


def _stack_block(profile, k, omega):
    """:func:`_stack_impedance` of 1-D arrays k, omega, shape (4, len(k)).

    Where the layers above a depth already hide everything below it (decay beyond
    :data:`OPAQUE`, at large k), the layer reaching that depth is taken as the half-space and
    the stack below it is not computed. The nodes are sorted by how many layers they need, so
    each layer works on a leading slice of them.
    """
    # The nodes share a few frequencies (those of a quadrature chunk): the materials, element by
    # element the same, are computed once per frequency and gathered.
    w_unique, inv = _frequencies(omega)
    mats = materials(profile, w_unique)
    n = len(mats) - 1
    # Index of the layer that acts as the half-space at each node (n: the real one).
    bottom = np.full(k.shape, n)
    decay = np.zeros(k.shape)
    k2 = k * k
    for i, ((_, ks2, _), layer) in enumerate(zip(mats[:-1], profile.layers[:-1], strict=True)):
        # Re ν ≥ √(k² − Re k_s²) ≥ Re ν_s for both waves.
        decay += np.sqrt(np.maximum(k2 - ks2.real[inv], 0.0)) * layer.thickness_m
        bottom = np.where((bottom == n) & (decay > OPAQUE), i, bottom)
    # (the stable sort of the layers needed, deepest first, without sorting)
    order = np.concatenate([np.flatnonzero(bottom == i) for i in range(n, -1, -1)])
    counts = np.bincount(bottom, minlength=n + 1)
    below = np.concatenate([np.cumsum(counts[::-1])[::-1][1:], [0]])  # nodes with bottom > i
    Z = np.empty((4, k.size), dtype=complex)
    inv = inv[order]
    for i in range(n, -1, -1):
        deep, start = below[i], below[i] + counts[i]
        ks = k[order[:start]]
        mu, ks2, kp2 = (m[inv[:start]] for m in mats[i])
        if deep:
            K11, K12 = _layer_stiffness(ks[:deep], mu[:deep], ks2[:deep], kp2[:deep],
                                        profile.layers[i].thickness_m)
            Z[:, :deep] = _condense(K11, K12, tuple(Z[:, :deep]))
        if start > deep:
            sl = slice(deep, start)
            Z[:, sl] = _halfspace_impedance(ks[sl], mu[sl], ks2[sl], kp2[sl])
    out = np.empty_like(Z)
    out[:, order] = Z
    return out


def _frequencies(omega):
    """The frequencies of the nodes ``omega`` and each node's index among them: each run of
    equal consecutive values once (the nodes of a row of frequencies), or, where runs are
    many, the distinct values (:func:`numpy.unique`, a sort).
    """
    starts = np.flatnonzero(omega[1:] != omega[:-1]) + 1
    if omega.size == 0 or 8 * starts.size > omega.size:
        return np.unique(omega, return_inverse=True)
    lengths = np.diff(np.concatenate([[0], starts, [omega.size]]))
    return omega[np.concatenate([[0], starts])], np.repeat(np.arange(lengths.size), lengths)


def _condense(K11, K12, Z):
    """Surface impedance K11 − K12 (K22 + Z)⁻¹ K21 of a layer on a stack of impedance Z.

    Uses the layer's symmetry K22 = J K11 J, K21 = J K12 J (J = diag(1, −1), the reflection
    z → h − z) and the structure of its blocks: K12 is symmetric, K11, K22 and every surface
    impedance have opposite off-diagonal terms (reciprocity), so three entries of each are
    computed.
    """
    a11, b11, _, d11 = K11
    p, q, _, s = K12
    # M = K22 + Z = [[a, b], [−b, d]], M⁻¹ = [[d, −b], [b, a]] / (ad + b²).
    a, b, d = a11 + Z[0], Z[1] - b11, d11 + Z[3]
    r = 1.0 / (a * d + b * b)
    al, be, de = d * r, -b * r, a * r
    # T = K12 M⁻¹, then T K21 with K21 = [[p, −q], [−q, s]].
    t00, t01 = p * al - q * be, p * be + q * de
    t10, t11 = q * al - s * be, q * be + s * de
    r01 = t01 * s - t00 * q
    return (a11 - (t00 * p - t01 * q), b11 - r01, r01 - b11, d11 - (t11 * s - t10 * q))


def second_asymptote(ks2, kp2):
    """c₂k_s² of the large-k expansion G = (c/k)(1 + c₂k_s²/k² + O(k⁻⁴)) [1/m²].

    From expanding ν_p, ν_s and the rationalised Rayleigh function in 1/k²:
    c₂k_s² = (3k_p⁴ − 4k_p²k_s² + 3k_s⁴) / (4(k_s² − k_p²)) (0.736 k_s² for ν = 0.3).

    Parameters
    ----------
    ks2, kp2 : array_like
        k_s² and k_p² of the top layer [1/m²].

    Returns
    -------
    numpy.ndarray
        c₂k_s² [1/m²], shaped like ``ks2``.
    """
    s, p = ks2, kp2
    return (1.5 * p * p - 2.0 * p * s + 1.5 * s * s) / (2.0 * (s - p))


def asymptote(profile: SoilProfile, omega) -> np.ndarray:
    """c(ω) with G(k, ω) → c/k for k → ∞ (and for ω → 0): c = (1 − ν)/G* of the top layer [m²/N].

    Parameters
    ----------
    profile : SoilProfile
        The soil.
    omega : array_like
        Circular frequencies [rad/s].

    Returns
    -------
    numpy.ndarray of complex, shape (nf,)
        c [m²/N].
    """
    top = profile.layers[0]
    factor = profile.loss_factors(omega)[0]
    return (1.0 - top.nu) / (top.mu_pa * factor)


def materials(profile: SoilProfile, omega) -> list:
    """(G*, k_s², k_p²) of every layer, top down, at every ω [Pa, 1/m², 1/m²].

    Parameters
    ----------
    profile : SoilProfile
        The soil.
    omega : numpy.ndarray
        Circular frequencies [rad/s], any shape; the results have that shape.

    Returns
    -------
    list of tuple of numpy.ndarray
        One (G* [Pa], k_s² [1/m²], k_p² [1/m²]) per layer.
    """
    omega = np.asarray(omega, dtype=float)
    factors = profile.loss_factors(omega.ravel())
    out = []
    for layer, fac in zip(profile.layers, factors, strict=True):
        mu = layer.mu_pa * fac.reshape(omega.shape)
        ks2 = layer.rho_kgm3 * omega**2 / mu
        kp2 = ks2 * (1.0 - 2.0 * layer.nu) / (2.0 * (1.0 - layer.nu))
        out.append((mu, ks2, kp2))
    return out


def _nu(k2, kw2):
    """Vertical wavenumber √(k² − k_w²) on the branch Re ≥ 0."""
    return _principal_sqrt(np.subtract(k2, kw2, dtype=complex))


# numpy's complex square root and expm1 are scalar loops, several times slower than the real
# operations (vectorised) they are written in below; they were half a layered solve's time.


def _principal_sqrt(z):
    """√z, Re ≥ 0 (numpy's branch, the sign of Im z kept for Re z < 0): with
    t = √((|Re z| + |z|)/2), no cancellation, √z = t + i Im z/(2t) for Re z ≥ 0 and
    |Im z|/(2t) + i sign(Im z) t otherwise (0 at z = 0).
    """
    a, b = z.real, z.imag
    t = np.sqrt(0.5 * (np.abs(a) + np.abs(z)))
    with np.errstate(invalid="ignore", divide="ignore"):
        half = np.where(t > 0.0, 0.5 * b / t, 0.0)
    out = np.empty_like(z)
    right = a >= 0.0
    out.real = np.where(right, t, np.abs(half))
    out.imag = np.where(right, half, np.copysign(t, b))
    return out


def _expm1(z):
    """e^z − 1 of complex z without cancellation near 0: with s, c = sin, cos of Im z/2,
    Re = expm1(Re z)(1 − 2s²) − 2s², Im = e^{Re z} 2sc (numpy's formula, two sines fewer).
    """
    a, b = z.real, z.imag
    s, c = np.sin(0.5 * b), np.cos(0.5 * b)
    em, s2 = np.expm1(a), 2.0 * s * s
    out = np.empty_like(z)
    out.real = em * (1.0 - s2) - s2
    out.imag = (em + 1.0) * (2.0 * s * c)
    return out


def _homogeneous(k, mu, ks2, kp2):
    k2 = k * k
    nup, nus = _nu(k2, kp2), _nu(k2, ks2)
    g = 2.0 * k2 - ks2
    direct = g * g - 4.0 * k2 * nup * nus
    # Far beyond k_s the two terms of F nearly cancel: use F = N / (g² + 4k²ν_pν_s), N expanded.
    s, p = ks2, kp2
    num = 16.0 * (p - s) * k2**3 + 8.0 * s * (3.0 * s - 2.0 * p) * k2**2 - 8.0 * s**3 * k2 + s**4
    with np.errstate(invalid="ignore", divide="ignore"):
        rational = num / (g * g + 4.0 * k2 * nup * nus)
    F = np.where(k2 > 4.0 * np.abs(ks2), rational, direct)
    return -ks2 * nup / (mu * F)


# 2×2 matrices are tuples (a00, a01, a10, a11) of arrays: explicit formulas beat batched
# LAPACK calls on millions of tiny systems.


def _wave_terms(k, mu, ks2, kp2):
    """ν_p, ν_s, k², 1/det M_d and the traction-per-displacement matrix Y_d = S_d M_d⁻¹ of the
    down-going P and SV waves (tractions (τ_xz, σ_zz) per displacements (u_x, u_z) at the face
    the waves leave).

    M_d = [[−ik, ν_s], [−ν_p, −ik]] holds the displacements of unit P and SV waves (columns),
    S_d = [[2ikG*ν_p, −g], [g, 2ikG*ν_s]] their tractions, g = G*(2k² − k_s²), x dependence
    e^{−ikx}; the up-going waves are M_u = J M_d J, S_u = −J S_d J (J = diag(1, −1)).
    Y_d = [[G*k_s²ν_p, c], [−c, G*k_s²ν_s]] / det M_d, c = ik(g − 2G*ν_pν_s).
    """
    k2 = k * k
    nup, nus = _nu(k2, kp2), _nu(k2, ks2)
    pq = nup * nus
    # det M_d = ν_pν_s − k² loses (k_s/k)² of its digits at large k: rationalised there.
    with np.errstate(invalid="ignore", divide="ignore"):
        rational = (kp2 * ks2 - k2 * (kp2 + ks2)) / (pq + k2)
    det = np.where(k2 > 4.0 * np.abs(ks2), rational, pq - k2)
    r = 1.0 / det
    muks2r = mu * ks2 * r
    c = -1j * k * mu * (2.0 + ks2 * r)  # ik(g − 2G*ν_pν_s)/det, g − 2G*ν_pν_s = −G*(2 det + k_s²)
    return nup, nus, k2, r, (muks2r * nup, c, -c, muks2r * nus)


def _halfspace_impedance(k, mu, ks2, kp2):
    """2×2 force/displacement relation of the half-space's surface, f = Z u = −Y_d u."""
    *_, Yd = _wave_terms(k, mu, ks2, kp2)
    return tuple(-y for y in Yd)


def _layer_stiffness(k, mu, ks2, kp2, h):
    """Blocks (K11, K12) of a layer's stiffness: face forces from face displacements.

    The waves going down are referred to the top face, those going up to the bottom face, so
    only e^{−νh} (|·| ≤ 1) appears. The other blocks follow by symmetry: K22 = J K11 J,
    K21 = J K12 J (J = diag(1, −1)).

    With Q = M_d E M_d⁻¹ (E = diag(e^{−ν_p h}, e^{−ν_s h}); the up-going waves seen at the top
    face are P = J Q J) and the wave amplitudes [[I, P], [Q, I]]⁻¹ (u_top, u_bot), whose blocks
    are A22 = (I − Q P)⁻¹, A11 = J A22 J, A12 = −A11 P, A21 = −A22 Q:
    K11 = −Y_d A11 − R Q and K12 = Y_d J (A22 Q) J + R, R = (J Y_d Q J) A22. K11 has opposite
    off-diagonal terms and K12 is symmetric, so three entries of each are computed (the
    products below are those formulas written out).
    """
    nup, nus, k2, r, (y0, c, _, y1) = _wave_terms(k, mu, ks2, kp2)
    # e^{−ν_p h} − e^{−ν_s h} without cancellation when ν_p ≈ ν_s (large k):
    # ν_p − ν_s = (k_s² − k_p²)/(ν_s + ν_p), and e^{−ν_s h} = e^{−ν_p h} e^{(ν_p − ν_s)h}.
    ep = np.exp(-nup * h)
    em1 = _expm1((ks2 - kp2) / (nus + nup) * h)
    es = ep + ep * em1
    dr = -ep * em1 * r
    k2dr = k2 * dr
    ikdr = 1j * k * dr
    q00, q01, q10, q11 = es - k2dr, ikdr * nus, ikdr * nup, ep + k2dr
    # A22 = (I − Q J Q J)⁻¹.
    e = q01 * q10
    m0, m1, dq = 1.0 - q00 * q00 + e, 1.0 - q11 * q11 + e, q11 - q00
    rm = 1.0 / (m0 * m1 + e * dq * dq)
    a00, a01, a10, a11 = m1 * rm, q01 * dq * rm, -q10 * dq * rm, m0 * rm
    # J Y_d Q J, Y_d = [[y0, c], [−c, y1]].
    t00, t01 = y0 * q00 + c * q10, -(y0 * q01 + c * q11)
    t10, t11 = c * q00 - y1 * q10, y1 * q11 - c * q01
    r00, r01 = t00 * a00 + t01 * a10, t00 * a01 + t01 * a11
    r10, r11 = t10 * a00 + t11 * a10, t10 * a01 + t11 * a11
    # K11 = −(Y_d J A22 J + R Q); J A22 J = [[a00, −a01], [−a10, a11]].
    k00 = -(y0 * a00 - c * a10 + r00 * q00 + r01 * q10)
    k01 = -(c * a11 - y0 * a01 + r00 * q01 + r01 * q11)
    k11 = -(c * a01 + y1 * a11 + r10 * q01 + r11 * q11)
    # K12 = Y_d J (A22 Q) J + R.
    s00, s01 = a00 * q00 + a01 * q10, a00 * q01 + a01 * q11
    s10, s11 = a10 * q00 + a11 * q10, a10 * q01 + a11 * q11
    p00 = y0 * s00 - c * s10 + r00
    p01 = c * s11 - y0 * s01 + r01
    p11 = c * s01 + y1 * s11 + r11
    return (k00, k01, -k01, k11), (p00, p01, p01, p11)

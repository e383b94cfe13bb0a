"""The Timoshenko rail: exact span dynamic stiffness and the shear-deformable beam element.

A Timoshenko beam [1]_ adds shear deformation and rotary inertia to Euler–Bernoulli bending:
with the cross-section rotation ψ, the bending moment M = EI ψ′ and the shear force
V = κGA (w′ − ψ), free harmonic motion (e^{iωt}) obeys

    w′ = ψ + V/(κGA),   ψ′ = M/EI,   M′ = −V − ρI ω² ψ,   V′ = −ρA ω² w.

For a UIC60 rail (κ ≈ 0.4 in vertical bending) shear lowers the pinned–pinned frequency of a
0.6 m bay from the Euler–Bernoulli 1424 Hz to about 1070 Hz, where measured tracks have it.

- :func:`span_stiffness` is the exact dynamic stiffness of a span (the transfer matrix of that
  system, a matrix exponential in dimensionless variables), the rail of the Floquet receptance.
- :func:`element_matrices` is the finite element of the time-domain track: the interdependent
  interpolation element [2]_ (exact static stiffness for any shear parameter Φ, consistent
  translational and rotary mass); its displacement interpolation is
  :func:`clmfit.run.fe.hermite` with the element's Φ. Φ = 0 gives the Euler–Bernoulli
  element's stiffness and translational mass, and Hermite cubics.

References
----------
.. [1] S. P. Timoshenko, "On the correction for shear of the differential equation for
   transverse vibrations of prismatic bars", Philosophical Magazine, vol. 41, pp. 744-746, 1921.
.. [2] Z. Friedman and J. B. Kosmatka, "An improved two-node Timoshenko beam finite element",
   Computers & Structures, vol. 47, no. 3, pp. 473-481, 1993.
"""

from __future__ import annotations

import numpy as np


def shear_parameter(EI: float, shear_stiffness: float, length: float) -> float:
    """Φ = 12 EI / (κGA L²) of a beam of length ``length`` [m] [-] (0: no shear deformation).

    Parameters
    ----------
    EI : float
        Bending stiffness [N m²].
    shear_stiffness : float
        κGA [N].
    length : float
        Length of the beam [m].

    Returns
    -------
    float
        Φ [-].
    """
    return 12.0 * EI / (shear_stiffness * length**2)


def span_transfer(EI: float, mass_per_length: float, rotary_inertia: float,
                  shear_stiffness: float, omega, length: float) -> np.ndarray:
    """Transfer matrix of a free span: state (w, ψ, M, V) at x = 0 → at x = ``length``.

    Parameters
    ----------
    EI : float
        Bending stiffness [N m²].
    mass_per_length : float
        ρA [kg/m].
    rotary_inertia : float
        ρI [kg m].
    shear_stiffness : float
        κGA [N].
    omega : array_like, shape (nf,)
        Circular frequency [rad/s].
    length : float
        Span length [m].

    Returns
    -------
    numpy.ndarray, shape (nf, 4, 4)
    """
    from scipy.linalg import expm

    w = np.atleast_1d(np.asarray(omega, dtype=float))
    L = float(length)
    # dimensionless state (w, ψL, M L²/EI, V L³/EI) along ξ = x/L: entries of order one
    s = EI / (shear_stiffness * L**2)
    a = np.zeros((w.size, 4, 4))
    a[:, 0, 1] = 1.0
    a[:, 0, 3] = s
    a[:, 1, 2] = 1.0
    a[:, 2, 1] = -rotary_inertia * w**2 * L**2 / EI
    a[:, 2, 3] = -1.0
    a[:, 3, 0] = -mass_per_length * w**2 * L**4 / EI
    scale = np.array([1.0, L, L**2 / EI, L**3 / EI])
    return expm(a) * scale[None, None, :] / scale[None, :, None]


def span_stiffness(EI: float, mass_per_length: float, rotary_inertia: float,
                   shear_stiffness: float, omega, length: float) -> np.ndarray:
    """Exact dynamic stiffness of a Timoshenko span between two nodes.

    Degrees of freedom (w₁, ψ₁, w₂, ψ₂) at x = 0 and x = ``length``; the generalised nodal forces
    are (−V(0), −M(0), V(l), M(l)), the forces and moments the nodes apply to the span: the
    convention of :func:`clmfit.track.beam.span_stiffness`, which this tends to as κGA → ∞ and
    ρI → 0.

    Parameters
    ----------
    EI : float
        Bending stiffness [N m²].
    mass_per_length : float
        ρA [kg/m].
    rotary_inertia : float
        ρI [kg m].
    shear_stiffness : float
        κGA [N].
    omega : array_like, shape (nf,)
        Angular frequencies [rad/s].
    length : float
        Length of the span [m].

    Returns
    -------
    numpy.ndarray, shape (nf, 4, 4)
        Symmetric dynamic stiffness [N/m, N, N m].
    """
    T = span_transfer(EI, mass_per_length, rotary_inertia, shear_stiffness, omega, length)
    T11, T12, T21, T22 = T[:, :2, :2], T[:, :2, 2:], T[:, 2:, :2], T[:, 2:, 2:]
    # (M, V)(0) = T12⁻¹ [(w, ψ)(l) − T11 (w, ψ)(0)]
    inv12 = np.linalg.inv(T12)
    A0, B0 = -inv12 @ T11, inv12
    Al, Bl = T21 + T22 @ A0, T22 @ B0
    K = np.empty((T.shape[0], 4, 4), dtype=complex)
    K[:, 0, :2], K[:, 0, 2:] = -A0[:, 1], -B0[:, 1]
    K[:, 1, :2], K[:, 1, 2:] = -A0[:, 0], -B0[:, 0]
    K[:, 2, :2], K[:, 2, 2:] = Al[:, 1], Bl[:, 1]
    K[:, 3, :2], K[:, 3, 2:] = Al[:, 0], Bl[:, 0]
    return K


def element_matrices(EI: float, mass_per_length: float, rotary_inertia: float, phi: float,
                     le: float) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and consistent mass of the interdependent-interpolation Timoshenko element.

    Parameters
    ----------
    EI, mass_per_length, rotary_inertia : float
        [N m²], ρA [kg/m], ρI [kg m].
    phi : float
        Shear parameter Φ = 12 EI/(κGA le²) of the element [-].
    le : float
        Element length [m].

    Returns
    -------
    (k, m) : two (4, 4) arrays
        Degrees of freedom (w₁, ψ₁, w₂, ψ₂).
    """
    p, L = phi, le
    k = EI / ((1 + p) * L**3) * np.array([
        [12, 6 * L, -12, 6 * L],
        [6 * L, (4 + p) * L**2, -6 * L, (2 - p) * L**2],
        [-12, -6 * L, 12, -6 * L],
        [6 * L, (2 - p) * L**2, -6 * L, (4 + p) * L**2],
    ])
    a = 70 * p**2 + 147 * p + 78
    b = (35 * p**2 + 77 * p + 44) * L / 4
    c = 35 * p**2 + 63 * p + 27
    d = (35 * p**2 + 63 * p + 26) * L / 4
    e = (7 * p**2 + 14 * p + 8) * L**2 / 4
    g = (7 * p**2 + 14 * p + 6) * L**2 / 4
    m_t = mass_per_length * L / (210 * (1 + p) ** 2) * np.array([
        [a, b, c, -d], [b, e, d, -g], [c, d, a, -b], [-d, -g, -b, e]])
    q = (3 - 15 * p) * L
    r = (10 * p**2 + 5 * p + 4) * L**2
    t = (5 * p**2 - 5 * p - 1) * L**2
    m_r = rotary_inertia / (30 * (1 + p) ** 2 * L) * np.array([
        [36, q, -36, q], [q, r, -q, t], [-36, -q, 36, -q], [q, t, -q, r]])
    return k, m_t + m_r


def rail_span_stiffness(track, omega, length: float) -> np.ndarray:
    """Exact dynamic stiffness of a rail span of ``track`` (its ``rail_model``), shape
    (nf, 4, 4) [N/m, N, N m]: :func:`span_stiffness` or the Euler–Bernoulli
    :func:`clmfit.track.beam.span_stiffness`.

    Parameters
    ----------
    track : TrackParameters
        The track (SI).
    omega : array_like, shape (nf,)
        Angular frequencies [rad/s].
    length : float
        Length of the span [m].

    Returns
    -------
    numpy.ndarray of complex, shape (nf, 4, 4)
        The stiffness [N/m, N, N m].
    """
    if track.rail_model == "timoshenko":
        return span_stiffness(track.EI, track.mass_per_length, track.rotary_inertia,
                              track.shear_stiffness, omega, length)
    from clmfit.track.beam import span_stiffness as euler_bernoulli

    return euler_bernoulli(track.EI, track.mass_per_length, omega, length)

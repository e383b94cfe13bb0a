"""Wheel unevenness, a wheel flat and a dipped rail joint, added to the rail's profile.

What the contact sees under wheel a at position x is r(x) + w_a(x): the rail-top height r
(positive up) and the wheel's radial surface height w_a (positive outward, so that both push
wheel and rail together). The planar model carries one rail and the mean of the two wheels of
an axle; the features are taken on both wheels (a flat) or both rails (a joint) at once:

- **Wheel unevenness** (out-of-roundness), periodic with the circumference C = 2πR:
  w(x) = Σ_n A_n cos(2πn x/C + φ_n), A_n = √(2 S(Ω_n) 2π/C), Ω_n = 2πn/C, the harmonics n
  whose wavelengths C/n lie in the run's band, from a track spectrum S (``iso3095`` by
  default), optionally scaled to a stated RMS. The two wheels of an axle are drawn
  independently (an assumption, their coherence 0): the mean has half their power; each axle
  has its own phases (``numpy.random.default_rng((seed, axle))``).
- **A wheel flat** of depth d and length L, in the rounded "1 − cos" form of Newton & Clark
  (1979, J. Mech. Eng. Sci. 21(4)), as used after them (e.g. Uzzal et al. 2013; read here in
  secondary sources only): w(s) = −(d/2)(1 − cos(2πs/L)) for 0 ≤ s ≤ L, s = (x − x_1) mod C,
  zero elsewhere; x_1 is where the flat first meets the rail. A locked wheelset slides on both
  rails, so both wheels carry the flat and the mean sees all of it.
- **A dipped joint** of depth d and dip angle α (each side's slope): the rail-top height
  r(x) = −d (1 − |x − x_j|/ℓ) for |x − x_j| < ℓ = d/α, the V of Jenkins et al. (1974, Railway
  Engineering Journal 3(1)); its total change of slope 2α at the bottom drives the P2 force
  P2 = P0 + 2αv √(M_u/(M_u + M_t)) √(K_t M_u) (undamped), the check of the tests. Both rails'
  joints are taken opposite each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from clmfit.errors import InputError
from clmfit.run.irregularity import sum_of_cosines


def flat_profile(x, depth_m: float, length_m: float, circumference_m: float,
                 first_m: float) -> np.ndarray:
    """The wheel-flat height w(x) [m] (negative: material missing), periodic in C.

    Parameters
    ----------
    x : array_like
        Wheel positions along the rail [m].
    depth_m, length_m : float
        The flat's depth d and length L [m].
    circumference_m : float
        The wheel's circumference C [m].
    first_m : float
        Where the flat first meets the rail [m].

    Returns
    -------
    numpy.ndarray
        −(d/2)(1 − cos(2πs/L)) over each flat, 0 elsewhere (none before ``first_m``).
    """
    x = np.asarray(x, dtype=float)
    s = np.mod(x - first_m, circumference_m)
    on = (s <= length_m) & (x >= first_m)
    return np.where(on, -0.5 * depth_m * (1 - np.cos(2 * np.pi * s / length_m)), 0.0)


def joint_profile(x, depth_m: float, angle_rad: float, x_joint_m: float) -> np.ndarray:
    """The dipped joint's rail-top height r(x) [m]: a V of depth d and slopes ±α.

    Parameters
    ----------
    x : array_like
        Positions [m].
    depth_m : float
        Depth d [m].
    angle_rad : float
        Dip angle α of each side [rad].
    x_joint_m : float
        The joint's position [m].

    Returns
    -------
    numpy.ndarray
        −d (1 − |x − x_j|/ℓ) within ℓ = d/α of the joint, 0 elsewhere.
    """
    half = depth_m / angle_rad
    u = np.abs(np.asarray(x, dtype=float) - x_joint_m) / half
    return np.where(u < 1, -depth_m * (1 - u), 0.0)


@dataclass(frozen=True)
class Excitation:
    """The rail's profile and the wheels' features: what a run's contact follows.

    Called with positions it gives the rail (with its joint); :meth:`wheel_height` adds each
    axle's wheel. It carries the ``source``, ``seed`` and ``stated`` of a rail profile, so a
    run reports it as it reports one.

    Attributes
    ----------
    rail : callable or None
        The rail-top profile r(x) [m] (an Irregularity), None for a smooth rail.
    joint : tuple or None
        (depth [m], angle [rad], position [m]) of a dipped joint.
    flat : tuple or None
        (depth [m], length [m], axle index, first contact [m]) of a wheel flat.
    unevenness : tuple
        Per axle, (amplitudes [m], wavenumbers [rad/m], phases [rad]) of the wheel's harmonics.
    circumference_m : float
        The wheels' circumference [m].
    stated : dict
        What the run states about it.
    """

    rail: object
    joint: tuple | None
    flat: tuple | None
    unevenness: tuple
    circumference_m: float
    stated: dict

    @property
    def source(self) -> str:
        """The rail profile's source, with the wheel and joint features named."""
        base = getattr(self.rail, "source", "smooth rail")
        extra = [k for k in ("wheel_unevenness", "wheel_flat", "dipped_joint") if k in
                 self.stated]
        return base + "".join(f" + {k.replace('_', ' ')}" for k in extra)

    @property
    def seed(self):
        """The seed of the drawn parts."""
        return self.stated.get("seed", getattr(self.rail, "seed", None))

    def __call__(self, x) -> np.ndarray:
        """The rail-top height at positions ``x`` [m] (profile and joint)."""
        x = np.asarray(x, dtype=float)
        r = np.zeros_like(x) if self.rail is None else np.asarray(self.rail(x), dtype=float)
        if self.joint is not None:
            r = r + joint_profile(x, *self.joint)
        return r

    def wheel_height(self, axle: int, x) -> np.ndarray:
        """The wheel surface of ``axle`` (0 the lead) where it touches the rail at ``x`` [m].

        Parameters
        ----------
        axle : int
            The axle's index.
        x : array_like
            Its positions [m].

        Returns
        -------
        numpy.ndarray
            w_a(x) [m], positive outward.
        """
        x = np.asarray(x, dtype=float)
        w = np.zeros_like(x)
        if self.unevenness:
            amp, omega, phase = self.unevenness[min(axle, len(self.unevenness) - 1)]
            w = w + sum_of_cosines(np.atleast_1d(x), amp, omega, phase).reshape(x.shape)
        if self.flat is not None and self.flat[2] == axle:
            w = w + flat_profile(x, self.flat[0], self.flat[1], self.circumference_m,
                                 self.flat[3])
        return w


def wheel_harmonics(spectrum, circumference_m: float, band_m, n_axles: int, seed: int,
                    rms_m: float | None = None) -> tuple:
    """Each axle's wheel harmonics from a spectrum: amplitudes, wavenumbers, phases.

    Parameters
    ----------
    spectrum : clmfit.run.track_spectra.TrackSpectrum
        The per-wheel spectrum S(Ω) [m²/(rad/m)].
    circumference_m : float
        C [m]; the harmonics are Ω_n = 2πn/C.
    band_m : (float, float)
        Shortest and longest wavelength [m] (the longest at most C).
    n_axles : int
        Axles.
    seed : int
        Seed; axle a draws from ``numpy.random.default_rng((seed, a))``.
    rms_m : float or None
        Scale each wheel to this RMS [m] (None: the spectrum's own level).

    Returns
    -------
    tuple of (numpy.ndarray, numpy.ndarray, numpy.ndarray)
        Per axle, the amplitudes of the mean of its two wheels [m] (each wheel's divided by √2:
        two independent wheels), the wavenumbers [rad/m] and the phases [rad].

    Raises
    ------
    InputError
        No harmonic of the wheel in the band, or a spectrum that is zero there.
    """
    lo, hi = max(band_m[0], spectrum.band_m[0]), min(band_m[1], circumference_m,
                                                    spectrum.band_m[1])
    n = np.arange(math.ceil(circumference_m / hi - 1e-9), math.floor(circumference_m / lo) + 1)
    n = n[n >= 1]
    dw = 2 * np.pi / circumference_m
    omega = n * dw
    amp = np.sqrt(2 * spectrum.psd(omega) * dw)
    if n.size == 0 or not np.any(amp > 0):
        raise InputError(f"wheel_unevenness: no harmonic of a {circumference_m:.3g} m wheel "
                         f"between {lo:.3g} and {hi:.3g} m where {spectrum.name} is given",
                         field="wheel_unevenness")
    if rms_m is not None:
        amp = amp * rms_m / math.sqrt(0.5 * np.sum(amp**2))
    amp = amp / math.sqrt(2)  # the mean of two independent wheels
    return tuple((amp, omega, np.random.default_rng((seed, a)).uniform(0, 2 * np.pi, n.size))
                 for a in range(n_axles))


def _tuple_of(value, name: str, sizes: tuple, what: str) -> tuple:
    from clmfit.checks import is_number

    if value is None:
        return None
    if not (isinstance(value, list | tuple) and len(value) in sizes
            and all(is_number(v) and math.isfinite(v) for v in value)):
        raise InputError(f"{name} = {value!r}: expected {what}", field=name)
    return tuple(float(v) for v in value)


def check_features(wheel_unevenness, wheel_flat, dipped_joint) -> None:
    """Refuse wheel and joint features of the wrong type or range (before any run).

    Parameters
    ----------
    wheel_unevenness : str or float or None
        A spectrum name or an RMS [m].
    wheel_flat : tuple or None
        (depth [m], length [m][, axle]).
    dipped_joint : tuple or None
        (depth [m], angle [rad][, position [m]]).

    Raises
    ------
    InputError
        Naming the parameter (``field``).
    """
    from clmfit.checks import is_number
    from clmfit.run.track_spectra import SPECTRUM_NAMES

    u = wheel_unevenness
    if not (u is None or (isinstance(u, str) and u in SPECTRUM_NAMES)
            or (is_number(u) and math.isfinite(u) and 0 < u <= 0.005)):
        raise InputError(f"wheel_unevenness = {u!r}: expected a spectrum name "
                         f"({', '.join(SPECTRUM_NAMES)}) or an RMS of 0 to 0.005 m",
                         field="wheel_unevenness")
    flat = _tuple_of(wheel_flat, "wheel_flat", (2, 3), "(depth [m], length [m][, axle])")
    if flat is not None and not (0 < flat[0] <= 0.01 and 0 < flat[1] <= 0.3
                                 and (len(flat) == 2 or (flat[2] >= 1 and flat[2] % 1 == 0))):
        raise InputError(f"wheel_flat = {wheel_flat!r}: expected a depth of 0 to 0.01 m, a "
                         "length of 0 to 0.3 m and an axle >= 1", field="wheel_flat")
    joint = _tuple_of(dipped_joint, "dipped_joint", (2, 3), "(depth [m], angle [rad][, x [m]])")
    if joint is not None and not (0 < joint[0] <= 0.02 and 0 < joint[1] <= 0.1):
        raise InputError(f"dipped_joint = {dipped_joint!r}: expected a depth of 0 to 0.02 m "
                         "and a dip angle of 0 to 0.1 rad", field="dipped_joint")


def excitation(rail, settings, plan, spacing_m: float, band_m):
    """The run's :class:`Excitation` from its settings, or ``rail`` itself without features.

    Parameters
    ----------
    rail : Irregularity or callable or None
        The rail profile.
    settings : clmfit.run.settings.RunSettings
        The features (``wheel_unevenness``, ``wheel_flat``, ``dipped_joint``) and the seed.
    plan : clmfit.run.runs.RunPlan
        The planned runs (the train, the track's length).
    spacing_m : float
        Sleeper spacing [m].
    band_m : (float, float)
        Wavelengths the run resolves [m].

    Returns
    -------
    Excitation or the rail unchanged
        With the features placed at the run's anchor (:func:`clmfit.run.rail_profiles.anchor_m`:
        the middle sleeper of the soil-force window, else the reference sleeper, the middle
        one), where the rail profile is anchored too, so that two runs of other track or window
        lengths see the same wheels and joint there: the wheel harmonics' phases are those at
        the anchor; the joint sits there unless given; a flat meets the rail there and every
        circumference before it back to the window's first sleeper (without a window, first
        there: never before the run has settled, since
        :attr:`~clmfit.run.simulation_result.SimulationResult.x_settled` is at most there, so
        the run's largest contact force counts the first impact).
    """
    from clmfit.run.rail_profiles import anchor_m
    from clmfit.run.track_spectra import track_spectrum

    s = settings
    if s.wheel_unevenness is None and s.wheel_flat is None and s.dipped_joint is None:
        return rail
    lead = plan.train.vehicles[0]
    circ = 2 * math.pi * lead.wheel_radius
    middle = anchor_m(plan, spacing_m)  # the reference sleeper without a window
    stated = dict(getattr(rail, "stated", None) or {})
    if stated or rail is not None:
        stated.setdefault("rail", getattr(rail, "source", "a profile"))
    stated["seed"] = s.seed
    harmonics = ()
    if s.wheel_unevenness is not None:
        given = s.wheel_unevenness
        spec = track_spectrum(given if isinstance(given, str) else "iso3095")
        harmonics = tuple((amp, k, phase - k * middle) for amp, k, phase in wheel_harmonics(
            spec, circ, band_m, plan.train.n_axles, s.seed,
            None if isinstance(given, str) else float(given)))  # the phases at the anchor
        stated["wheel_unevenness"] = {
            "spectrum": spec.name, "rms_per_wheel_m": None if isinstance(given, str)
            else float(given), "circumference_m": circ, "harmonics": int(harmonics[0][0].size),
            "wheels": "both wheels of an axle drawn independently (the mean has half the "
                      "power), each axle its own phases", "phases_at_m": middle}
    flat = None
    if s.wheel_flat is not None:
        depth, length, *axle = s.wheel_flat
        k = int(axle[0]) - 1 if axle else 0
        if k >= plan.train.n_axles:
            raise InputError(f"wheel_flat axle {k + 1}: the train has {plan.train.n_axles} "
                             "axles", field="wheel_flat")
        since = plan.force_sleepers[0] * spacing_m if plan.force_sleepers else middle
        first = middle - circ * math.floor((middle - since) / circ + 1e-9)
        flat = (depth, length, k, first)
        stated["wheel_flat"] = {"depth_m": depth, "length_m": length, "axle": k + 1,
                                "first_contact_m": first, "at_m": middle,
                                "circumference_m": circ,
                                "form": "-(d/2)(1 - cos(2 pi s/L)), Newton & Clark (1979)"}
    joint = None
    if s.dipped_joint is not None:
        depth, angle, *where = s.dipped_joint
        joint = (depth, angle, where[0] if where else middle)
        stated["dipped_joint"] = {"depth_m": depth, "angle_rad": angle, "x_m": joint[2],
                                  "form": "V, -d(1 - |x - x_j| alpha/d), Jenkins et al. (1974)"}
    return Excitation(rail, joint, flat, harmonics, circ, stated)

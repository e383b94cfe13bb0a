"""Both rails drawn from a track spectrum with a stated coherence, seen through the contact patch.

**Two rails.** The track model is planar and symmetric: it sees the mean r̄ = (r_L + r_R)/2 of
the two rails' profiles. Both rails have the spectrum S; their cross-spectrum is taken real
and constant, S_LR = ρ S with ρ = √γ² ≥ 0, γ² the magnitude-squared coherence. This is an
assumption of clmfit (no published coherence of two rails' vertical profiles could be
confirmed): r_R = ρ r_L + √(1 − ρ²) r_I with r_I independent of r_L, so r̄ has the spectrum
S (1 + ρ)/2. The default γ² = 1 (identical rails, r̄ = r_L) is the upper bound of the mean's
spectrum and the convention of planar vehicle–track models that apply a per-rail spectrum to
the track.

**The contact filter.** The wheel touches the rail over a Hertz patch of half-length a along
the rail (:func:`clmfit.run.contact.contact_half_length`), whose semi-elliptic pressure
p(x) ∝ √(1 − x²/a²) averages the profile. For a harmonic e^{iΩx} the weighted mean is

    ∫ √(1 − u²) e^{iΩau} du / ∫ √(1 − u²) du = (π J1(Ωa)/(Ωa)) / (π/2) = 2 J1(Ωa)/(Ωa)

(u = x/a over [−1, 1]; the numerator is the Poisson integral of J1), so each cosine's
amplitude is multiplied by H(Ωa) = 2 J1(Ωa)/(Ωa).

**The band.** The shortest wavelength is v / f_max, f_max the highest frequency the run's time
step resolves (20 steps per period): shorter wavelengths excite frequencies no output resolves,
and drawing them would only ask for a smaller time step. What is cut is stated: the RMS of the
filtered spectrum between v / f_max and the filter's first zero (Ωa = 3.8317).

The profile is a sum of cosines r(x) = Σ √(2 ∫_k S dΩ) H(Ω_k a) cos(Ω_k x + φ_k) over bins
log-spaced in Ω, each bin's power integrated exactly (:meth:`TrackSpectrum.antiderivative`),
so the mean square over the band is ∫ S H² dΩ to the bins' discretisation of H.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from clmfit.checks import check_count
from clmfit.errors import InputError
from clmfit.run.irregularity import MAX_SAMPLES, Irregularity, sum_of_cosines
from clmfit.run.track_spectra import LONGEST_M, TrackSpectrum

#: First zero of J1: beyond Ωa = 3.8317 the patch averages the profile away.
J1_ZERO = 3.831705970207512
#: Samples per shortest wavelength of a drawn profile (linear interpolation between them loses
#: under 1.7 % of the shortest cosine's amplitude).
SAMPLES_PER_WAVELENGTH = 20


def contact_filter(omega, half_length_m: float) -> np.ndarray:
    """The Hertz patch's average of a harmonic profile, H = 2 J1(Ωa)/(Ωa) (1 at Ω = 0).

    Parameters
    ----------
    omega : array_like
        Wavenumbers Ω [rad/m].
    half_length_m : float
        Half-length a of the contact patch along the rail [m] (0: no filter).

    Returns
    -------
    numpy.ndarray
        H, shaped like ``omega``.

    Raises
    ------
    InputError
        A negative or non-finite ``half_length_m``.
    """
    from scipy.special import j1

    if not (math.isfinite(half_length_m) and half_length_m >= 0):
        raise InputError(f"half_length_m = {half_length_m!r}: expected a contact half-length "
                         ">= 0 [m]", field="half_length_m")
    x = np.asarray(omega, dtype=float) * half_length_m
    small = np.abs(x) < 1e-6
    return np.where(small, 1.0 - x**2 / 8, 2 * j1(np.where(small, 1.0, x)) / np.where(small, 1.0,
                                                                                       x))


@dataclass(frozen=True)
class RailProfiles:
    """Two rails drawn from a spectrum and the mean the planar model sees.

    Attributes
    ----------
    x : numpy.ndarray
        Positions [m].
    left, right : numpy.ndarray
        Rail-top heights of the two rails after the contact filter [m], positive up.
    spectrum : TrackSpectrum
        What they were drawn from.
    seed : int
        Seed of ``numpy.random.default_rng``.
    coherence : float
        γ² between the rails, 0 to 1.
    band_m : (float, float)
        Shortest and longest wavelength drawn [m].
    contact_half_length_m : float
        The patch half-length of the filter [m].
    cut_rms_m : float
        RMS of the filtered spectrum left out below the shortest wavelength [m].
    wavenumber : numpy.ndarray
        Ω of the cosines [rad/m].
    cosines : tuple or None
        The mean's cosines (amplitudes [m], wavenumbers [rad/m], phases at x = 0 [rad]).
    """

    x: np.ndarray
    left: np.ndarray
    right: np.ndarray
    spectrum: TrackSpectrum
    seed: int
    coherence: float
    band_m: tuple
    contact_half_length_m: float
    cut_rms_m: float
    wavenumber: np.ndarray
    cosines: tuple | None = None

    @property
    def mean(self) -> np.ndarray:
        """The mean of the two rails, what the planar model runs on [m]."""
        return 0.5 * (self.left + self.right)

    def target_mean_square(self) -> float:
        """∫ S H² dΩ (1 + ρ)/2 over the band: the mean profile's expected mean square [m²]."""
        lo, hi = 2 * np.pi / self.band_m[1], 2 * np.pi / self.band_m[0]
        w = np.geomspace(lo, hi, 4001)
        f = self.spectrum.psd(w) * contact_filter(w, self.contact_half_length_m) ** 2
        rho = math.sqrt(self.coherence)
        return float(np.trapezoid(f, w) * (1 + rho) / 2)

    def stated(self) -> dict:
        """What a result says about its excitation (JSON-ready)."""
        return {"spectrum": self.spectrum.as_dict(), "seed": self.seed,
                "coherence": self.coherence, "shortest_wavelength_m": self.band_m[0],
                "longest_wavelength_m": self.band_m[1],
                "contact_half_length_m": self.contact_half_length_m,
                "cut_rms_m": self.cut_rms_m,
                "rms_mean_profile_m": float(np.sqrt(np.mean(self.mean**2)))}

    def irregularity(self) -> Irregularity:
        """The mean profile as the run's :class:`~clmfit.run.irregularity.Irregularity`."""
        return Irregularity(self.x, self.mean, source=self.spectrum.name, seed=self.seed,
                            stated=self.stated(), cosines=self.cosines)

    def __str__(self) -> str:
        lo, hi = self.band_m
        rms = float(np.sqrt(np.mean(self.mean**2)))
        flag = "" if self.spectrum.confirmed else " (coefficients NOT confirmed)"
        return (f"rails from {self.spectrum.name}{flag}, seed {self.seed}, coherence "
                f"{self.coherence:g}\n  wavelengths {lo:.3g} to {hi:.3g} m, contact filter "
                f"a = {self.contact_half_length_m * 1e3:.2f} mm; RMS of the mean "
                f"{rms * 1e3:.3g} mm; cut below {lo:.3g} m: RMS {self.cut_rms_m * 1e3:.2g} mm")

    def _repr_html_(self) -> str:
        from html import escape

        return "<pre>" + escape(str(self)) + "</pre>"

    def to_dataframe(self):
        """Columns ``x_m``, ``left_m``, ``right_m``, ``mean_m`` (heights positive up)."""
        import pandas as pd

        return pd.DataFrame({"x_m": self.x, "left_m": self.left, "right_m": self.right,
                             "mean_m": self.mean})

    def plot(self, ax=None):
        """The two rails and their mean against position [mm].

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (a new figure otherwise).

        Returns
        -------
        matplotlib.figure.Figure
            The figure.
        """
        from clmfit.plotting import figure_and_axes

        _, ax = figure_and_axes(ax, (8, 3.5))
        for z, label, lw in ((self.left, "left rail", 0.6), (self.right, "right rail", 0.6),
                             (self.mean, "mean (the model's)", 1.2)):
            ax.plot(self.x, z * 1e3, lw=lw, label=label)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("rail-top height [mm], up")
        ax.set_title(f"{self.spectrum.name}, seed {self.seed}, coherence {self.coherence:g}")
        ax.legend(fontsize=8)
        return ax.figure

    def save(self, path) -> None:
        """Write the mean profile as an irregularity CSV (``x_m,z_m``), with what it states.

        Parameters
        ----------
        path : str or os.PathLike
            The CSV file (replaced atomically; ``-`` for standard output).
        """
        import json

        from clmfit.files.atomic import atomic_write

        with atomic_write(path) as fh:
            fh.write(f"# rail profiles: {json.dumps(self.stated())}\nx_m,z_m\n")
            for x, z in zip(self.x, self.mean, strict=True):
                fh.write(f"{x:.6f},{z:.9e}\n")


def excitation_band(speed_ms: float, fmax_hz: float, longest_m: float = LONGEST_M) -> tuple:
    """The wavelengths a run resolves: from v / f_max to ``longest_m`` [m].

    Parameters
    ----------
    speed_ms : float
        Train speed [m/s].
    fmax_hz : float
        Highest frequency the run's time step resolves [Hz].
    longest_m : float
        Longest wavelength [m].

    Returns
    -------
    (float, float)
        Shortest and longest wavelength [m].
    """
    return (speed_ms / fmax_hz, longest_m)


def draw_rails(spectrum: TrackSpectrum, length_m: float, seed: int = 0,
               coherence: float = 1.0, band_m=(1.0, LONGEST_M),
               contact_half_length_m: float = 0.0, n_waves: int = 400,
               dx: float | None = None, origin_m: float = 0.0) -> RailProfiles:
    """Draw both rails from ``spectrum`` with coherence γ², through the contact filter.

    The cosines' phases are those at ``origin_m`` and the samples lie at ``origin_m`` + k·dx
    (k whole, from the last sample at or before x = 0 to the first at or after ``length_m``):
    the heights at a given distance from the origin are the same, to the bit, whatever
    ``length_m``, for the same spectrum, band, seed and step. A run anchors them at its
    reference section (:func:`profile_for_run`).

    Parameters
    ----------
    spectrum : TrackSpectrum
        Per-rail spectrum (:func:`clmfit.run.track_spectra.track_spectrum`).
    length_m : float
        Length of rail from x = 0 [m].
    seed : int
        Seed of ``numpy.random.default_rng``.
    coherence : float
        γ² between the two rails, 0 to 1.
    band_m : (float, float)
        Shortest and longest wavelength [m] (clipped to the spectrum's own band).
    contact_half_length_m : float
        Half-length a of the Hertz patch [m] (0: no filter).
    n_waves : int
        Cosines per rail, log-spaced in Ω.
    dx : float or None
        Sampling step [m]; None: 1/20 of the shortest wavelength, at most 0.01 m.
    origin_m : float
        Position the profile is anchored at [m], from x = 0.

    Returns
    -------
    RailProfiles
        The two rails, the mean and what was drawn.

    Raises
    ------
    InputError
        A coherence outside [0, 1], an empty band, a bad seed or too many samples.
    """
    check_count(seed, "seed", 0)
    check_count(n_waves, "n_waves", 2)
    if not (isinstance(coherence, (int, float)) and 0.0 <= coherence <= 1.0):
        raise InputError(f"coherence = {coherence!r}: expected a magnitude-squared coherence "
                         "from 0 to 1", field="coherence")
    lo = max(float(band_m[0]), spectrum.band_m[0])
    hi = min(float(band_m[1]), spectrum.band_m[1])
    if not 0 < lo < hi:
        raise InputError(f"band_m = {tuple(band_m)!r}: expected 0 < shortest < longest "
                         f"wavelength inside the spectrum's {spectrum.band_m[0]:g} to "
                         f"{spectrum.band_m[1]:g} m", field="band_m")
    if not (isinstance(origin_m, (int, float)) and math.isfinite(origin_m)):
        raise InputError(f"origin_m = {origin_m!r}: expected a finite position [m]",
                         field="origin_m")
    step = min(0.01, lo / SAMPLES_PER_WAVELENGTH) if dx is None else dx
    k0 = math.floor(-origin_m / step + 1e-9)  # at or before x = 0
    k1 = math.ceil((length_m - origin_m) / step - 1e-9)  # at or after length_m
    n = k1 - k0 + 1
    if not 2 <= n <= MAX_SAMPLES:
        raise InputError(f"length_m = {length_m:g}: {n} samples at {step:g} m, expected 2 to "
                         f"{MAX_SAMPLES}", field="length_m")
    edges = np.geomspace(2 * np.pi / hi, 2 * np.pi / lo, n_waves + 1)
    omega = np.sqrt(edges[1:] * edges[:-1])
    power = np.diff(spectrum.antiderivative(edges))
    amp = np.sqrt(2 * np.maximum(power, 0.0)) * contact_filter(omega, contact_half_length_m)
    rng = np.random.default_rng(seed)
    u = np.arange(k0, k1 + 1) * step  # from the origin
    phase = rng.uniform(0, 2 * np.pi, n_waves)
    left = sum_of_cosines(u, amp, omega, phase)
    rho = math.sqrt(coherence)
    # the mean's cosines, phases at x = 0: (1 + ρ)/2 of the left rail's and √(1 − ρ²)/2 of
    # the independent part's
    waves = [((1 + rho) / 2 * amp, omega, phase)]
    if rho == 1.0:
        right = left.copy()
    else:
        other = rng.uniform(0, 2 * np.pi, n_waves)
        right = rho * left + math.sqrt(1 - rho**2) * sum_of_cosines(u, amp, omega, other)
        waves.append((math.sqrt(1 - rho**2) / 2 * amp, omega, other))
    cosines = tuple(np.concatenate([w[k] for w in waves]) for k in range(3))
    cosines = (cosines[0], cosines[1], cosines[2] - cosines[1] * origin_m)
    return RailProfiles(origin_m + u, left, right, spectrum, seed, float(coherence), (lo, hi),
                        float(contact_half_length_m),
                        _cut_rms(spectrum, lo, contact_half_length_m), omega, cosines)


def _cut_rms(spectrum: TrackSpectrum, shortest_m: float, a: float) -> float:
    """RMS of S H² between the shortest wavelength drawn and the filter's first zero [m]."""
    w0 = 2 * np.pi / shortest_m
    w1 = min(J1_ZERO / a if a > 0 else 2 * np.pi / 1e-3, 2 * np.pi / max(spectrum.band_m[0],
                                                                          1e-4))
    if w1 <= w0:
        return 0.0
    w = np.geomspace(w0, w1, 2001)
    return float(np.sqrt(np.trapezoid(spectrum.psd(w) * contact_filter(w, a) ** 2, w)))


#: What ``irregularity`` is unless given: a pass that records the soil forces runs on
#: :data:`PASS_SPECTRUM`, any other run on a smooth rail (docs/vibration.md, "What the
#: default includes").
DEFAULT = "default"
#: The rail of a pass that records the soil forces, unless told: the German low-level spectrum,
#: the one meant for well-kept high-speed lines (the FRA classes' coefficients are not
#: confirmed, and ISO 3095 covers only wavelengths under 0.45 m).
PASS_SPECTRUM = "german-low"


def resolve_default(irregularity, records_forces: bool):
    """``irregularity`` with :data:`DEFAULT` replaced by what it means for this run.

    Parameters
    ----------
    irregularity : object
        The run's ``irregularity`` setting.
    records_forces : bool
        Whether the run records the soil forces (a pass for the free field).

    Returns
    -------
    object
        :data:`PASS_SPECTRUM` for a default pass that records forces, None (smooth) for another
        default run, else ``irregularity`` unchanged.
    """
    if isinstance(irregularity, str) and irregularity == DEFAULT:
        return PASS_SPECTRUM if records_forces else None
    return irregularity


def spectrum_of(name) -> TrackSpectrum | None:
    """The spectrum a run's ``irregularity`` names (None for ``smooth``).

    Parameters
    ----------
    name : str or TrackSpectrum
        A spectrum name (:data:`clmfit.run.track_spectra.SPECTRUM_NAMES`), ``smooth`` or a
        spectrum.

    Returns
    -------
    TrackSpectrum or None
        The spectrum.

    Raises
    ------
    InputError
        An unknown name (``field="irregularity"``).
    """
    from clmfit.run.track_spectra import SPECTRUM_NAMES, track_spectrum

    if isinstance(name, TrackSpectrum):
        return name
    if name == "smooth":
        return None
    if name not in SPECTRUM_NAMES:
        raise InputError(f"irregularity {name!r}: expected a CSV file (a profile x_m,z_m or a "
                         f"PSD wavenumber_rad_m,psd_m2_per_rad_m), smooth or one of "
                         f"{', '.join(SPECTRUM_NAMES)}", field="irregularity")
    return track_spectrum(name)


def profile_for_run(name, plan, spacing_m: float, seed: int, coherence: float):
    """The mean rail profile a planned run takes from a named spectrum, over its whole track.

    The band runs from v / f_max (f_max = 1/(20 dt), what the run's time step resolves) to
    50 m; the contact filter's half-length is the lead wheel's under its static load. The
    profile is anchored at the run's reference section (:func:`anchor_m`): two runs of the
    same pass whose tracks or windows differ in length see the same rail around it.

    Parameters
    ----------
    name : str or TrackSpectrum
        As :func:`spectrum_of`.
    plan : clmfit.run.runs.RunPlan
        The planned runs (speed, time step, train, track length).
    spacing_m : float
        Sleeper spacing [m].
    seed : int
        Seed of the draw.
    coherence : float
        γ² between the rails.

    Returns
    -------
    clmfit.run.irregularity.Irregularity or None
        The mean profile, with what it states (None for ``smooth``).
    """
    from clmfit.run.contact import contact_half_length

    chosen = name == DEFAULT
    spectrum = spectrum_of(resolve_default(name, bool(plan.force_sleepers)))
    if spectrum is None:
        return None
    lead = plan.train.vehicles[0]
    a = contact_half_length(0.5 * plan.train.axle_loads_n[0], lead.wheel_radius,
                            lead.rail_radius)
    band = run_band(plan)
    rails = draw_rails(spectrum, (plan.n_sleepers - 1) * spacing_m, seed=seed,
                       coherence=coherence, band_m=band, contact_half_length_m=a,
                       origin_m=anchor_m(plan, spacing_m))
    profile = rails.irregularity()
    if chosen:
        profile.stated["default"] = ("the rail of a pass that records the soil forces unless "
                                     "told (irregularity='smooth' for a smooth rail)")
    return profile


def anchor_m(plan, spacing_m: float) -> float:
    """Where a planned run's rail profile is anchored, from the first sleeper [m]: the middle
    sleeper of the soil-force window (the first of the two middle ones of an even count;
    where ``clmfit vibration`` puts its receivers), or the reference sleeper (the middle one,
    n // 2) of a run without a window.

    Parameters
    ----------
    plan : clmfit.run.runs.RunPlan
        The planned runs.
    spacing_m : float
        Sleeper spacing [m].

    Returns
    -------
    float
        The anchor [m].
    """
    window = plan.force_sleepers
    sleeper = window[(len(window) - 1) // 2] if window else plan.n_sleepers // 2
    return float(sleeper * spacing_m)


def run_band(plan) -> tuple:
    """The wavelengths a planned run resolves: v / f_max, f_max = 1/(20 dt), to 50 m.

    Parameters
    ----------
    plan : clmfit.run.runs.RunPlan
        The planned runs.

    Returns
    -------
    (float, float)
        Shortest and longest wavelength [m].
    """
    from clmfit.run.time_step import STEPS_PER_PERIOD

    return excitation_band(plan.speed, 1.0 / (STEPS_PER_PERIOD * plan.dt))

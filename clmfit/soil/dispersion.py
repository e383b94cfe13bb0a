"""Dispersion curves of a layered soil: phase and group velocity of its Rayleigh modes.

``dispersion(profile, freq_hz, modes=1)`` finds the trapped Rayleigh modes of the elastic
profile (damping set to zero: β = ξ = 0) from the project's own layer stiffness matrices, as
the zeros of the secular functions of :mod:`clmfit.soil.secular`, and returns
:class:`DispersionCurves` (prints, plots, saves as the dispersion CSV v1). Modes are numbered
0 (the fundamental) upwards in increasing phase velocity at each frequency; a mode below its
cut-off is NaN. Only modes slower than the half-space's shear speed are trapped; faster ones
leak energy into the half-space and are not found (a stiff crust over a softer half-space has
its fundamental mode only up to the frequency where it reaches that speed). See
docs/dispersion.md.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from clmfit.checks import check_frequencies, check_integer, check_object, check_path
from clmfit.errors import ClmfitWarning, InputError
from clmfit.files.atomic import atomic_write
from clmfit.plotting import figure_and_axes
from clmfit.provenance import Provenance, stored
from clmfit.soil.frames import dispersion_frame
from clmfit.soil.mode_roots import find_roots
from clmfit.soil.profile import Layer, SoilProfile
from clmfit.soil.secular import elastic, group_velocity

#: Most modes computed at once.
MAX_MODES = 10
#: The first line of the dispersion CSV, and its columns.
FORMAT_LINE = "# clmfit-dispersion: 1"
COLUMNS = ("freq_hz", "mode", "phase_velocity_m_s", "group_velocity_m_s")


def dispersion(profile: SoilProfile, freq_hz, modes: int = 1) -> DispersionCurves:
    """Phase and group velocity of the first ``modes`` Rayleigh modes of a layered soil.

    Parameters
    ----------
    profile : SoilProfile
        The soil; its damping is ignored (the curves are those of the elastic profile).
    freq_hz : array_like
        Frequencies [Hz]: positive, finite, increasing.
    modes : int
        Number of modes, 1 (the fundamental alone) to :data:`MAX_MODES`.

    Returns
    -------
    DispersionCurves

    Raises
    ------
    InputError
        A bad parameter (one line naming it), or a profile with no trapped fundamental mode
        at any frequency of the band (naming the band).

    Warns
    -----
    ClmfitWarning
        Where the fundamental mode is missing at some frequencies only (it has become leaky:
        faster than the half-space's shear waves); those frequencies are NaN.
    """
    profile = check_object(profile, "profile", SoilProfile)
    _checked(profile)
    f = check_frequencies(freq_hz)
    if f.size > 1 and not np.all(np.diff(f) > 0):
        i = int(np.argmax(np.diff(f) <= 0))
        raise InputError(f"freq_hz: {f[i + 1]:g} Hz follows {f[i]:g} Hz; expected increasing "
                         "frequencies", field="freq_hz")
    modes = check_integer(modes, "modes", 1, MAX_MODES)
    model = elastic(profile)
    omega = 2.0 * np.pi * f
    phase = find_roots(model, omega, modes)
    missing = np.isnan(phase[0])
    if missing.all():
        raise InputError(f"profile: no trapped Rayleigh mode at any frequency from {f[0]:g} to "
                         f"{f[-1]:g} Hz (every mode is faster than the half-space's shear "
                         f"speed, {profile.halfspace.cs_ms:.4g} m/s: leaky)", field="profile")
    if missing.any():
        warnings.warn(f"profile: the fundamental Rayleigh mode is leaky (faster than the "
                      f"half-space's shear speed, {profile.halfspace.cs_ms:.4g} m/s) at "
                      f"{int(missing.sum())} frequencies, from {f[missing][0]:g} Hz; they are "
                      "NaN", ClmfitWarning, stacklevel=2)
    group = group_velocity(model, phase, omega[None, :])
    cr = float(np.nanmedian(phase[0])) if profile.is_homogeneous else None
    prov = stored(profile.metadata(), "dispersion").with_(band_hz=(float(f[0]), float(f[-1])))
    return DispersionCurves(f, phase, group, prov, cr)


def _checked(profile: SoilProfile) -> None:
    """Validate the profile but for its damping, which the curves ignore (β = 0 is fine)."""
    if isinstance(profile.layers, tuple) and all(isinstance(x, Layer) for x in profile.layers):
        damped = SoilProfile(tuple(replace(x, beta_s=1e-4, xi=0.01) for x in profile.layers),
                             profile.damping)
        damped.validate("profile", warn=False)
    else:
        profile.validate("profile", warn=False)


@dataclass(frozen=True)
class DispersionCurves:
    """The Rayleigh modes of an elastic layered soil.

    Attributes
    ----------
    freq_hz : numpy.ndarray, shape (nf,)
        Frequencies [Hz], increasing.
    phase_velocity_m_s : numpy.ndarray, shape (modes, nf)
        Phase velocity ω/k of each mode [m/s], the fundamental first; NaN where the mode does
        not exist (below its cut-off, or leaky).
    group_velocity_m_s : numpy.ndarray, shape (modes, nf)
        Group velocity dω/dk [m/s], NaN where the phase velocity is.
    provenance : Provenance
        The soil (its profile), the band, the clmfit version.
    rayleigh_speed_m_s : float or None
        The Rayleigh-wave speed of a homogeneous soil [m/s] (None for a layered one).
    source : str
        Where the curves came from (a file), empty when computed.
    """

    freq_hz: np.ndarray
    phase_velocity_m_s: np.ndarray
    group_velocity_m_s: np.ndarray
    provenance: Provenance = field(default_factory=lambda: Provenance("dispersion"))
    rayleigh_speed_m_s: float | None = None
    source: str = ""

    def __post_init__(self):
        f = np.array(self.freq_hz, dtype=float)
        c = np.atleast_2d(np.array(self.phase_velocity_m_s, dtype=float))
        u = np.atleast_2d(np.array(self.group_velocity_m_s, dtype=float))
        if f.ndim != 1 or c.shape != (c.shape[0], f.size) or u.shape != c.shape:
            raise InputError(f"{self.source or 'DispersionCurves'}: velocities of shape "
                             f"{c.shape} and {u.shape}, expected (modes, {f.size})")
        for name, v in (("freq_hz", f), ("phase_velocity_m_s", c), ("group_velocity_m_s", u)):
            v.setflags(write=False)
            object.__setattr__(self, name, v)

    @property
    def modes(self) -> int:
        """Number of modes held."""
        return self.phase_velocity_m_s.shape[0]

    @property
    def min_phase_velocity_m_s(self) -> float:
        """Lowest phase velocity of the fundamental mode over the band [m/s]."""
        return float(np.nanmin(self.phase_velocity_m_s[0]))

    def cut_off_hz(self) -> list:
        """The first frequency of the band at which each mode exists [Hz] (None: nowhere)."""
        out = []
        for c in self.phase_velocity_m_s:
            ok = np.flatnonzero(np.isfinite(c))
            out.append(float(self.freq_hz[ok[0]]) if ok.size else None)
        return out

    def summary(self) -> dict:
        """The JSON summary: band, modes, speeds, cut-offs, provenance."""
        return {
            "format": "clmfit-dispersion-summary", "version": 1,
            "band_hz": [float(self.freq_hz[0]), float(self.freq_hz[-1])],
            "frequencies": int(self.freq_hz.size), "modes": self.modes,
            "rayleigh_speed_m_s": self.rayleigh_speed_m_s,
            "min_phase_velocity_m_s": self.min_phase_velocity_m_s,
            "cut_off_hz": self.cut_off_hz(),
            "provenance": self.provenance.to_dict(),
        }

    def __repr__(self) -> str:
        return (f"DispersionCurves({self.modes} mode(s), {self.freq_hz.size} frequencies "
                f"{self.freq_hz[0]:g}-{self.freq_hz[-1]:g} Hz)")

    def _lines(self) -> list:
        lines = [repr(self), f"  soil: {_soil(self.provenance)}"]
        if self.rayleigh_speed_m_s is not None:
            lines.append(f"  Rayleigh speed: {self.rayleigh_speed_m_s:.6g} m/s")
        lines.append(f"  lowest phase velocity of the fundamental mode: "
                     f"{self.min_phase_velocity_m_s:.6g} m/s")
        for m, cut in enumerate(self.cut_off_hz()):
            lines.append(f"  mode {m}: " + (f"from {cut:g} Hz" if cut is not None
                                            else "not in the band"))
        return lines

    def __str__(self) -> str:
        return "\n".join(self._lines())

    def _repr_html_(self) -> str:
        items = "".join(f"<li>{_html(line.strip())}</li>" for line in self._lines()[1:])
        return f"<p>{_html(repr(self))}</p><ul>{items}</ul>"

    def plot(self, ax=None):
        """Phase (solid) and group (dashed) velocity of each mode against frequency.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; a new figure when omitted.

        Returns
        -------
        matplotlib.figure.Figure
        """
        fig, ax = figure_and_axes(ax, (7.0, 4.0))
        for m in range(self.modes):
            line, = ax.plot(self.freq_hz, self.phase_velocity_m_s[m], label=f"mode {m} phase")
            ax.plot(self.freq_hz, self.group_velocity_m_s[m], "--", color=line.get_color(),
                    label=f"mode {m} group")
        if self.rayleigh_speed_m_s is not None:
            ax.axhline(self.rayleigh_speed_m_s, color="0.5", lw=0.8, label="Rayleigh speed")
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("velocity [m/s]")
        ax.set_title("Rayleigh modes (elastic profile)")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))  # off the curves
        ax.margins(y=0.12)
        return fig

    def csv_text(self) -> str:
        """The dispersion CSV v1: ``# clmfit-dispersion: 1``, ``# provenance: {…}``, then one
        row per frequency and mode (mode 0 the fundamental; ``nan`` where it does not exist),
        every number written exactly (17 significant digits).
        """
        head = [FORMAT_LINE, f"# provenance: {self.provenance.to_text()}",
                f"# modes: {self.modes}"]
        if self.rayleigh_speed_m_s is not None:
            head.append(f"# rayleigh_speed_m_s: {float(self.rayleigh_speed_m_s)!r}")
        rows = [",".join(COLUMNS)]
        c, u = self.phase_velocity_m_s.tolist(), self.group_velocity_m_s.tolist()
        for i, f in enumerate(self.freq_hz.tolist()):
            rows.extend(f"{f!r},{m},{c[m][i]!r},{u[m][i]!r}" for m in range(self.modes))
        return "\n".join(head + rows) + "\n"

    def save(self, path) -> None:
        """Write the dispersion CSV v1 (:meth:`csv_text`; format ``clmfit-dispersion``).

        Parameters
        ----------
        path : str or os.PathLike
            The CSV file to write (replaced atomically; ``-``: standard output).
        """
        from clmfit.files.formats import get_format

        get_format("clmfit-dispersion").write(path, self)

    def save_summary(self, path) -> None:
        """Write the JSON summary (:meth:`summary`).

        Parameters
        ----------
        path : str or os.PathLike
            The JSON file to write (replaced atomically; ``-``: standard output).
        """
        with atomic_write(path) as fh:
            fh.write(json.dumps(self.summary(), indent=2, allow_nan=False) + "\n")

    to_dataframe = dispersion_frame


def load_dispersion(path) -> DispersionCurves:
    """Read a dispersion CSV v1 (format ``clmfit-dispersion``, :mod:`clmfit.io.dispersion_csv`).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV that :meth:`DispersionCurves.save` (or ``clmfit dispersion -o``) wrote.

    Returns
    -------
    DispersionCurves
        The same curves, to the last bit.
    """
    from clmfit.files.formats import get_format

    return get_format("clmfit-dispersion").read(check_path(path))


def _soil(prov: Provenance) -> str:
    soil = prov.soil
    if "E_pa" in soil:
        return (f"E = {soil['E_pa'] / 1e6:g} MPa, rho = {soil['rho_kgm3']:g} kg/m3, "
                f"nu = {soil['nu']:g} (homogeneous)")
    return str(soil.get("profile", "not stated"))


def _html(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


"""The receptance study: rail receptance of one track on several foundations, with the deviation
from the half-space when it is one of them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clmfit.checks import check_frequencies, check_object, shown
from clmfit.combination import extrapolation_line
from clmfit.errors import InputError


@dataclass(frozen=True, repr=False)
class ReceptanceStudy:
    """Rail point receptances of one track on several foundations.

    Attributes
    ----------
    results : tuple of clmfit.track.receptance.TrackReceptance
        One per foundation, same frequencies.
    summary : clmfit.track.deviation.DeviationSummary or None
        Deviation of |α| from the half-space (None without a half-space result).
    bands_hz : tuple of (float, float)
        The bands asked for in the summary [Hz]; those holding no frequency are left out of it.
    parameters : dict
        Foundation name → CLMParameters used (``lysmer``, ``clm``).
    origin : str
        Where the foundation parameters come from.
    provenance : clmfit.provenance.Provenance or None
        The soil, sets and files of the receptance, and the sets used beyond their fitted band
        (``valid["extrapolated"]``).
    """

    results: tuple
    summary: object
    bands_hz: tuple
    parameters: dict
    origin: str
    provenance: object = None

    @property
    def track(self):
        """The track (:class:`clmfit.track.parameters.TrackParameters`)."""
        return self.results[0].track

    @property
    def warnings(self) -> tuple:
        """One line per set used beyond the band it was fitted on (its results there are
        extrapolated).
        """
        marks = (getattr(self.provenance, "valid", None) or {}).get("extrapolated", {})
        return tuple(extrapolation_line(name, m) for name, m in marks.items())

    @property
    def freq_hz(self) -> np.ndarray:
        """Frequencies [Hz]."""
        return self.results[0].freq_hz

    @property
    def n_theta_max(self) -> int:
        """Most Floquet phases any foundation used at any frequency [-]."""
        return max(int(r.n_theta.max()) for r in self.results)

    def header_lines(self) -> list[str]:
        """The grid and |α| at the lowest frequency, as ``clmfit receptance`` prints them.

        Returns
        -------
        list of str
            The lines.
        """
        f = self.freq_hz
        lines = [f"rail receptance, {f.size} frequencies {f[0]:g}–{f[-1]:g} Hz, "
                 f"up to {self.n_theta_max} Floquet phases"]
        width = max(10, *(len(r.foundation) for r in self.results))
        for r in self.results:
            a, b = np.abs(r.point["sleeper"][0]), np.abs(r.point["midspan"][0])
            lines.append(f"  {r.foundation:<{width}} at {f[0]:g} Hz: {a:.4g} m/N above a sleeper, "
                         f"{b:.4g} m/N at mid-span")
        return lines

    def __str__(self) -> str:
        """The header lines and, with a half-space, the deviation table."""
        lines = self.header_lines()
        if self.summary is not None:
            lines += ["", self.summary.table()]
        return "\n".join(lines)

    def __repr__(self) -> str:
        f = self.freq_hz
        names = ", ".join(r.foundation for r in self.results)
        return f"<ReceptanceStudy {names}: {f.size} frequencies {f[0]:g}–{f[-1]:g} Hz>"

    def plot(self, ax=None):
        """Magnitude and phase of every foundation
        (:func:`clmfit.track.plots.receptance_figure`); with ``ax``, |α| into those axes.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw |α| into; None makes a new figure.

        Returns
        -------
        matplotlib.figure.Figure
        """
        if ax is not None:
            for r in self.results:
                r.plot(ax=ax)
            return ax.figure
        from clmfit.track.plots import receptance_figure

        return receptance_figure(self.results, title="rail point receptance")

def receptance_study(track, foundations, freq_hz, bands=None, origin: str = "",
                     n_theta: int | None = None, n_transfer: int | None = None,
                     provenance=None) -> ReceptanceStudy:
    """Receptance on each foundation and, with a half-space among them, the deviation summary.

    Parameters
    ----------
    track : TrackParameters
    foundations : sequence of clmfit.track.foundations.Foundation
    freq_hz : array_like
        Frequencies [Hz].
    bands : sequence of (float, float), optional
        Bands of the deviation summary [Hz]; default 1–100 Hz and 100 Hz to the larger of
        300 Hz and the highest frequency.
    origin : str
        Where the parameters come from (shown in the report).
    n_theta : int, optional
        A fixed number of Floquet phases (default: adaptive).
    n_transfer : int, optional
        Transfer receptances for sleepers −n..n (default
        :data:`clmfit.track.receptance.DEFAULT_N_TRANSFER`).
    provenance : clmfit.provenance.Provenance, optional
        Where the sets come from (kept on the study).

    Returns
    -------
    ReceptanceStudy
        The receptances, the deviation summary, the bands, the sets and the provenance.
    """
    from clmfit.track.deviation import deviation_summary
    from clmfit.track.foundations import Foundation
    from clmfit.track.frequencies import MAX_RECEPTANCE_HZ
    from clmfit.track.parameters import track_arg
    from clmfit.track.receptance import DEFAULT_N_TRANSFER, track_receptance

    track = track_arg(track)
    if isinstance(foundations, Foundation):
        foundations = (foundations,)
    if not isinstance(foundations, list | tuple) or not foundations:
        raise InputError(f"foundations = {shown(foundations)}: expected a list of Foundation",
                         field="foundations")
    for i, fd in enumerate(foundations):
        check_object(fd, f"foundations[{i}]", Foundation)
    f = check_frequencies(freq_hz, "freq_hz", hi=MAX_RECEPTANCE_HZ)
    if bands is None:
        bands = ((1.0, 100.0), (100.0, max(300.0, float(f[-1]))))
    n_transfer = DEFAULT_N_TRANSFER if n_transfer is None else n_transfer
    results = tuple(track_receptance(track, fd, f, n_theta=n_theta, n_transfer=n_transfer)
                    for fd in foundations)
    summary = None
    if any(r.foundation == "halfspace" for r in results) and len(results) > 1:
        summary = deviation_summary(results, bands=bands)
    params = {fd.kind: fd.parameters for fd in foundations if fd.parameters is not None}
    return ReceptanceStudy(results, summary, tuple(tuple(map(float, b)) for b in bands), params,
                           origin, provenance)

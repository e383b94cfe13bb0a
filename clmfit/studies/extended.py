"""The extended-CLM study: the extended chain fitted to one soil, and the track on it next to
today's CLM and the half-space (the report's section, :mod:`clmfit.report.extended_sections`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The band of the comparison's deviation rows [Hz] (the band the extended chain is fitted on).
EXTENDED_BANDS = ((1.0, 100.0),)
#: The foundations side by side, in the receptance study's order.
COMPARED = ("clm", "clm-extended", "halfspace")


@dataclass(frozen=True, repr=False)
class ExtendedStudy:
    """The extended CLM of one soil and the track's receptance on it, CLM and half-space.

    Attributes
    ----------
    fit : clmfit.extended.result.ExtendedCalibrationResult
        The extended chain, its size chosen for the tolerance, every size tried.
    receptance : clmfit.studies.receptance.ReceptanceStudy
        The track on ``clm``, ``clm-extended`` and ``halfspace``, with the deviation from the
        half-space over :data:`EXTENDED_BANDS`.
    """

    fit: object
    receptance: object

    @property
    def warnings(self) -> tuple:
        """The fit's warnings (no size met the tolerance)."""
        return tuple(self.fit.warnings)

    def __repr__(self) -> str:
        return f"<ExtendedStudy {self.fit.headline}>"


def extended_study(spectra, track, freq_hz, fit_band=(None, None), receptance=None,
                   tolerance: float = 0.01) -> ExtendedStudy:
    """Fit the extended CLM to ``spectra`` and put ``track`` on it, on the CLM and the soil.

    Parameters
    ----------
    spectra : clmfit.spectra.Spectra
    track : TrackParameters
        The track of the size choice and of the receptance.
    freq_hz : array_like
        Receptance frequencies [Hz], inside the spectra's band.
    fit_band : (float or None, float or None)
        Calibration band [Hz] (default: the spectra's lowest frequency to 100 Hz).
    receptance : ReceptanceStudy, optional
        A receptance study on the same frequencies whose ``clm`` and ``halfspace`` results are
        reused (they are computed otherwise, the CLM calibrated on ``fit_band``).
    tolerance : float
        RMS track-receptance error the size is chosen for.

    Returns
    -------
    ExtendedStudy
    """
    from clmfit.studies.receptance import ReceptanceStudy, receptance_study
    from clmfit.track.deviation import deviation_summary
    from clmfit.track.extended_fit import fit_clm_extended
    from clmfit.track.foundations import Foundation

    f = np.asarray(freq_hz, dtype=float)
    fit = fit_clm_extended(spectra, tolerance=tolerance, fit_fmin_hz=fit_band[0],
                           fit_fmax_hz=fit_band[1], track=track)
    have = {}
    if receptance is not None and np.array_equal(receptance.freq_hz, f):
        have = {r.foundation: r for r in receptance.results}
    params = {"clm-extended": fit.model}
    todo = [Foundation("clm-extended", extended=fit.model)]
    if "clm" not in have:
        from clmfit.fit import fit_clm

        params["clm"] = fit_clm(spectra, *fit_band).parameters
        todo.append(Foundation("clm", params["clm"]))
    else:
        params["clm"] = receptance.parameters.get("clm")
    if "halfspace" not in have:
        todo.append(Foundation("halfspace", spectra=spectra))
    new = receptance_study(track, todo, f)
    have.update({r.foundation: r for r in new.results})
    results = tuple(have[name] for name in COMPARED)
    study = ReceptanceStudy(results, deviation_summary(results, bands=EXTENDED_BANDS),
                            EXTENDED_BANDS, {k: v for k, v in params.items() if v is not None},
                            f"calibrated on {spectra.source}")
    return ExtendedStudy(fit, study)

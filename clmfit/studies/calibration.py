"""The calibration study: the CLM and Lysmer's analogue fitted on one band of the same spectra."""

from __future__ import annotations

from dataclasses import dataclass

from clmfit.fit import DEFAULT_FMAX_HZ
from clmfit.spectra import spectra_arg


@dataclass(frozen=True)
class CalibrationStudy:
    """The CLM (P1, P2) and Lysmer's analogue (P0) calibrated on the same spectra and band.

    Attributes
    ----------
    clm, lysmer : clmfit.fit.CalibrationResult
        The two fits.
    source : str
        The spectra file.
    """

    clm: object
    lysmer: object
    source: str = ""

    @property
    def fits(self) -> dict:
        """``clm`` and ``lysmer`` → their CalibrationResult."""
        return {"clm": self.clm, "lysmer": self.lysmer}

    @property
    def parameters(self) -> dict:
        """``clm`` and ``lysmer`` → their CLMParameters [SI]."""
        return {k: f.parameters for k, f in self.fits.items()}

    @property
    def band_hz(self) -> tuple[float, float]:
        """Lowest and highest frequency of the CLM fit [Hz]."""
        band = self.clm.freq_hz
        return float(band.min()), float(band.max())

    @property
    def warnings(self) -> tuple:
        """The fits' warnings (a poor fit, ...), CLM first."""
        return tuple(w for f in self.fits.values() for w in getattr(f, "warnings", None) or ())

    def __repr__(self) -> str:
        lo, hi = self.band_hz
        return f"<CalibrationStudy clm and lysmer on {lo:g}–{hi:g} Hz of {self.source}>"

def calibration_study(spectra, fmin_hz=None, fmax_hz=DEFAULT_FMAX_HZ,
                      weighting: str = "relative") -> CalibrationStudy:
    """Calibrate the CLM and Lysmer's analogue on ``spectra`` over one band.

    Parameters
    ----------
    spectra : clmfit.spectra.Spectra
    fmin_hz, fmax_hz : float, optional
        The band [Hz] (default: the spectra's lowest frequency to
        :data:`clmfit.fit.DEFAULT_FMAX_HZ`).
    weighting : str
        ``relative`` or ``absolute`` (:func:`clmfit.fit.fit_clm`).

    Returns
    -------
    CalibrationStudy
        The CLM and the Lysmer calibrations.
    """
    from clmfit.fit import fit_clm, fit_lysmer

    spectra = spectra_arg(spectra)
    return CalibrationStudy(fit_clm(spectra, fmin_hz, fmax_hz, weighting),
                            fit_lysmer(spectra, fmin_hz, fmax_hz, weighting), spectra.source)


def extended_calibration_study(spectra, neighbours=None, order=None, tolerance=0.01,
                               fmin_hz=None, fmax_hz=DEFAULT_FMAX_HZ, track=None):
    """The extended CLM of ``spectra`` (:func:`clmfit.fit_clm_extended`), the track of its
    error read from a track JSON when ``track`` is a path.

    Parameters
    ----------
    spectra : clmfit.spectra.Spectra
    neighbours, order : int, optional
        The size; chosen for ``tolerance`` when None.
    tolerance : float
        RMS relative error of the track's rail receptance allowed (the largest 3x it).
    fmin_hz, fmax_hz : float, optional
        The band [Hz].
    track : TrackParameters or str or os.PathLike, optional
        The track (default the default track), or a track JSON of SI overrides.

    Returns
    -------
    clmfit.extended.result.ExtendedCalibrationResult
    """
    from clmfit.track.extended_fit import fit_clm_extended
    from clmfit.track.parameters import TrackParameters, load_track

    if track is not None and not isinstance(track, TrackParameters):
        track = load_track(track)
    return fit_clm_extended(spectra, neighbours, order, tolerance, fmin_hz, fmax_hz, track)

"""One size of the extended CLM tried by the fit, and its record in the calibration JSON."""

from __future__ import annotations

from dataclasses import dataclass

from clmfit.calibration import _num


@dataclass(frozen=True)
class Candidate:
    """One size tried: K, order (None: every P_k free at every frequency, the floor of that K),
    coefficients, relative impedance error (RMS, max), track receptance error (RMS, max),
    passivity margin (min Im P/|P| on the check grid) and the solver (or why it failed).

    Parameters
    ----------
    K : int
        Neighbours coupled.
    order : int or None
        Number of poles; None for the free terms (the floor of that K).
    n_coefficients : int or None
        Unknowns of the fit (None for the free terms, and for a size whose fit failed).
    impedance_rms, impedance_max : float
        RMS and largest relative error of the impedance on the fit grid [-] (NaN when the fit
        failed).
    track_rms, track_max : float
        RMS and largest relative error of the track receptance [-] (NaN when the fit failed).
    margin : float
        Passivity margin, min Im P/|P| on the check grid [-] (NaN for the free terms and a
        failed fit).
    solver : str
        The solver used (``"free"`` for the free terms), or why the fit failed.
    """

    K: int
    order: int | None
    n_coefficients: int | None
    impedance_rms: float
    impedance_max: float
    track_rms: float
    track_max: float
    margin: float
    solver: str

    def as_dict(self) -> dict:
        """The candidate as written in the calibration JSON.

        Returns
        -------
        dict
            The fields, floats made JSON-safe (non-finite ones None).
        """
        return {k: (_num(v) if isinstance(v, float) else v) for k, v in self.__dict__.items()}


#: The keys of a candidate in the calibration JSON.
CANDIDATE_KEYS = tuple(Candidate.__dataclass_fields__)

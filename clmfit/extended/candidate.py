"""One size of the extended CLM tried by the fit, and its record in the calibration JSON."""

from __future__ import annotations

from dataclasses import dataclass

from clmfit.calibration import _num


@dataclass(frozen=True)
class Candidate:
    """One size tried: K, order (None: every P_k free at every frequency, the floor of that K),
    coefficients, relative impedance error (RMS, max), track receptance error (RMS, max),
    passivity margin (min Im P/|P| on the check grid) and the solver (or why it failed).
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
        return {k: (_num(v) if isinstance(v, float) else v) for k, v in self.__dict__.items()}


#: The keys of a candidate in the calibration JSON.
CANDIDATE_KEYS = tuple(Candidate.__dataclass_fields__)

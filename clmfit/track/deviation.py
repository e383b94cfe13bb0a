"""How far each foundation's track receptance is from a reference (the half-space).

For each foundation, load position and frequency band: the relative error of the magnitude,
e(f) = | |α(f)| − |α_ref(f)| | / |α_ref(f)|, as its RMS and maximum over the band, and the
frequency of the first peak of |α| (first local maximum on the frequency grid).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clmfit.errors import InputError

DEFAULT_BANDS = ((1.0, 100.0), (100.0, 300.0))


@dataclass(frozen=True)
class DeviationRow:
    """The deviation of one foundation at one load position in one band.

    Attributes
    ----------
    foundation, position : str
        What is compared.
    band_hz : tuple of float
        The band [Hz] (see :func:`deviation_summary` for which ends are included).
    n_frequencies : int
        Frequencies of the grid inside the band.
    rms_rel, max_rel : float
        RMS and maximum relative error of |α| over the band.
    first_peak_hz, reference_first_peak_hz : float
        First local maximum of |α| of this foundation and of the reference [Hz] (NaN if none).
    """

    foundation: str
    position: str
    band_hz: tuple
    n_frequencies: int
    rms_rel: float
    max_rel: float
    first_peak_hz: float
    reference_first_peak_hz: float


@dataclass(frozen=True)
class DeviationSummary:
    """Every foundation against the reference.

    Attributes
    ----------
    reference : str
        The foundation compared against.
    rows : tuple of DeviationRow
    """

    reference: str
    rows: tuple

    def to_dict(self) -> dict:
        """Plain JSON-ready form.

        Returns
        -------
        dict
            The rows and bands.
        """
        return {
            "reference": self.reference,
            "rows": [
                {
                    "foundation": r.foundation, "position": r.position,
                    "band_hz": list(r.band_hz), "n_frequencies": r.n_frequencies,
                    "rms_rel": _num(r.rms_rel), "max_rel": _num(r.max_rel),
                    "first_peak_hz": _num(r.first_peak_hz),
                    "reference_first_peak_hz": _num(r.reference_first_peak_hz),
                }
                for r in self.rows
            ],
        }

    def table(self) -> str:
        """A plain-text table for a terminal.

        Returns
        -------
        str
            The table.
        """
        head = (f"{'foundation':<12} {'position':<8} {'band [Hz]':>11} {'rms err':>8} "
                f"{'max err':>8} {'1st peak [Hz]':>13} {'ref peak [Hz]':>13}")
        lines = [f"deviation of |receptance| from {self.reference}", head]
        for r in self.rows:
            band = f"{r.band_hz[0]:g}-{r.band_hz[1]:g}"
            lines.append(
                f"{r.foundation:<12} {r.position:<8} {band:>11} {_pct(r.rms_rel):>8} "
                f"{_pct(r.max_rel):>8} {_hz(r.first_peak_hz):>13} "
                f"{_hz(r.reference_first_peak_hz):>13}"
            )
        return "\n".join(lines)


def first_peak(freq_hz, magnitude) -> float:
    """Frequency of the first local maximum of ``magnitude`` on the grid [Hz], NaN if none.

    Parameters
    ----------
    freq_hz : array_like, shape (nf,)
        The frequency grid [Hz].
    magnitude : array_like, shape (nf,)
        A magnitude on that grid (e.g. |α| [m/N]).

    Returns
    -------
    float
        The frequency [Hz].
    """
    m = np.asarray(magnitude, dtype=float)
    inner = np.flatnonzero((m[1:-1] > m[:-2]) & (m[1:-1] >= m[2:])) + 1
    return float(np.asarray(freq_hz)[inner[0]]) if inner.size else float("nan")


def deviation_summary(results, reference: str = "halfspace", bands=DEFAULT_BANDS):
    """Compare each result with the reference one.

    Parameters
    ----------
    results : sequence of TrackReceptance
        Same frequencies and positions; one of them has ``foundation == reference``.
    reference : str
        Name of the reference foundation.
    bands : sequence of (float, float)
        Frequency bands [Hz]: the first includes both ends, the others only their upper end, so
        consecutive bands do not share a frequency. A band that holds no frequency is left out.

    Returns
    -------
    DeviationSummary
    """
    by_name = {r.foundation: r for r in results}
    if reference not in by_name:
        raise InputError(f"deviation summary: no {reference} result to compare with")
    ref = by_name[reference]
    f = ref.freq_hz
    rows = []
    for r in results:
        if r.foundation == reference:
            continue
        if r.freq_hz.shape != f.shape or not np.allclose(r.freq_hz, f):
            raise InputError("deviation summary: the results have different frequencies")
        for pos, alpha in r.point.items():
            a_ref = np.abs(ref.point[pos])
            err = np.abs(np.abs(alpha) - a_ref) / a_ref
            for b, (lo, hi) in enumerate(bands):
                sel = ((f >= lo) if b == 0 else (f > lo)) & (f <= hi)
                e = err[sel]
                if not e.size:
                    continue
                rows.append(DeviationRow(
                    foundation=r.foundation, position=pos,
                    band_hz=(float(f[sel][0]), float(f[sel][-1])),  # as computed
                    n_frequencies=int(sel.sum()),
                    rms_rel=float(np.sqrt(np.mean(e**2))),
                    max_rel=float(e.max()),
                    first_peak_hz=first_peak(f, np.abs(alpha)),
                    reference_first_peak_hz=first_peak(f, a_ref),
                ))
    return DeviationSummary(reference=reference, rows=tuple(rows))


def _num(v):
    v = float(v)
    return v if np.isfinite(v) else None


def _pct(v):
    return "-" if not np.isfinite(v) else f"{100 * v:.1f}%"


def _hz(v):
    return "-" if not np.isfinite(v) else f"{v:g}"

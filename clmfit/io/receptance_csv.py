"""Write track receptances as CSV: point receptances and transfer receptances."""

from __future__ import annotations

import numpy as np

from clmfit.io.atomic import atomic_write

POINT_COLUMNS = ("freq_hz", "foundation", "position", "re", "im", "mag", "phase_deg")
TRANSFER_COLUMNS = ("freq_hz", "foundation", "position", "component", "j", "x_m", "re", "im")


def _provenance_line(fh, provenance) -> None:
    if provenance is not None:
        fh.write(f"# provenance: {provenance.to_text()}\n")


def write_receptance(path, results, provenance=None) -> None:
    """Point receptances of several foundations, one row per (frequency, foundation, position).

    Columns ``freq_hz,foundation,position,re,im,mag,phase_deg``; receptance in [m/N], phase in
    degrees of the e^{iωt} convention.

    Parameters
    ----------
    path : str or os.PathLike
        Output file (written atomically).
    results : sequence of clmfit.track.receptance.TrackReceptance
    provenance : clmfit.provenance.Provenance, optional
        Written first, on a ``# provenance:`` line.
    """
    with atomic_write(path) as fh:
        _provenance_line(fh, provenance)
        fh.write(",".join(POINT_COLUMNS) + "\n")
        for r in results:
            for pos, a in r.point.items():
                mag, ph = np.abs(a), np.degrees(np.angle(a))
                for k in range(a.size):
                    fh.write(
                        f"{r.freq_hz[k]:.10g},{r.foundation},{pos},{a[k].real:.9e},"
                        f"{a[k].imag:.9e},{mag[k]:.9e},{ph[k]:.6f}\n"
                    )


def write_transfer(path, results, provenance=None) -> None:
    """Transfer receptances to the rail above, the sleeper and the foundation of sleeper j.

    Columns ``freq_hz,foundation,position,component,j,x_m,re,im``: the load acts at ``position``
    past sleeper 0; ``component`` is ``rail``, ``sleeper`` or ``ground``; x_m = j·spacing [m];
    values in [m/N]; ``provenance`` as in :func:`write_receptance`.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file to write (replaced atomically; ``-`` for standard output).
    results : sequence of TrackReceptance
        The receptances, with their transfer receptances.
    provenance : clmfit.provenance.Provenance, optional
        Written first, on a ``# provenance:`` line.
    """
    with atomic_write(path) as fh:
        _provenance_line(fh, provenance)
        fh.write(",".join(TRANSFER_COLUMNS) + "\n")
        for r in results:
            x = r.j * r.track.spacing
            for pos in r.point:
                for comp in ("rail", "sleeper", "ground"):
                    H = getattr(r, comp)[pos]
                    for k in range(r.freq_hz.size):
                        for c, jj in enumerate(r.j):
                            v = H[k, c]
                            fh.write(
                                f"{r.freq_hz[k]:.10g},{r.foundation},{pos},{comp},{jj},"
                                f"{x[c]:.10g},{v.real:.9e},{v.imag:.9e}\n"
                            )

"""Track receptances as CSV: point receptances (written and read) and transfer receptances.

The point CSV (format ``receptance-csv``) reads back as a :class:`ReceptanceFile`: every
foundation's :class:`~clmfit.track.receptance.TrackReceptance` as far as the file holds it, with
the file's provenance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clmfit.errors import InputError
from clmfit.files.atomic import atomic_write
from clmfit.files.csvtext import comment_pair, data_lines, first_columns, parse_number
from clmfit.track.receptance import TrackReceptance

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


@dataclass(frozen=True)
class ReceptanceFile:
    """A point-receptance CSV read back.

    Attributes
    ----------
    results : tuple of TrackReceptance
        One per foundation, in the file's order: ``freq_hz`` [Hz], ``foundation`` and ``point``
        (position → receptance [m/N]) as written. The file does not hold the transfer
        receptances (``rail``, ``sleeper``, ``ground`` are empty, ``j`` has no index), the load
        offsets (``offset_m`` empty), the Floquet phases used (``n_theta`` empty), the track
        (``track`` is None) or the notes; the receptance summary JSON holds the track and the
        notes.
    provenance : clmfit.provenance.Provenance or None
        The ``# provenance:`` line (None in a file written without one).
    source : str
        The file.
    """

    results: tuple
    provenance: object
    source: str


def read_receptance(path) -> ReceptanceFile:
    """Read a point-receptance CSV (:func:`write_receptance`) back.

    Raises
    ------
    InputError
        A missing file, another header, a row that is not ``POINT_COLUMNS`` numbers, or
        foundations and positions on different frequency grids: one line naming the file.
    """
    from clmfit.files.text import read_text
    from clmfit.provenance import KEY, Provenance

    name = str(path)
    text = read_text(path, "a receptance CSV")
    provenance = None
    for line in text.split("\n"):
        pair = comment_pair(line)
        if pair is not None and pair[0] == KEY:
            provenance = Provenance.from_text(pair[1], where=name)
    lines = data_lines(text)
    if not lines or first_columns(lines[0][1]) != list(POINT_COLUMNS):
        raise InputError(f"{name}: expected a receptance CSV with the header "
                         f"{','.join(POINT_COLUMNS)}")
    curves: dict = {}
    for lineno, line in lines[1:]:
        cells = [c.strip() for c in line.split(",")]
        if len(cells) != len(POINT_COLUMNS):
            raise InputError(f"{name}: line {lineno}: {len(cells)} fields, expected "
                             f"{len(POINT_COLUMNS)}")
        f, re, im = (parse_number(cells[k], f"{name}: line {lineno}") for k in (0, 3, 4))
        curves.setdefault(cells[1], {}).setdefault(cells[2], []).append((f, complex(re, im)))
    return ReceptanceFile(tuple(_receptance(k, v, name) for k, v in curves.items()),
                          provenance, name)


def _receptance(foundation: str, positions: dict, name: str) -> TrackReceptance:
    grids = {p: np.array([f for f, _ in rows]) for p, rows in positions.items()}
    freq = next(iter(grids.values()))
    if any(g.shape != freq.shape or not np.array_equal(g, freq) for g in grids.values()):
        raise InputError(f"{name}: foundation {foundation}: its positions have different "
                         "frequencies")
    point = {p: np.array([a for _, a in rows]) for p, rows in positions.items()}
    return TrackReceptance(freq, foundation, point, {}, {}, {}, np.zeros(0, dtype=int), {},
                           np.zeros(0, dtype=int), None)


def sniff(head: str) -> bool:
    """Whether the first data line of a file is the point-receptance header."""
    return first_columns(head) == list(POINT_COLUMNS)

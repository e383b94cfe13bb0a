"""Read and write the spectra CSV, version 1, and build a validated :class:`Spectra`.

Long layout (what ``clmfit soil`` writes)::

    # clmfit-spectra: 1
    # force_N: 1.0
    # spacing_m: 0.6
    freq_hz,x_m,uz_re,uz_im

Wide layout (one pair of columns per receiver)::

    freq_hz,uz_re@0,uz_im@0,uz_re@0.6,uz_im@0.6,...

``uz`` is the vertical displacement [m] under the force ``force_N`` [N] (1 N if absent).

Limits, checked before the grid is built: frequencies up to :data:`MAX_FREQUENCY_HZ`, at most
:data:`MAX_FREQUENCIES` of them, and at most :data:`MAX_RECEIVERS_EACH_SIDE` foundations on
each side of the loaded one. A file whose last line has no newline and whose last value is not
written as the values above it are (fewer digits, no exponent) was cut short and is refused
(:func:`check_last_line`).
"""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

import numpy as np

from clmfit.errors import InputError
from clmfit.io.atomic import atomic_write
from clmfit.io.text import read_text
from clmfit.io.units import per_newton
from clmfit.spectra import Spectra

FORMAT_KEY = "clmfit-spectra"
FORMAT_VERSION = "1"
LONG_COLUMNS = ("freq_hz", "x_m", "uz_re", "uz_im")
_WIDE = re.compile(r"^uz_(re|im)@(.+)$")

#: Relative tolerance on a receiver position being a multiple of the pitch.
PITCH_TOLERANCE = 1e-3
#: Fewest frequencies a file must hold to determine five parameters.
MIN_FREQUENCIES = 3
#: Highest frequency read [Hz]: far above any track-soil dynamics (ground vibration matters
#: to a few hundred Hz, rail roughness to a few kHz), far below where ω² overflows.
MAX_FREQUENCY_HZ = 1e5
#: Most distinct frequencies read (the fit's cost grows with them; the shipped files have 300).
MAX_FREQUENCIES = 100_000
#: Most foundations on each side of the loaded one (2001 in all; the shipped files have 20).
MAX_RECEIVERS_EACH_SIDE = 1000


def read_spectra(path) -> Spectra:
    """Read a spectra CSV (long or wide layout) into a validated :class:`Spectra`.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    Spectra
        X = uz / force_N [m/N] on the grid j = −n…n.

    Raises
    ------
    InputError
        With the file, line or column and what was expected, for any malformed input.
    """
    path = Path(path)
    name = str(path)
    text = read_text(path, "a spectra CSV")
    metadata: dict[str, str] = {}
    header: list[str] | None = None
    header_line = 0
    rows: list[tuple[int, list[str]]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            if header is None:
                body = stripped.lstrip("#").strip()
                if ":" in body:
                    key, value = body.split(":", 1)
                    metadata[key.strip()] = value.strip()
            continue
        fields = next(csv.reader([line]))
        if header is None:
            header = [h.strip() for h in fields]
            header_line = lineno
        else:
            rows.append((lineno, fields))

    if header is None:
        raise InputError(f"{name}: empty file, expected a header line 'freq_hz,x_m,uz_re,uz_im'")
    check_last_line(text, name, rows, header)
    version = metadata.get(FORMAT_KEY)
    if version is not None and version != FORMAT_VERSION:
        raise InputError(
            f"{name}: line 1: spectra format version {version!r}, this clmfit reads version "
            f"{FORMAT_VERSION}"
        )
    force = _metadata_float(metadata, "force_N", name, default=1.0, positive=True)
    spacing = _metadata_float(metadata, "spacing_m", name, default=None, positive=True)

    long = all(c in header for c in LONG_COLUMNS)
    wide = "freq_hz" in header and any(_WIDE.match(c) for c in header)
    if (long or wide) and not rows:
        raise InputError(f"{name}: no data rows after the header on line {header_line}")
    if long:
        freq, x, uz, lines = _parse_long(name, header, rows)
    elif wide:
        freq, x, uz, lines = _parse_wide(name, header, header_line, rows)
    else:
        missing = [c for c in LONG_COLUMNS if c not in header]
        raise InputError(
            f"{name}: line {header_line}: missing column(s) {', '.join(missing)}; expected "
            "'freq_hz,x_m,uz_re,uz_im' or 'freq_hz' with 'uz_re@X,uz_im@X' pairs"
        )
    return spectra_from_records(
        freq, x, per_newton(uz, force, name, lines), source=name, spacing_m=spacing,
        metadata=metadata, lines=lines,
    )


def spectra_from_records(
    freq_hz,
    x_m,
    X,
    *,
    source: str,
    spacing_m: float | None = None,
    metadata: dict | None = None,
    lines=None,
    min_frequencies: int = MIN_FREQUENCIES,
) -> Spectra:
    """Validate one record per (frequency, receiver) and arrange them on the foundation grid.

    Parameters
    ----------
    freq_hz, x_m : array_like, shape (m,)
        Frequency [Hz] and receiver position along the track [m] of each record.
    X : array_like of complex, shape (m,)
        Displacement per unit force [m/N] of each record.
    source : str
        Name used in error messages (usually the file name).
    spacing_m : float, optional
        Pitch of the foundations [m]; inferred from the positions when None.
    metadata : dict, optional
        Header metadata to carry along.
    lines : array_like of int, optional
        Line number of each record in the source, for error messages.
    min_frequencies : int
        Fewest distinct frequencies accepted.

    Returns
    -------
    Spectra
        Sorted by frequency and receiver; mirrored when only x ≥ 0 was given.
    """
    freq = np.asarray(freq_hz, dtype=float)
    x = np.asarray(x_m, dtype=float)
    X = np.asarray(X, dtype=complex)
    lines = np.asarray(lines if lines is not None else np.arange(1, freq.size + 1))

    def where(k):
        return f"line {lines[k]}"

    bad = np.flatnonzero(freq <= 0)
    if bad.size:
        k = bad[0]
        raise InputError(f"{source}: {where(k)}: frequency {freq[k]:g} Hz, expected > 0")
    bad = np.flatnonzero(freq > MAX_FREQUENCY_HZ)
    if bad.size:
        k = bad[0]
        raise InputError(f"{source}: {where(k)}: frequency {freq[k]:g} Hz, above the "
                         f"{MAX_FREQUENCY_HZ:g} Hz clmfit reads (is the unit wrong?)")
    bad = np.flatnonzero(~np.isfinite(X))
    if bad.size:
        k = bad[0]
        raise InputError(
            f"{source}: {where(k)}: the displacement per newton at {freq[k]:g} Hz, x = "
            f"{x[k]:g} m is not a finite number (uz / force overflows: is the force amplitude "
            "far too small?)"
        )

    xs = np.unique(x)
    if spacing_m is None:
        positive = np.unique(np.abs(xs[xs != 0]))
        if positive.size == 0:
            raise InputError(f"{source}: only the loaded foundation (x = 0) is given; "
                             "expected receivers at other positions too")
        spacing_m = float(positive[0])  # the nearest neighbour of the loaded foundation
    with np.errstate(over="ignore"):
        jf = x / spacing_m
    far = np.flatnonzero(~(np.abs(jf) <= MAX_RECEIVERS_EACH_SIDE + 0.5))
    if far.size:
        k = far[0]
        raise InputError(
            f"{source}: {where(k)}: receiver x = {x[k]:g} m is {abs(jf[k]):.3g} pitches of "
            f"{spacing_m:g} m from the loaded foundation; clmfit reads at most "
            f"{MAX_RECEIVERS_EACH_SIDE} foundations each side (a grid of {abs(jf[k]):.3g} "
            "foundations per frequency would not fit in memory); is the position or the pitch "
            "in the wrong unit?"
        )
    j = np.rint(jf).astype(int)
    off = np.flatnonzero(np.abs(jf - j) > PITCH_TOLERANCE)
    if off.size:
        k = off[0]
        raise InputError(
            f"{source}: {where(k)}: receiver x = {x[k]:g} m is not on the uniform pitch of "
            f"{spacing_m:g} m (expected a multiple of the pitch)"
        )

    freqs = np.unique(freq)
    if freqs.size > MAX_FREQUENCIES:
        raise InputError(f"{source}: {freqs.size} frequencies, more than the "
                         f"{MAX_FREQUENCIES} clmfit reads")
    if freqs.size < min_frequencies:
        raise InputError(
            f"{source}: {freqs.size} frequencies, expected at least {min_frequencies} to "
            "determine the five parameters"
        )
    js = np.unique(j)
    if 0 not in js:
        raise InputError(f"{source}: column x_m: no receiver at x = 0 (the loaded foundation)")
    n = int(js.max())
    mirrored = js.min() >= 0
    expected = np.arange(0 if mirrored else -n, n + 1)
    if js.min() < 0 and js.min() != -n:
        raise InputError(
            f"{source}: column x_m: receivers span j = {js.min()}..{n}; expected a symmetric "
            f"set -n..n or x >= 0 only"
        )
    gaps = np.setdiff1d(expected, js)
    if gaps.size:
        raise InputError(
            f"{source}: column x_m: no receiver at x = {gaps[0] * spacing_m:g} m; the receivers "
            f"must lie on a uniform pitch of {spacing_m:g} m without gaps"
        )

    fi = np.searchsorted(freqs, freq)
    ji = j - expected[0]
    if freqs.size * expected.size > freq.size:  # some cell has no record: say which, no grid
        cells = np.unique(fi.astype(np.int64) * expected.size + ji)
        gap = np.flatnonzero(cells != np.arange(cells.size))
        first = int(gap[0]) if gap.size else cells.size
        a, b = divmod(first, expected.size)
        raise InputError(
            f"{source}: no value for receiver x = {expected[b] * spacing_m:g} m at frequency "
            f"{freqs[a]:g} Hz; expected every receiver at every frequency"
        )
    grid = np.full((freqs.size, expected.size), np.nan + 0j)
    seen = np.full(grid.shape, -1, dtype=int)
    for k in range(freq.size):
        a, b = fi[k], ji[k]
        if seen[a, b] >= 0:
            raise InputError(
                f"{source}: {where(k)}: frequency {freq[k]:g} Hz and receiver x = {x[k]:g} m "
                f"appear twice (first on line {lines[seen[a, b]]})"
            )
        seen[a, b] = k
        grid[a, b] = X[k]
    missing = np.argwhere(seen < 0)
    if missing.size:
        a, b = missing[0]
        raise InputError(
            f"{source}: no value for receiver x = {expected[b] * spacing_m:g} m at frequency "
            f"{freqs[a]:g} Hz; expected every receiver at every frequency"
        )
    still = np.flatnonzero(grid[:, -expected[0]] == 0)
    if still.size:
        a = still[0]
        raise InputError(
            f"{source}: line {lines[seen[a, -expected[0]]]}: the loaded foundation (x = 0) "
            f"does not move at {freqs[a]:g} Hz (uz = 0); a force on a soil always moves it, "
            "expected a nonzero displacement"
        )
    if mirrored:
        grid = np.concatenate([grid[:, :0:-1], grid], axis=1)
    return Spectra(
        freqs, np.arange(-n, n + 1), grid, float(spacing_m),
        dict(metadata or {}), bool(mirrored), source,
    )


def write_spectra(path, spectra: Spectra, metadata: dict | None = None, one_sided: bool = False):
    """Write spectra as the long-layout CSV v1 (atomically).

    Parameters
    ----------
    path : str or os.PathLike
        Output file.
    spectra : Spectra
        What to write; displacements are written for a force of 1 N.
    metadata : dict, optional
        Extra header keys; they override the spectra's own metadata.
    one_sided : bool
        Write only x ≥ 0 (valid for symmetric spectra).
    """
    meta = {k: v for k, v in spectra.metadata.items() if k not in (FORMAT_KEY, "force_N")}
    meta.update(metadata or {})
    meta["spacing_m"] = _fmt(spectra.spacing_m)
    cols = spectra.j >= 0 if one_sided else np.ones(spectra.j.size, bool)
    with atomic_write(path) as fh:
        fh.write(f"# {FORMAT_KEY}: {FORMAT_VERSION}\n# force_N: 1.0\n")
        for k, v in meta.items():
            fh.write(f"# {k}: {_one_line(v)}\n")
        fh.write(",".join(LONG_COLUMNS) + "\n")
        xs = spectra.x_m[cols]
        for f, row in zip(spectra.freq_hz, spectra.X[:, cols], strict=True):
            for xm, v in zip(xs, row, strict=True):
                fh.write(f"{_fmt(f)},{_fmt(xm)},{v.real:.12e},{v.imag:.12e}\n")


def check_last_line(text: str, name: str, rows, header=None) -> None:
    """Refuse a file cut inside its last number.

    When the text does not end with a newline and its last line is the last data row, the
    last value of that row must be written as the values of its column above it are: with an
    exponent if they all have one, with as many exponent digits as the fewest of theirs, with
    their number of decimals if they all have the same. Otherwise the file was cut short.

    Parameters
    ----------
    text : str
        The whole file.
    name : str
        The file, for the message.
    rows : sequence of (int, sequence of str)
        The data rows: line number and the fields as written.
    header : sequence of str, optional
        Column names, for the message.
    """
    if not rows or not text or text.endswith(("\n", "\r")):
        return
    lineno, fields = rows[-1]
    if lineno != len(text.splitlines()) or not fields:
        return
    c = len(fields) - 1
    above = [f[c] for _, f in rows[-51:-1] if len(f) == len(fields)]
    if not above:
        return
    last = _shape(fields[c])
    shapes = [_shape(t) for t in above]
    exps = [s[1] for s in shapes if s[0]]
    decimals = {s[2] for s in shapes}
    cut = ((last[0] is False and len(exps) == len(shapes))
           or (last[0] and exps and last[1] < min(exps))
           or (len(decimals) == 1 and last[2] != next(iter(decimals))))
    if cut:
        column = header[c] if header is not None and c < len(header) else f"#{c + 1}"
        raise InputError(
            f"{name}: line {lineno}: column {column}: {fields[c].strip()!r} is not written as "
            "the values above it are, and the file ends without a newline: it looks cut short "
            "(an interrupted copy or download); expected the whole file"
        )


def _shape(token: str) -> tuple:
    """(has an exponent, digits of the exponent, decimals of the mantissa) of a number."""
    t = token.strip().lstrip("+-").lower()
    mant, e, exp = t.partition("e")
    decimals = len(mant.partition(".")[2]) if "." in mant else -1
    return (bool(e), len(exp.lstrip("+-")) if e else 0, decimals)


def _parse_long(name, header, rows):
    idx = [header.index(c) for c in LONG_COLUMNS]
    out = np.empty((len(rows), 4))
    lines = np.empty(len(rows), dtype=int)
    for r, (lineno, fields) in enumerate(rows):
        if len(fields) != len(header):
            raise InputError(
                f"{name}: line {lineno}: {len(fields)} fields, expected {len(header)} "
                f"({','.join(header)})"
            )
        for c, i in enumerate(idx):
            out[r, c] = _number(fields[i], name, lineno, LONG_COLUMNS[c])
        lines[r] = lineno
    return out[:, 0], out[:, 1], out[:, 2] + 1j * out[:, 3], lines


def _parse_wide(name, header, header_line, rows):
    pairs: dict[float, dict[str, int]] = {}
    labels: dict[float, str] = {}
    for i, col in enumerate(header):
        m = _WIDE.match(col)
        if not m:
            continue
        part, pos = m.groups()
        try:
            xpos = float(pos)
        except ValueError:
            raise InputError(
                f"{name}: line {header_line}: column {col!r}: position {pos!r} is not a number"
            ) from None
        if part in pairs.setdefault(xpos, {}):
            raise InputError(f"{name}: line {header_line}: column {col!r} appears twice")
        pairs[xpos][part] = i
        labels[xpos] = col
    for xpos, p in pairs.items():
        if set(p) != {"re", "im"}:
            have = next(iter(p))
            want = "im" if have == "re" else "re"
            raise InputError(
                f"{name}: line {header_line}: column {labels[xpos]!r} has no partner "
                f"'uz_{want}@{xpos:g}'"
            )
    fcol = header.index("freq_hz")
    xs = sorted(pairs)
    freq, x, uz, lines = [], [], [], []
    for lineno, fields in rows:
        if len(fields) != len(header):
            raise InputError(
                f"{name}: line {lineno}: {len(fields)} fields, expected {len(header)}"
            )
        f = _number(fields[fcol], name, lineno, "freq_hz")
        for xpos in xs:
            re_ = _number(fields[pairs[xpos]["re"]], name, lineno, header[pairs[xpos]["re"]])
            im_ = _number(fields[pairs[xpos]["im"]], name, lineno, header[pairs[xpos]["im"]])
            freq.append(f)
            x.append(xpos)
            uz.append(complex(re_, im_))
            lines.append(lineno)
    return np.array(freq), np.array(x), np.array(uz), np.array(lines)


def _number(text: str, name: str, lineno: int, column: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(
            f"{name}: line {lineno}: column {column}: {text.strip()!r} is not a number"
        ) from None
    if not math.isfinite(v):
        raise InputError(
            f"{name}: line {lineno}: column {column}: {text.strip()!r}, expected a finite number"
        )
    return v


def _metadata_float(metadata, key, name, default, positive):
    if key not in metadata:
        return default
    raw = metadata[key]
    try:
        v = float(raw)
    except ValueError:
        raise InputError(f"{name}: header key {key}: {raw!r} is not a number") from None
    if not math.isfinite(v) or (positive and v <= 0):
        raise InputError(f"{name}: header key {key}: {raw!r}, expected a positive number")
    return v


def _fmt(v: float) -> str:
    return f"{v:.10g}"


def _one_line(v) -> str:
    return str(v).replace("\n", " ").replace("\r", " ")

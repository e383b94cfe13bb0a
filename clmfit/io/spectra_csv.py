"""Read and write the spectra CSV, version 1, and build a validated :class:`Spectra`.

Long layout (what ``clmfit soil`` writes)::

    # clmfit-spectra: 1
    # force_N: 1.0
    # spacing_m: 0.6
    freq_hz,x_m,uz_re,uz_im

Wide layout (one pair of columns per receiver)::

    freq_hz,uz_re@0,uz_im@0,uz_re@0.6,uz_im@0.6,...

``uz`` is the vertical displacement [m] under the force ``force_N`` [N] (1 N if absent).

The records are arranged and checked by :func:`clmfit.io.spectra_records.spectra_from_records`
(its limits apply). A file whose last line has no newline and whose last value is not written as
the values above it are (fewer digits, no exponent) was cut short and is refused
(:func:`clmfit.files.csvtext.check_last_line`).
"""

from __future__ import annotations

import csv
import re
from dataclasses import replace
from pathlib import Path

import numpy as np

from clmfit.errors import InputError
from clmfit.files.atomic import atomic_write
from clmfit.files.csvtext import (
    check_last_line,
    comment_pair,
    format_float,
    metadata_float,
    one_line,
    parse_number,
)
from clmfit.files.formats import as_paths
from clmfit.files.text import read_text
from clmfit.files.units import check_frequency_unit, per_newton
from clmfit.io.spectra_records import (  # noqa: F401 (the limits, re-exported)
    MAX_FREQUENCIES,
    MAX_FREQUENCY_HZ,
    MAX_RECEIVERS_EACH_SIDE,
    MIN_FREQUENCIES,
    spectra_from_records,
)
from clmfit.provenance import KEY as PROVENANCE_KEY
from clmfit.spectra import Spectra

FORMAT_KEY = "clmfit-spectra"
FORMAT_VERSION = "1"
LONG_COLUMNS = ("freq_hz", "x_m", "uz_re", "uz_im")
_WIDE = re.compile(r"^uz_(re|im)@(.+)$")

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
            pair = comment_pair(stripped) if header is None else None
            if pair is not None:
                metadata[pair[0]] = pair[1]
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
    force = metadata_float(metadata, "force_N", name, default=1.0, positive=True)
    spacing = metadata_float(metadata, "spacing_m", name, default=None, positive=True)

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
    check_frequency_unit(freq, "hz", f"{name}: column freq_hz", hint=(
        "if they are rad/s, rewrite the file in Hz: clmfit convert "
        f"{name} --format table --columns freq=freq_hz,x=x_m,re=uz_re,im=uz_im "
        "--freq-unit rad/s -o FILE"))
    return spectra_from_records(
        freq, x, per_newton(uz, force, name, lines), source=name, spacing_m=spacing,
        metadata=metadata, lines=lines,
    )


def sniff(head: str) -> bool:
    """Whether the first lines of a file look like a spectra CSV v1.

    The ``# clmfit-spectra`` key, a ``freq_hz`` column, or no data line at all (an empty file:
    :func:`read_spectra` says what it lacks); not a dispersion CSV (``# clmfit-dispersion``),
    whose columns start with ``freq_hz`` too.

    Parameters
    ----------
    head : str
        The first :data:`clmfit.files.formats.SNIFF_LINES` lines of a file.

    Returns
    -------
    bool
        Whether it is a spectra CSV.
    """
    data = False
    for line in head.splitlines():
        s = line.strip()
        if s.startswith("#"):
            key = s.lstrip("#").strip()
            if key.startswith(FORMAT_KEY):
                return True
            if key.startswith("clmfit-dispersion:"):  # another format with a freq_hz column
                return False
        elif s:
            data = True
            if "freq_hz" in [c.strip() for c in s.split(",")]:
                return True
    return not data


def load(paths, *, nodes=None, spacing_m=None, freq_unit="hz", force_n=None,
         columns=None) -> Spectra:
    """:func:`read_spectra` of one file, refusing the options of FE exports (for
    :func:`clmfit.io.load_spectra`).

    Parameters
    ----------
    paths : str, os.PathLike or sequence of one
        The spectra CSV.
    nodes, spacing_m, freq_unit, force_n, columns
        Options of FE exports: any given (``freq_unit`` other than ``"hz"``) is refused, as the
        file carries its own units, force and pitch.

    Returns
    -------
    Spectra
        The spectra.
    """
    paths = as_paths(paths)
    given = [opt for opt, val in (("--nodes", nodes), ("--spacing", spacing_m),
                                  ("--force", force_n),
                                  ("--freq-unit", None if freq_unit == "hz" else freq_unit),
                                  ("--columns", columns)) if val is not None]
    if given:
        raise InputError(
            f"{paths[0]}: a spectra CSV v1 carries its own units, force and pitch; "
            f"{', '.join(given)} apply to FE exports only"
        )
    return read_spectra(paths[0])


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
    meta["spacing_m"] = format_float(spectra.spacing_m)
    meta[PROVENANCE_KEY] = replace(spectra, metadata=meta).provenance.to_text()
    cols = spectra.j >= 0 if one_sided else np.ones(spectra.j.size, bool)
    with atomic_write(path) as fh:
        fh.write(f"# {FORMAT_KEY}: {FORMAT_VERSION}\n# force_N: 1.0\n")
        for k, v in meta.items():
            fh.write(f"# {k}: {one_line(v)}\n")
        fh.write(",".join(LONG_COLUMNS) + "\n")
        xs = spectra.x_m[cols]
        for f, row in zip(spectra.freq_hz, spectra.X[:, cols], strict=True):
            for xm, v in zip(xs, row, strict=True):
                fh.write(f"{format_float(f)},{format_float(xm)},{v.real:.12e},{v.imag:.12e}\n")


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
            out[r, c] = parse_number(fields[i], f"{name}: line {lineno}: column {LONG_COLUMNS[c]}")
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
        where = f"{name}: line {lineno}: column"
        f = parse_number(fields[fcol], f"{where} freq_hz")
        for xpos in xs:
            re_ = parse_number(fields[pairs[xpos]["re"]], f"{where} {header[pairs[xpos]['re']]}")
            im_ = parse_number(fields[pairs[xpos]["im"]], f"{where} {header[pairs[xpos]['im']]}")
            freq.append(f)
            x.append(xpos)
            uz.append(complex(re_, im_))
            lines.append(lineno)
    return np.array(freq), np.array(x), np.array(uz), np.array(lines)

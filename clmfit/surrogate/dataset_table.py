"""The dataset table of ``clmfit dataset`` (format ``clmfit-dataset: 2``): write, read, check.

One CSV row per soil, after a header of ``# key: value`` lines whose values are JSON::

    # clmfit-dataset: 2
    # clmfit_version: 0.1.0
    # design: {"method": "lhs", "seed": 0, "samples": 600, "ranges": {...}}
    # settings: {"geometry": {...}, "freq_hz": [...], "fmax_hz": 100.0, ...}
    # solver: {"fit": "clmfit.fit.fit_clm", "constraints": [...], "versions": {...}, ...}
    index,E_pa,rho_kgm3,nu,beta_s,m_f,k_f,d_f,k_c,d_c,m_f_unc,rel_rms_p1,rel_rms_p2,status,...

``m_f_unc`` is the m_f of the same fit without the constraint m_f ≥ 0 (``fit_clm(...,
mass_nonnegative=False)``, same spectra): a smooth function of the soil, where m_f itself has
a kink at zero (m_f = max(0, m_f_unc), see :func:`clmfit.fit.fit_clm`). Version 1 files (no
``m_f_unc``, no ``solver`` line) are still read, but not resumed. A soil whose computation
raised has ``status`` ``failed`` and the error.

Every row is written with its line end in one write (:func:`format_row`), so a last line
without one is the trace of an interrupted write unless it is exactly what the writer writes
(:func:`read_raw` says which); :func:`read_dataset` refuses such a file, naming the line. The
sweep that writes the table is :func:`clmfit.surrogate.dataset.sweep`.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from clmfit import __version__
from clmfit.errors import InputError
from clmfit.files.atomic import atomic_write
from clmfit.files.csvtext import read_header
from clmfit.files.text import is_number, read_text
from clmfit.model import PARAMETER_NAMES
from clmfit.soil.properties import INPUT_NAMES, validate_soils

FORMAT_KEY = "clmfit-dataset"
FORMAT_VERSION = "2"
#: Versions :func:`read_dataset` reads (version 1 has no ``m_f_unc`` column).
READABLE_VERSIONS = ("1", "2")
#: m_f of the fit released from m_f >= 0 (the networks' target for m_f).
RELEASED_MASS = "m_f_unc"
RESULT_COLUMNS = (*PARAMETER_NAMES, RELEASED_MASS, "rel_rms_p1", "rel_rms_p2", "status",
                  "active_constraints", "solver", "solver_s", "fit_s", "error")
COLUMNS = ("index", *INPUT_NAMES, *RESULT_COLUMNS)
#: Columns that depend on the machine, not on the soil (left out when comparing tables).
TIMING_COLUMNS = ("solver_s", "fit_s")
#: Columns the writer writes as ``repr(float)`` when not empty.
FLOAT_COLUMNS = (*INPUT_NAMES, *PARAMETER_NAMES, RELEASED_MASS, "rel_rms_p1", "rel_rms_p2",
                 *TIMING_COLUMNS)
FAILED = "failed"


def header_text(header: dict) -> str:
    """The header of a dataset CSV: comment lines, then the column names.

    Parameters
    ----------
    header : dict
        The settings of the sweep, each written as compact JSON on a ``# key: value`` line.

    Returns
    -------
    str
        The format line, the clmfit version, the settings and the column names.
    """
    lines = [f"# {FORMAT_KEY}: {FORMAT_VERSION}", f"# clmfit_version: {__version__}"]
    lines += [f"# {k}: {json.dumps(v, separators=(',', ':'))}" for k, v in header.items()]
    return "\n".join(lines) + "\n" + ",".join(COLUMNS) + "\n"


def format_row(row: dict) -> str:
    """One row of a dataset CSV as the writer writes it (floats to round-trip exactly).

    Parameters
    ----------
    row : dict
        Values keyed by the names of :data:`COLUMNS` (missing ones empty).

    Returns
    -------
    str
        The line, with its line end.
    """
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow([_cell(row.get(c, "")) for c in COLUMNS])
    return buf.getvalue()


def _cell(v):
    if isinstance(v, float | np.floating):
        return repr(float(v))
    return v


@dataclass(frozen=True)
class Tail:
    """The last data line of a file that does not end with a line end.

    Parameters
    ----------
    lineno : int
        Its line number.
    complete : bool
        Whether it is a whole row nonetheless.
    why : str
        What is wrong with it, for a message (empty when complete).
    """

    lineno: int
    complete: bool
    why: str = ""


def read_raw(path: Path):
    """Header metadata, column names, [(line, record)] and the unterminated last line, if any.

    A last data line without its line end is a row (in the records) when it is complete: the
    right number of fields and, in a clmfit dataset, exactly what the writer writes. Otherwise
    it is left out of the records and described in the returned :class:`Tail`.

    Parameters
    ----------
    path : str or os.PathLike
        The dataset CSV.

    Returns
    -------
    metadata : dict
        The header.
    columns : list of str
        The column names.
    records : list of (int, list of str)
        The rows with their line numbers.
    tail : Tail or None
        The unterminated last line.
    """
    text = read_text(path, "a clmfit dataset CSV")
    lines = text.split("\n")
    unterminated = bool(text) and not text.endswith("\n")
    meta = {key: _json_or_text(value) for key, value in read_header(lines).items()}
    columns, rows, tail = None, [], None
    for lineno, line in enumerate(lines, start=1):
        line = line.removesuffix("\r")
        if not line.strip() or line.startswith("#"):
            continue
        fields = next(csv.reader([line]), [])
        if columns is None:
            columns = [f.strip() for f in fields]
            continue
        last = unterminated and lineno == len(lines)
        if len(fields) != len(columns):
            if last:
                tail = Tail(lineno, False, f"the last row is cut short (no line end, "
                                            f"{len(fields)} of {len(columns)} fields)")
                continue
            raise InputError(f"{path}: line {lineno}: {len(fields)} fields, expected "
                             f"{len(columns)}")
        rec = dict(zip(columns, fields, strict=True))
        if last:
            whole = FORMAT_KEY not in meta or _as_written(rec, line)
            tail = Tail(lineno, whole, "" if whole else
                         "the last row is cut short (no line end, and its values are not "
                         "what clmfit writes)")
            if not whole:
                continue
        rows.append((lineno, rec))
    if columns is None:
        raise InputError(f"{path}: empty file, expected a header line starting "
                         f"'{','.join(COLUMNS[:5])}'")
    return meta, columns, rows, tail


def _json_or_text(value: str):
    try:
        return json.loads(value)
    except json.JSONDecodeError:
        return value


def _as_written(rec: dict, line: str) -> bool:
    """Whether ``line`` is exactly the line the writer writes for the row ``rec``."""
    if tuple(rec) != COLUMNS:
        return False
    try:
        row = {c: (int(v) if c == "index" else float(v) if c in FLOAT_COLUMNS and v else v)
               for c, v in rec.items()}
    except ValueError:
        return False
    return format_row(row) == line + "\n"


def rewrite_sorted(path: Path) -> None:
    """Rewrite the rows in index order (first row of each index kept), atomically.

    Parameters
    ----------
    path : pathlib.Path
        The dataset CSV (rewritten in place).
    """
    lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    n_head = next(k for k, line in enumerate(lines) if not line.startswith("#")) + 1
    rows = {}
    for line in lines[n_head:]:
        if line.strip():
            rows.setdefault(int(next(csv.reader([line]))[0]), line)
    with atomic_write(path, immediate=True) as fh:
        fh.write("".join(lines[:n_head]) + "".join(rows[i] for i in sorted(rows)))


@dataclass(frozen=True)
class Dataset:
    """A dataset read back for training.

    Attributes
    ----------
    soils : numpy.ndarray, shape (n, 4)
        E [Pa], ρ [kg/m³], ν [-], β [s] of the successful rows.
    parameters : numpy.ndarray, shape (n, 5)
        m_f, k_f, d_f, k_c, d_c [SI] of the successful rows.
    index : numpy.ndarray of int, shape (n,)
        Their design index (row number when the file has none).
    n_failed : int
        Rows recorded as failed (left out).
    header : dict
        The file's metadata (design, settings), parsed.
    sha256 : str
        Checksum of the file's bytes.
    path : str
        The file.
    m_f_unc : numpy.ndarray or None, shape (n,)
        m_f of the fit without m_f ≥ 0 [kg] (column ``m_f_unc``); None when the file has no
        such column (version 1 datasets, or other CSVs).
    misfit : numpy.ndarray or None, shape (n, 2)
        Relative RMS misfits of P1 and P2 of each direct fit [-] (columns ``rel_rms_p1``,
        ``rel_rms_p2``); None when the file has no such columns or a row has no number there.
    """

    soils: np.ndarray
    parameters: np.ndarray
    index: np.ndarray
    n_failed: int
    header: dict
    sha256: str
    path: str
    m_f_unc: np.ndarray | None = None
    misfit: np.ndarray | None = None


def read_dataset(path) -> Dataset:
    """Read a dataset CSV (a sweep's, or any CSV with the input and parameter columns).

    The ``m_f_unc`` column is read when present (it is optional: version 1 datasets lack it).
    A row with the wrong number of fields is refused, naming its line; so is a last line
    without its line end unless it is a whole row (in a clmfit dataset: exactly what the writer
    writes; in another CSV, the right number of fields).

    Parameters
    ----------
    path : str or os.PathLike
        The dataset CSV.

    Returns
    -------
    Dataset
        The soils, their parameters and status, with the header's settings.

    Raises
    ------
    InputError
        Missing columns, malformed numbers, a row cut short, no successful row, non-physical
        soils.
    """
    path = Path(path)
    meta, columns, rows, tail = read_raw(path)
    if tail is not None and not tail.complete:
        raise InputError(f"{path}: line {tail.lineno}: {tail.why}; the file is incomplete: "
                         "finish it by running the same clmfit dataset command again, or "
                         "remove that line")
    version = meta.get(FORMAT_KEY)
    if version is not None and str(version) not in READABLE_VERSIONS:
        raise InputError(f"{path}: dataset format version {version!r}, this clmfit reads "
                         f"version(s) {', '.join(READABLE_VERSIONS)}")
    need = (*INPUT_NAMES, *PARAMETER_NAMES)
    missing = [c for c in need if c not in columns]
    if missing:
        raise InputError(f"{path}: missing column(s) {', '.join(missing)}; expected "
                         f"{','.join(need)}")
    if RELEASED_MASS in columns:
        need = (*need, RELEASED_MASS)
    soils, params, index, misfits, failed = [], [], [], [], 0
    for k, (lineno, rec) in enumerate(rows):
        if rec.get("status", "") == FAILED:
            failed += 1
            continue
        try:
            values = [float(rec[c]) for c in need]
        except ValueError:
            bad = next(c for c in need if not is_number(rec[c]))
            raise InputError(f"{path}: line {lineno}: column {bad}: {rec[bad]!r} is not a "
                             "number") from None
        if not np.isfinite(values).all():
            raise InputError(f"{path}: line {lineno}: non-finite value")
        soils.append(values[:4])
        params.append(values[4:])  # the five parameters, then m_f_unc if present
        misfits.append(_misfit(rec))
        index.append(int(rec["index"]) if rec.get("index", "").strip() else k)
    if not soils:
        raise InputError(f"{path}: no successful rows ({failed} failed); nothing to train on")
    S = validate_soils(np.array(soils), str(path))
    P = np.array(params)
    return Dataset(
        soils=S, parameters=P[:, :5], index=np.array(index), n_failed=failed,
        header=meta, sha256=hashlib.sha256(path.read_bytes()).hexdigest(), path=str(path),
        m_f_unc=P[:, 5] if P.shape[1] > 5 else None,
        misfit=None if any(m is None for m in misfits) else np.array(misfits),
    )


#: The misfit columns of a dataset (optional when training).
MISFIT_COLUMNS = ("rel_rms_p1", "rel_rms_p2")


def _misfit(rec: dict) -> tuple | None:
    """``(rel_rms_p1, rel_rms_p2)`` of a row, or None when either is missing or not a number."""
    try:
        values = tuple(float(rec[c]) for c in MISFIT_COLUMNS)
    except (KeyError, TypeError, ValueError):
        return None
    return values if all(np.isfinite(values)) and min(values) >= 0 else None


def sniff(head: str) -> bool:
    """Whether the first lines of a file carry the ``# clmfit-dataset`` key.

    Parameters
    ----------
    head : str
        The first :data:`clmfit.files.formats.SNIFF_LINES` lines of a file.

    Returns
    -------
    bool
        Whether it is a dataset CSV.
    """
    return any(line.lstrip("# ").startswith(FORMAT_KEY) for line in head.splitlines()
               if line.startswith("#"))

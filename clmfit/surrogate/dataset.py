"""The training dataset: a space-filling sweep of soils, each through the soil solver and the fit.

A sweep draws ``n`` soils (:func:`clmfit.surrogate.sampling.sample_soils`), computes for each the
foundation spectra and the CLM calibration (:func:`clmfit.surrogate.sweep.calibrate_soil`,
replaceable by any function of the same signature) and appends one row per soil to the dataset
table (:mod:`clmfit.surrogate.dataset_table`) as soon as it is finished.

Restarted with the same arguments, a sweep computes only the soils missing from the file; a soil
whose computation raised is recorded with ``status`` ``failed`` and the error, and the sweep goes
on. When every soil is done the rows are rewritten in index order (atomically), so a resumed sweep
and an uninterrupted one give the same table (the timing columns aside). A last line cut short
by an interrupted write is removed (with a warning) and that soil computed again.

While a sweep runs, it holds a lock (``fcntl.flock``) on the hidden file ``.NAME.lock`` beside
the output, and a second sweep on the same output is refused at once. The workers
(:mod:`clmfit.surrogate.workers`) die with the sweep.

Limits: at most :data:`clmfit.surrogate.sampling.MAX_SAMPLES` soils per dataset, at most
:data:`MAX_WORKERS_PER_CPU` local workers per CPU, a scheduler timeout of at most
:data:`MAX_CONNECT_TIMEOUT_S`; seeds are integers >= 0.
"""

from __future__ import annotations

import contextlib
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from clmfit.errors import InputError
from clmfit.files.atomic import atomic_write, check_output_path
from clmfit.surrogate.dataset_table import (
    COLUMNS,
    FAILED,
    FORMAT_KEY,
    FORMAT_VERSION,
    RELEASED_MASS,
    format_row,
    header_text,
    read_raw,
    rewrite_sorted,
)
from clmfit.surrogate.predictor import INPUT_NAMES
from clmfit.surrogate.sampling import DEFAULT_RANGES, RANGE_OPTIONS, SoilRanges, sample_soils
from clmfit.surrogate.sweep import SweepSettings, calibrate_soil, default_settings, solver_header
from clmfit.surrogate.workers import dask_rows, local_rows

#: Most local worker processes per CPU.
MAX_WORKERS_PER_CPU = 4
#: Longest wait for a Dask scheduler [s].
MAX_CONNECT_TIMEOUT_S = 600.0
#: The sweep's parameters, as its checks name them (``field``).
FIELDS = ("n_samples", "workers", "connect_timeout_s")
#: The option that sets each design or settings entry of the header, for messages.
HEADER_OPTIONS = {"method": "--design", "seed": "--seed", "samples": "--samples",
                  "fmin_hz": "--fit-fmin", "fmax_hz": "--fit-fmax"}




def check_workers(workers) -> int:
    """Return ``workers`` if it is 1 to :data:`MAX_WORKERS_PER_CPU` processes per CPU.

    Parameters
    ----------
    workers : int
        Local worker processes asked for.

    Returns
    -------
    int
        ``workers``.
    """
    cpus = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
        raise InputError(f"workers {workers}: expected at least 1", field="workers")
    if workers > MAX_WORKERS_PER_CPU * cpus:
        raise InputError(f"workers {workers}: at most {MAX_WORKERS_PER_CPU * cpus} here "
                         f"({MAX_WORKERS_PER_CPU} per CPU, {cpus} CPU(s)); each worker holds a "
                         "soil solver (~100 MB), and more workers than cores only compete",
                         field="workers")
    return int(workers)


@dataclass(frozen=True)
class SweepReport:
    """What a sweep did.

    Attributes
    ----------
    path : str
        The dataset file.
    total : int
        Soils in the design.
    already_done : int
        Rows found in the file at the start.
    computed : int
        Rows computed by this run.
    failed : int
        Failed rows in the file at the end.
    solver_s, fit_s : float
        Mean time per soil in the soil solver and in the fit, over this run's successful rows [s].
    elapsed_s : float
        Wall time of this run [s].
    complete : bool
        Whether every soil of the design is in the file.
    warnings : tuple of str
        What the caller should show: e.g. rows resumed from a file written with other solver
        versions.
    """

    path: str
    total: int
    already_done: int
    computed: int
    failed: int
    solver_s: float
    fit_s: float
    elapsed_s: float
    complete: bool
    warnings: tuple = ()


def sweep(
    path,
    n_samples: int,
    *,
    ranges: SoilRanges = DEFAULT_RANGES,
    seed: int = 0,
    design: str = "lhs",
    settings: SweepSettings | None = None,
    compute=calibrate_soil,
    workers: int | None = None,
    scheduler: str | None = None,
    progress=None,
    connect_timeout_s: float = 10.0,
) -> SweepReport:
    """Compute the dataset rows missing from ``path`` (creating it if needed).

    Parameters
    ----------
    path : str or os.PathLike
        The dataset CSV.
    n_samples, ranges, seed, design
        The soil design (see :func:`sample_soils`).
    settings : SweepSettings, optional
        Default :func:`default_settings` (``clmfit soil``'s geometry and band).
    compute : callable
        ``compute(soil, settings) -> dict`` of the result columns (default
        :func:`calibrate_soil`); must be picklable for parallel runs.
    workers : int, optional
        Local processes (default ``os.cpu_count()``); 1 runs in this process.
    scheduler : str, optional
        Address of a Dask distributed scheduler; when given, the soils run there.
    progress : callable, optional
        ``progress(done, total)``: called with (0, soils to compute) first, then after each
        row is written.
    connect_timeout_s : float
        How long to try to reach the scheduler [s].

    Returns
    -------
    SweepReport

    Raises
    ------
    InputError
        Bad arguments, a file started with other arguments or being written by another sweep,
        an unreachable scheduler.
    """
    t_start = time.perf_counter()
    check_output_path(path, "-o")
    path = Path(path)
    settings = (settings if settings is not None else default_settings()).validate()
    soils = sample_soils(n_samples, ranges, seed, design)
    header = {
        "design": {"method": design, "seed": int(seed), "samples": int(n_samples),
                   "ranges": ranges.as_dict()},
        "settings": settings.as_dict(),
        "solver": solver_header(),
    }
    workers = (os.cpu_count() or 1) if workers is None else check_workers(workers)
    if not 0 < connect_timeout_s <= MAX_CONNECT_TIMEOUT_S:  # (also NaN)
        raise InputError(f"connect_timeout_s {connect_timeout_s:g}: expected more than 0 and "
                         f"at most {MAX_CONNECT_TIMEOUT_S:g} s", field="connect_timeout_s")
    with _locked(path):
        return _sweep_locked(path, header, soils, settings, compute, workers, scheduler,
                             progress, connect_timeout_s, t_start)


def _sweep_locked(path, header, soils, settings, compute, workers, scheduler, progress,
                  connect_timeout_s, t_start) -> SweepReport:
    done, notes = _prepare(path, header, soils)
    todo = [i for i in range(len(soils)) if i not in done]
    tasks = [(i, soils[i]) for i in todo]
    results = (dask_rows(tasks, settings, compute, scheduler, connect_timeout_s)
               if scheduler else local_rows(tasks, settings, compute, workers))
    solver_t, fit_t = [], []
    if progress is not None:
        progress(0, len(todo))
    fd = os.open(path, os.O_WRONLY | os.O_APPEND)
    try:
        with contextlib.closing(results):  # stops the pool or the client on any exit
            for k, row in enumerate(results, start=1):
                os.write(fd, format_row(row).encode("utf-8"))
                os.fsync(fd)
                done[row["index"]] = row["status"]
                if row["status"] != FAILED:
                    solver_t.append(float(row["solver_s"]))
                    fit_t.append(float(row["fit_s"]))
                if progress is not None:
                    progress(k, len(todo))
    finally:
        os.close(fd)
    complete = len(done) == len(soils)
    if complete:  # (also when an earlier run finished every row but not this step)
        rewrite_sorted(path)
    return SweepReport(
        path=str(path), total=len(soils), already_done=len(soils) - len(todo),
        computed=len(todo), failed=sum(1 for s in done.values() if s == FAILED),
        solver_s=float(np.mean(solver_t)) if solver_t else float("nan"),
        fit_s=float(np.mean(fit_t)) if fit_t else float("nan"),
        elapsed_s=time.perf_counter() - t_start, complete=complete, warnings=notes,
    )


@contextlib.contextmanager
def _locked(path: Path):
    """Hold an exclusive lock on ``.NAME.lock`` beside ``path``; refuse if another holds it."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no lock
        yield
        return
    lock = path.with_name(f".{path.name}.lock")
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise InputError(f"{path}: cannot create the lock file {lock} ({exc.strerror})") \
                from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise InputError(f"{path}: another clmfit dataset is writing this file now (it holds "
                             f"{lock}); wait for it to finish, or write to another file") from None
        try:  # the holder we waited for may have removed the file: lock the current one
            current = os.path.samestat(os.fstat(fd), os.stat(lock))
        except FileNotFoundError:
            current = False
        if current:
            break
        os.close(fd)
    try:
        yield
    finally:
        with contextlib.suppress(OSError):
            os.unlink(lock)
        os.close(fd)


def _prepare(path: Path, header: dict, soils) -> tuple[dict, tuple]:
    """Create the file with its header, or check an existing one.

    Returns {index: status} of the rows done and the warnings for the caller.
    """
    if not path.exists():
        with atomic_write(path, immediate=True) as fh:  # appended to row by row: on disk now
            fh.write(header_text(header))
        return {}, ()
    meta, columns, rows, tail = read_raw(path)
    version = str(meta.get(FORMAT_KEY))
    if version != FORMAT_VERSION:
        raise InputError(
            f"{path}: dataset format version {version}, this clmfit writes version "
            f"{FORMAT_VERSION} (adds the {RELEASED_MASS} column); cannot resume it: write to "
            "another file, or remove this one to recompute it"
        )
    for key in ("design", "settings"):
        old, new = meta.get(key) or {}, header[key]
        if old != new:
            raise InputError(f"{path}: this dataset was started with other arguments: "
                             f"{_differences(key, old, new)}; rerun with the file's values to "
                             "resume it, or write to another file")
    old_solver = {k: v for k, v in (meta.get("solver") or {}).items() if k != "versions"}
    new_solver = {k: v for k, v in header["solver"].items() if k != "versions"}
    if old_solver != new_solver:
        diff = sorted(k for k in set(old_solver) | set(new_solver)
                      if old_solver.get(k) != new_solver.get(k))
        raise InputError(f"{path}: this dataset was started with another fit (solver: "
                         f"{', '.join(diff)} not those of this clmfit); it cannot be resumed "
                         "here: write to another file")
    notes = []
    old_v = (meta.get("solver") or {}).get("versions") or {}
    new_v = header["solver"]["versions"]
    changed = [f"{k} {old_v.get(k)} -> {new_v.get(k)}" for k in sorted(new_v)
               if old_v.get(k) != new_v.get(k)]
    if changed and rows:
        notes.append(f"{path}: {len(rows)} row(s) were computed with other versions "
                     f"({', '.join(changed)}); the new rows may differ from them at the "
                     "solver's tolerance")
    if tuple(columns) != COLUMNS:
        raise InputError(f"{path}: columns are not those of a clmfit dataset version "
                         f"{FORMAT_VERSION}: expected {','.join(COLUMNS)}")
    if tail is not None:
        data = path.read_bytes()
        if tail.complete:  # a whole row that lost only its line end: give it back
            with open(path, "ab") as fh:
                fh.write(b"\n")
        else:  # an interrupted append: compute that soil again
            os.truncate(path, data.rfind(b"\n") + 1)
            notes.append(f"{path}: line {tail.lineno}: {tail.why}; removed it, that soil is "
                         "computed again")
    done = {}
    for lineno, rec in rows:
        try:
            i = int(rec["index"])
            soil = [float(rec[k]) for k in INPUT_NAMES]
        except (TypeError, ValueError):
            raise InputError(f"{path}: line {lineno}: malformed row") from None
        if not 0 <= i < len(soils) or not np.allclose(soil, soils[i], rtol=1e-12, atol=0):
            raise InputError(f"{path}: line {lineno}: soil {i} does not belong to this design")
        done.setdefault(i, rec["status"])
    return done, tuple(notes)


def _differences(key: str, old: dict, new: dict) -> str:
    """``--seed 0 in the file, 9 now; ...``: what differs between two header entries."""
    parts = []
    for k in sorted(set(old) | set(new)):
        a, b = old.get(k), new.get(k)
        if a == b:
            continue
        if k == "ranges" and isinstance(a, dict) and isinstance(b, dict):
            for name in INPUT_NAMES:
                if a.get(name) != b.get(name):
                    parts.append(f"{RANGE_OPTIONS[name]} {_show(a.get(name))} in the file, "
                                 f"{_show(b.get(name))} now")
        elif k in HEADER_OPTIONS:
            parts.append(f"{HEADER_OPTIONS[k]} {_show(a)} in the file, {_show(b)} now")
        else:
            parts.append(f"the soil model's {k} ({key}.{k}) differs from this clmfit's")
    return "; ".join(parts) or f"{key} missing"


def _show(v) -> str:
    if v is None:
        return "(not given)"
    if isinstance(v, list | tuple):
        return " ".join(_show(x) for x in v)
    return f"{v:g}" if isinstance(v, float) else str(v)

"""The training dataset: a space-filling sweep of soils, each through the soil solver and the fit.

A sweep draws ``n`` soils (E, ρ, ν, β) from a Latin hypercube or a scrambled Sobol sequence
(:func:`sample_soils`), computes for each the foundation spectra and the CLM calibration
(:func:`calibrate_soil`, replaceable by any function of the same signature) and appends one CSV
row per soil as soon as it is finished. The file (format ``clmfit-dataset: 2``)::

    # clmfit-dataset: 2
    # clmfit_version: 0.1.0
    # design: {"method": "lhs", "seed": 0, "samples": 600, "ranges": {...}}
    # settings: {"geometry": {...}, "freq_hz": [...], "fmax_hz": 100.0, ...}
    # solver: {"fit": "clmfit.fit.fit_clm", "constraints": [...], "versions": {...}, ...}
    index,E_pa,rho_kgm3,nu,beta_s,m_f,k_f,d_f,k_c,d_c,m_f_unc,rel_rms_p1,rel_rms_p2,status,...

``m_f_unc`` is the m_f of the same fit without the constraint m_f ≥ 0 (``fit_clm(...,
mass_nonnegative=False)``, same spectra): a smooth function of the soil, where m_f itself has
a kink at zero (m_f = max(0, m_f_unc), see :func:`clmfit.fit.fit_clm`). Version 1 files (no
``m_f_unc``, no ``solver`` line) are still read, but not resumed.

Restarted with the same arguments, a sweep computes only the soils missing from the file; a soil
whose computation raised is recorded with ``status`` ``failed`` and the error, and the sweep goes
on. When every soil is done the rows are rewritten in index order (atomically), so a resumed sweep
and an uninterrupted one give the same table (the timing columns aside).

Every row is written with its line end in one write, so a last line without one is the trace of an
interrupted write unless it is exactly what the writer writes: a resumed sweep removes it (with a
warning) and computes that soil again; :func:`read_dataset` refuses the file, naming the line.

While a sweep runs, it holds a lock (``fcntl.flock``) on the hidden file ``.NAME.lock`` beside
the output, and a second sweep on the same output is refused at once. The worker processes of a
local sweep die with the sweep: they are stopped when it ends in any way (error, Ctrl-C,
SIGTERM), and each exits by itself within a second if the sweep's process is killed (SIGKILL).

Limits: at most :data:`MAX_SAMPLES` soils per dataset (about :data:`SECONDS_PER_SOIL` s of one
core each with the default settings), at most :data:`MAX_WORKERS_PER_CPU` local workers per CPU,
a scheduler timeout of at most :data:`MAX_CONNECT_TIMEOUT_S`; seeds are integers >= 0.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import math
import os
import signal
import sys
import threading
import time
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from clmfit import __version__
from clmfit.checks import check_count
from clmfit.errors import InputError
from clmfit.fit import _CLM_CONSTRAINTS, DEFAULT_FMAX_HZ, MIN_BAND_FREQUENCIES, fit_clm
from clmfit.io.atomic import atomic_write, check_output_path
from clmfit.io.text import is_number, read_text
from clmfit.model import PARAMETER_NAMES
from clmfit.soil.properties import RANGES, check_property
from clmfit.surrogate.predictor import INPUT_NAMES, validate_soils

FORMAT_KEY = "clmfit-dataset"
FORMAT_VERSION = "2"
#: Versions :func:`read_dataset` reads (version 1 has no ``m_f_unc`` column).
READABLE_VERSIONS = ("1", "2")
DESIGNS = ("lhs", "sobol")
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
#: Most soils in one dataset.
MAX_SAMPLES = 100_000
#: One core's time per soil with the default settings [s], for the estimates (means over
#: datasets/training.csv, 600 soils, shared 2-core machine: soil solver 0.51 s, each of the two
#: fits 0.02 s, plus the start of the worker).
SECONDS_PER_SOIL = 0.6
#: Most local worker processes per CPU.
MAX_WORKERS_PER_CPU = 4
#: Longest wait for a Dask scheduler [s].
MAX_CONNECT_TIMEOUT_S = 600.0
#: The option that sets each range, for messages.
RANGE_OPTIONS = {"E_pa": "--E-range", "rho_kgm3": "--rho-range", "nu": "--nu-range",
                 "beta_s": "--beta-range"}
#: The option that sets each design or settings entry of the header, for messages.
HEADER_OPTIONS = {"method": "--design", "seed": "--seed", "samples": "--samples",
                  "fmin_hz": "--fit-fmin", "fmax_hz": "--fit-fmax"}


@dataclass(frozen=True)
class SoilRanges:
    """Bounds of the soil space sampled by a sweep, SI units.

    Defaults follow the paper's normalisation maxima: E 20–400 MPa, ρ 1400–2600 kg/m³,
    ν 0.20–0.45, β 1e-4–1.3e-3 s.
    """

    E_pa: tuple = (20e6, 400e6)
    rho_kgm3: tuple = (1400.0, 2600.0)
    nu: tuple = (0.20, 0.45)
    beta_s: tuple = (1e-4, 1.3e-3)

    def as_array(self) -> np.ndarray:
        """(4, 2) array of [low, high] per input, ordered as :data:`INPUT_NAMES`."""
        return np.array([getattr(self, k) for k in INPUT_NAMES], dtype=float)

    def as_dict(self) -> dict:
        """{input: [low, high]}."""
        return {k: [float(v) for v in getattr(self, k)] for k in INPUT_NAMES}

    def validate(self) -> SoilRanges:
        """Raise :class:`InputError` unless each end of each range is physical and low < high.

        Each end goes through :func:`clmfit.soil.properties.check_property` (refused outside
        the physical range, with the likely unit slip; a warning outside the typical range).
        """
        for name, (lo, hi) in zip(INPUT_NAMES, self.as_array(), strict=True):
            where = f"{RANGE_OPTIONS[name]} {lo:g} {hi:g}"
            for v in (lo, hi):
                check_property(name, float(v), where)
            if not lo < hi:
                unit = "" if RANGES[name].unit == "-" else f" [{RANGES[name].unit}]"
                raise InputError(f"{where}: the low end {lo:g} must be below the high end "
                                 f"{hi:g}{unit}")
        return self


def check_samples(n) -> int:
    """Return ``n`` if it is a number of soils clmfit computes (1 to :data:`MAX_SAMPLES`)."""
    if isinstance(n, bool) or not isinstance(n, int | np.integer):
        raise InputError(f"--samples {n!r}: expected a whole number of soils")
    n = int(n)
    if n < 1:
        raise InputError(f"--samples {n}: expected at least 1")
    if n > MAX_SAMPLES:
        raise InputError(f"--samples {n}: at most {MAX_SAMPLES} soils per dataset; this many "
                         f"would take about {duration_text(n * SECONDS_PER_SOIL)} of one core "
                         f"(~{SECONDS_PER_SOIL:g} s per soil)")
    return n


def check_seed(seed) -> int:
    """Return ``seed`` if it is an integer >= 0."""
    return check_count(seed, "--seed", 0)


def check_workers(workers) -> int:
    """Return ``workers`` if it is 1 to :data:`MAX_WORKERS_PER_CPU` processes per CPU."""
    cpus = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
        raise InputError(f"--workers {workers}: expected at least 1")
    if workers > MAX_WORKERS_PER_CPU * cpus:
        raise InputError(f"--workers {workers}: at most {MAX_WORKERS_PER_CPU * cpus} here "
                         f"({MAX_WORKERS_PER_CPU} per CPU, {cpus} CPU(s)); each worker holds a "
                         "soil solver (~100 MB), and more workers than cores only compete")
    return int(workers)


def estimate_seconds(n_soils: int, workers: int) -> float:
    """Rough wall time of ``n_soils`` soils on ``workers`` processes [s]."""
    return n_soils * SECONDS_PER_SOIL / max(1, min(int(workers), n_soils))


def duration_text(seconds: float) -> str:
    """``"40 s"``, ``"12 min"``, ``"3.5 h"`` or ``"12 days"`` for a time [s]."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 2 * 3600:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.3g} days"


def sample_soils(n: int, ranges: SoilRanges = SoilRanges(), seed: int = 0,
                 design: str = "lhs") -> np.ndarray:
    """A space-filling sample of soils.

    Parameters
    ----------
    n : int
        Number of soils.
    ranges : SoilRanges
        Bounds of each property; sampled uniformly between them.
    seed : int
        Seed of the scrambling.
    design : {"lhs", "sobol"}
        Latin hypercube (scipy.stats.qmc.LatinHypercube) or scrambled Sobol (first n points).

    Returns
    -------
    numpy.ndarray, shape (n, 4)
        E [Pa], ρ [kg/m³], ν [-], β [s].
    """
    n = check_samples(n)
    ranges.validate()
    rng = np.random.default_rng(check_seed(seed))
    if design == "lhs":
        u = qmc_engine("LatinHypercube", rng).random(int(n))
    elif design == "sobol":
        with warnings.catch_warnings():  # the balance warning for n not a power of 2
            warnings.simplefilter("ignore", UserWarning)
            u = qmc_engine("Sobol", rng, scramble=True).random(int(n))
    else:
        raise InputError(f"design {design!r}: expected one of {', '.join(DESIGNS)}")
    r = ranges.as_array()
    return r[:, 0] + u * (r[:, 1] - r[:, 0])


def qmc_engine(name: str, rng, d: int = 4, **kwargs):
    """A ``scipy.stats.qmc`` engine seeded by a Generator (``rng=`` since SciPy 1.15, ``seed=``
    before)."""
    from scipy.stats import qmc

    cls = getattr(qmc, name)
    try:
        return cls(d=d, rng=rng, **kwargs)
    except TypeError:  # SciPy < 1.15
        return cls(d=d, seed=rng, **kwargs)


@dataclass(frozen=True)
class SweepSettings:
    """What each soil goes through: the soil model's geometry and frequencies, and the fit band.

    Attributes
    ----------
    geometry : dict
        ``dataclasses.asdict`` of the foundation geometry of the soil solver.
    freq_hz : tuple of float
        Frequencies of the spectra [Hz].
    fmin_hz, fmax_hz : float or None
        Band of the calibration [Hz] (None: from the lowest frequency).
    weighting : str
        Weighting of the calibration (see :func:`clmfit.fit.fit_clm`).
    model : str
        Name of the function that computes the spectra.
    """

    geometry: dict = field(default_factory=dict)
    freq_hz: tuple = ()
    fmin_hz: float | None = None
    fmax_hz: float = DEFAULT_FMAX_HZ
    weighting: str = "relative"
    model: str = "clmfit.soil.foundation_spectra"

    def as_dict(self) -> dict:
        """JSON-ready dict."""
        d = asdict(self)
        d["freq_hz"] = [float(f) for f in self.freq_hz]
        return d

    def validate(self) -> SweepSettings:
        """Raise :class:`InputError` unless the calibration band is a band of the frequencies.

        ``fmin_hz`` (if given) and ``fmax_hz`` must be finite, 0 <= fmin < fmax, and the band
        must hold at least :data:`clmfit.fit.MIN_BAND_FREQUENCIES` of ``freq_hz``.
        """
        fmin, fmax = self.fmin_hz, self.fmax_hz
        for option, v in (("--fit-fmin", fmin), ("--fit-fmax", fmax)):
            if v is None and option == "--fit-fmin":
                continue
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) \
                    or v < 0:
                raise InputError(f"{option} {v}: expected a finite frequency >= 0 [Hz]")
        if fmax <= 0:
            raise InputError(f"--fit-fmax {fmax:g}: expected a frequency above 0 Hz")
        if fmin is not None and fmin >= fmax:
            raise InputError(f"--fit-fmin {fmin:g} --fit-fmax {fmax:g}: the calibration band's "
                             "low end must be below its high end [Hz]")
        f = np.asarray(self.freq_hz, dtype=float)
        inside = int(((f >= (-np.inf if fmin is None else fmin)) & (f <= fmax)).sum())
        if inside < MIN_BAND_FREQUENCIES:
            lo = "" if fmin is None else f"--fit-fmin {fmin:g} "
            span = f" ({f.min():g}–{f.max():g} Hz)" if f.size else ""
            raise InputError(f"{lo}--fit-fmax {fmax:g}: the calibration band holds {inside} of "
                             f"the soil model's {f.size} frequencies{span}, expected at least "
                             f"{MIN_BAND_FREQUENCIES}")
        return self


def default_settings(fmin_hz=None, fmax_hz=DEFAULT_FMAX_HZ, weighting="relative") -> SweepSettings:
    """Settings of ``clmfit soil``'s defaults: ``FoundationGeometry()``, ``DEFAULT_FREQ_HZ``."""
    try:
        from clmfit.soil import DEFAULT_FREQ_HZ, FoundationGeometry
    except ImportError as exc:  # pragma: no cover - only before the soil solver exists
        raise InputError(f"the soil solver is not available in this installation ({exc})") from None
    return SweepSettings(
        geometry=asdict(FoundationGeometry()),
        freq_hz=tuple(float(f) for f in np.asarray(DEFAULT_FREQ_HZ, dtype=float)),
        fmin_hz=fmin_hz, fmax_hz=float(fmax_hz), weighting=weighting,
        model="clmfit.soil.foundation_spectra",
    )


def soil_spectra(soil, settings: SweepSettings):
    """Foundation spectra of a homogeneous soil with the soil solver of :mod:`clmfit.soil`.

    Parameters
    ----------
    soil : sequence of 4 floats
        E [Pa], ρ [kg/m³], ν [-], β [s].
    settings : SweepSettings
    """
    from clmfit.soil import FoundationGeometry, SoilProfile, foundation_spectra

    E, rho, nu, beta = (float(v) for v in soil)
    return foundation_spectra(
        SoilProfile.homogeneous(E, rho, nu, beta), FoundationGeometry(**settings.geometry),
        np.asarray(settings.freq_hz, dtype=float),
    )


def calibrate_soil(soil, settings: SweepSettings, spectra_fn=soil_spectra) -> dict:
    """Spectra and calibration of one soil: one dataset row (without index and inputs).

    Parameters
    ----------
    soil : sequence of 4 floats
        E [Pa], ρ [kg/m³], ν [-], β [s].
    settings : SweepSettings
    spectra_fn : callable
        ``spectra_fn(soil, settings) -> Spectra``; the soil solver by default.

    Returns
    -------
    dict
        The five parameters [SI], ``m_f_unc`` (m_f of the fit without m_f ≥ 0) [kg], misfits,
        fit status, active constraints, solver, and the time spent in the spectra
        (``solver_s``) and in the (constrained) fit (``fit_s``) [s].
    """
    t0 = time.perf_counter()
    spectra = spectra_fn(soil, settings)
    t1 = time.perf_counter()
    res = fit_clm(spectra, settings.fmin_hz, settings.fmax_hz, settings.weighting)
    t2 = time.perf_counter()
    released = fit_clm(spectra, settings.fmin_hz, settings.fmax_hz, settings.weighting,
                       mass_nonnegative=False)
    row = res.parameters.as_dict()
    row[RELEASED_MASS] = released.parameters.m_f
    row.update(
        rel_rms_p1=res.rel_rms_p1, rel_rms_p2=res.rel_rms_p2, status=res.status,
        active_constraints=";".join(res.active_constraints), solver=res.solver,
        solver_s=t1 - t0, fit_s=t2 - t1, error="",
    )
    return row


def solver_header() -> dict:
    """What computes the result columns, for the dataset header.

    ``method`` and ``constraints`` must match for a sweep to resume; ``versions`` (of clmfit,
    cvxpy, Clarabel, NumPy, SciPy) are compared too, but a difference only warns: a solver
    update changes the answers at the solver's tolerance, not the problem solved.
    """
    from importlib import metadata

    from clmfit.lsq import DEFAULT_SOLVERS

    versions = {"clmfit": __version__}
    for pkg in ("cvxpy", "clarabel", "numpy", "scipy"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    return {
        "method": ("clmfit.fit.fit_clm: linear least squares on Re/Im of P1, P2; cvxpy, "
                   "solvers in order " + ", ".join(DEFAULT_SOLVERS)
                   + "; active-set polish"),
        "constraints": [name for name, _ in _CLM_CONSTRAINTS],
        RELEASED_MASS: "m_f of the same fit without m_f >= 0 (mass_nonnegative=False)",
        "versions": versions,
    }


def run_one(index: int, soil, settings: SweepSettings, compute=calibrate_soil) -> dict:
    """One complete row for soil ``index``; an exception becomes a ``failed`` row."""
    row = {"index": int(index), **dict(zip(INPUT_NAMES, map(float, soil), strict=True))}
    try:
        row.update(compute(tuple(map(float, soil)), settings))
    except Exception as exc:
        msg = " ".join(f"{type(exc).__name__}: {exc}".split())
        row.update(dict.fromkeys(RESULT_COLUMNS, ""), status=FAILED, error=msg)
    return row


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
    ranges: SoilRanges = SoilRanges(),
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
        raise InputError(f"--scheduler-timeout {connect_timeout_s:g}: expected more than 0 and "
                         f"at most {MAX_CONNECT_TIMEOUT_S:g} s")
    with _locked(path):
        return _sweep_locked(path, header, soils, settings, compute, workers, scheduler,
                             progress, connect_timeout_s, t_start)


def _sweep_locked(path, header, soils, settings, compute, workers, scheduler, progress,
                  connect_timeout_s, t_start) -> SweepReport:
    done, notes = _prepare(path, header, soils)
    todo = [i for i in range(len(soils)) if i not in done]
    tasks = [(i, soils[i]) for i in todo]
    results = (_dask_rows(tasks, settings, compute, scheduler, connect_timeout_s)
               if scheduler else _local_rows(tasks, settings, compute, workers))
    solver_t, fit_t = [], []
    if progress is not None:
        progress(0, len(todo))
    fd = os.open(path, os.O_WRONLY | os.O_APPEND)
    try:
        with contextlib.closing(results):  # stops the pool or the client on any exit
            for k, row in enumerate(results, start=1):
                os.write(fd, _format_row(row).encode("utf-8"))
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
        _rewrite_sorted(path)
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


def _local_rows(tasks, settings, compute, workers):
    if workers == 1 or len(tasks) <= 1:
        for i, soil in tasks:
            yield run_one(i, soil, settings, compute)
        return
    import multiprocessing

    pool = multiprocessing.Pool(min(workers, len(tasks)), initializer=_init_worker,
                                initargs=(os.getpid(),))
    finished = False
    try:
        yield from pool.imap_unordered(_run_task, [(i, soil, settings, compute)
                                                   for i, soil in tasks])
        finished = True
    finally:  # on any other exit (error, Ctrl-C, SIGTERM, generator closed): stop the workers
        if finished:
            pool.close()
        else:
            pool.terminate()
        pool.join()


def _run_task(task) -> dict:
    return run_one(*task)


#: How often a worker checks that the sweep's process is still there [s].
_PARENT_POLL_S = 0.5


def _init_worker(parent: int):
    """Worker initialiser: die with the sweep, leave signals to it, one BLAS thread each.

    SIGINT (Ctrl-C reaches the whole process group) is ignored and SIGTERM kills at once: the
    sweep's process handles both and stops the workers itself. If that process is killed
    outright, Linux's parent-death signal ends the worker; elsewhere (and as a fallback) a thread
    sees the worker orphaned within :data:`_PARENT_POLL_S` and exits. ``parent`` is the sweep's
    process id, taken before the fork: a worker whose parent is already gone exits at once.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _parent_death_signal()
    if os.getppid() != parent:  # the sweep died before the signal was set (or while forking)
        os._exit(1)
    threading.Thread(target=_exit_when_orphaned, args=(parent,), daemon=True).start()
    from clmfit.surrogate.mlp import single_threaded_blas

    single_threaded_blas().__enter__()


def _parent_death_signal() -> None:
    """Ask Linux for SIGKILL when the parent process dies (prctl PR_SET_PDEATHSIG)."""
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # 1 = PR_SET_PDEATHSIG


def _exit_when_orphaned(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(_PARENT_POLL_S)
    os._exit(1)


def _run_task_one_blas_thread(task) -> dict:
    """:func:`run_one` as on a local worker: BLAS held to one thread (the soil's matrices are
    small; more threads only contend) and glibc's allocator as numpy expects it
    (:func:`_numpy_friendly_malloc`)."""
    from clmfit.surrogate.mlp import single_threaded_blas

    with single_threaded_blas(), _numpy_friendly_malloc():
        return run_one(*task)


#: glibc's mallopt parameters, and the thresholds used while a soil runs on a Dask worker [bytes].
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
_SOIL_MMAP_THRESHOLD, _SOIL_TRIM_THRESHOLD = 32 * 2**20, 256 * 2**20


@contextlib.contextmanager
def _numpy_friendly_malloc():
    """Undo, while a soil runs, the small trim threshold Dask's nanny gives its workers.

    Dask starts workers with ``MALLOC_TRIM_THRESHOLD_=65536``, which also fixes glibc's mmap
    threshold at 128 KiB: every numpy temporary above that is then mapped and unmapped afresh,
    and the soil solver runs about twice as slowly as in a local worker (measured). The
    thresholds are raised for the soil and the worker's trim threshold is put back after it,
    with the memory returned to the system.
    """
    trim = os.environ.get("MALLOC_TRIM_THRESHOLD_")
    if not trim or not trim.isdigit() or not sys.platform.startswith("linux"):
        yield
        return
    import ctypes

    try:
        libc = ctypes.CDLL(None)
        libc.mallopt(_M_MMAP_THRESHOLD, _SOIL_MMAP_THRESHOLD)
        libc.mallopt(_M_TRIM_THRESHOLD, _SOIL_TRIM_THRESHOLD)
    except (OSError, AttributeError):
        yield
        return
    try:
        yield
    finally:
        libc.mallopt(_M_TRIM_THRESHOLD, int(trim))
        libc.mallopt(_M_MMAP_THRESHOLD, 128 * 1024)
        libc.malloc_trim(0)


def _dask_rows(tasks, settings, compute, scheduler, timeout_s):
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise InputError(
            "--scheduler needs dask.distributed; install it with pip install 'clmfit[dask]'"
        ) from None
    try:
        client = Client(scheduler, timeout=f"{timeout_s}s")
    except (OSError, TimeoutError, ValueError) as exc:
        msg = " ".join(str(exc).split())[:200]
        raise InputError(
            f"--scheduler {scheduler}: cannot reach the Dask scheduler ({msg})"
        ) from None
    try:
        futures = [client.submit(_run_task_one_blas_thread, (i, soil, settings, compute),
                                 pure=False) for i, soil in tasks]
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        client.close()


def _prepare(path: Path, header: dict, soils) -> tuple[dict, tuple]:
    """Create the file with its header, or check an existing one.

    Returns {index: status} of the rows done and the warnings for the caller.
    """
    if not path.exists():
        with atomic_write(path, immediate=True) as fh:  # appended to row by row: on disk now
            fh.write(_header_text(header))
        return {}, ()
    meta, columns, rows, tail = _read_raw(path)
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


def _header_text(header: dict) -> str:
    lines = [f"# {FORMAT_KEY}: {FORMAT_VERSION}", f"# clmfit_version: {__version__}"]
    lines += [f"# {k}: {json.dumps(v, separators=(',', ':'))}" for k, v in header.items()]
    return "\n".join(lines) + "\n" + ",".join(COLUMNS) + "\n"


def _format_row(row: dict) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow([_cell(row.get(c, "")) for c in COLUMNS])
    return buf.getvalue()


def _cell(v):
    if isinstance(v, float | np.floating):
        return repr(float(v))
    return v


@dataclass(frozen=True)
class _Tail:
    """The last data line of a file that does not end with a line end."""

    lineno: int
    complete: bool
    why: str = ""


def _read_raw(path: Path):
    """Header metadata, column names, [(line, record)] and the unterminated last line, if any.

    A last data line without its line end is a row (in the records) when it is complete: the
    right number of fields and, in a clmfit dataset, exactly what the writer writes. Otherwise
    it is left out of the records and described in the returned :class:`_Tail`.
    """
    text = read_text(path, "a clmfit dataset CSV")
    lines = text.split("\n")
    unterminated = bool(text) and not text.endswith("\n")
    meta, columns, rows, tail = {}, None, [], None
    for lineno, line in enumerate(lines, start=1):
        line = line.removesuffix("\r")
        if not line.strip():
            continue
        if line.startswith("#"):
            if columns is None and ":" in line:
                key, value = line.lstrip("#").split(":", 1)
                value = value.strip()
                try:
                    meta[key.strip()] = json.loads(value)
                except json.JSONDecodeError:
                    meta[key.strip()] = value
            continue
        fields = next(csv.reader([line]), [])
        if columns is None:
            columns = [f.strip() for f in fields]
            continue
        last = unterminated and lineno == len(lines)
        if len(fields) != len(columns):
            if last:
                tail = _Tail(lineno, False, f"the last row is cut short (no line end, "
                                            f"{len(fields)} of {len(columns)} fields)")
                continue
            raise InputError(f"{path}: line {lineno}: {len(fields)} fields, expected "
                             f"{len(columns)}")
        rec = dict(zip(columns, fields, strict=True))
        if last:
            whole = FORMAT_KEY not in meta or _as_written(rec, line)
            tail = _Tail(lineno, whole, "" if whole else
                         "the last row is cut short (no line end, and its values are not "
                         "what clmfit writes)")
            if not whole:
                continue
        rows.append((lineno, rec))
    if columns is None:
        raise InputError(f"{path}: empty file, expected a header line starting "
                         f"'{','.join(COLUMNS[:5])}'")
    return meta, columns, rows, tail


def _as_written(rec: dict, line: str) -> bool:
    """Whether ``line`` is exactly the line the writer writes for the row ``rec``."""
    if tuple(rec) != COLUMNS:
        return False
    try:
        row = {c: (int(v) if c == "index" else float(v) if c in FLOAT_COLUMNS and v else v)
               for c, v in rec.items()}
    except ValueError:
        return False
    return _format_row(row) == line + "\n"


def _rewrite_sorted(path: Path) -> None:
    """Rewrite the rows in index order (first row of each index kept), atomically."""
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
    """

    soils: np.ndarray
    parameters: np.ndarray
    index: np.ndarray
    n_failed: int
    header: dict
    sha256: str
    path: str
    m_f_unc: np.ndarray | None = None


def read_dataset(path) -> Dataset:
    """Read a dataset CSV (a sweep's, or any CSV with the input and parameter columns).

    The ``m_f_unc`` column is read when present (it is optional: version 1 datasets lack it).
    A row with the wrong number of fields is refused, naming its line; so is a last line
    without its line end unless it is a whole row (in a clmfit dataset: exactly what the writer
    writes; in another CSV, the right number of fields).

    Raises
    ------
    InputError
        Missing columns, malformed numbers, a row cut short, no successful row, non-physical
        soils.
    """
    path = Path(path)
    meta, columns, rows, tail = _read_raw(path)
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
    soils, params, index, failed = [], [], [], 0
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
        index.append(int(rec["index"]) if rec.get("index", "").strip() else k)
    if not soils:
        raise InputError(f"{path}: no successful rows ({failed} failed); nothing to train on")
    S = validate_soils(np.array(soils), str(path))
    P = np.array(params)
    return Dataset(
        soils=S, parameters=P[:, :5], index=np.array(index), n_failed=failed,
        header=meta, sha256=hashlib.sha256(path.read_bytes()).hexdigest(), path=str(path),
        m_f_unc=P[:, 5] if P.shape[1] > 5 else None,
    )



"""Where the soils of a sweep run: local worker processes, or a Dask distributed cluster.

Both yield the rows of :func:`clmfit.surrogate.sweep.run_one` as they finish. The local workers
die with the sweep: they are stopped when it ends in any way (error, Ctrl-C, SIGTERM), and each
exits by itself within a second if the sweep's process is killed (SIGKILL).
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time

from clmfit.errors import InputError
from clmfit.surrogate.sweep import run_one


def local_rows(tasks, settings, compute, workers):
    """The rows of ``tasks`` computed here, in a pool of ``workers`` processes when more than one.

    Parameters
    ----------
    tasks : sequence of (int, sequence of float)
        Index and soil (E [Pa], ρ [kg/m³], ν [-], β [s]) of each row to compute.
    settings : SweepSettings
        What each soil goes through.
    compute : callable
        ``compute(soil, settings) -> dict``, e.g. :func:`clmfit.surrogate.sweep.calibrate_soil`.
    workers : int
        Local processes (1: in this process).

    Yields
    ------
    dict
        Each row, in the order they finish.
    """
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
    from clmfit.threads import single_threaded_blas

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


def run_task_one_blas_thread(task) -> dict:
    """:func:`run_one` as on a local worker: BLAS held to one thread (the soil's matrices are
    small; more threads only contend) and glibc's allocator as numpy expects it
    (:func:`_numpy_friendly_malloc`).

    Parameters
    ----------
    task : tuple
        The arguments of :func:`run_one`: index, soil, settings and compute.

    Returns
    -------
    dict
        The dataset row.
    """
    from clmfit.threads import single_threaded_blas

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


def dask_rows(tasks, settings, compute, scheduler, timeout_s):
    """The rows of ``tasks`` computed on a Dask cluster, one BLAS thread per task.

    Parameters
    ----------
    tasks : sequence of (int, sequence of float)
        Index and soil (E [Pa], ρ [kg/m³], ν [-], β [s]) of each row to compute.
    settings : SweepSettings
        What each soil goes through.
    compute : callable
        ``compute(soil, settings) -> dict``, e.g. :func:`clmfit.surrogate.sweep.calibrate_soil`.
    scheduler : str
        Address of the Dask scheduler.
    timeout_s : float
        How long to wait for the scheduler [s].

    Yields
    ------
    dict
        Each row, in the order they finish.
    """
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
        futures = [client.submit(run_task_one_blas_thread, (i, soil, settings, compute),
                                 pure=False) for i, soil in tasks]
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        client.close()

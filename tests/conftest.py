"""Shared fixtures: exact spectra of CLM chains, computed independently of the fit code; the
time-stepping kernels compiled once for the session (:func:`pytest_configure`), and the order
the modules are dealt to the pytest-xdist workers in."""

import os

import numpy as np
import pytest

from clmfit.model import CLMParameters, chain_stiffness
from clmfit.spectra import Spectra

#: Environment variable: the file the kernels' compile process (tests/precompile.py) writes
#: when it ends; set by the pytest-xdist controller for its workers.
KERNELS_DONE_ENV = "CLMFIT_TEST_KERNELS_DONE"
#: Longest wait of a worker for that process [s] (then its test runs and compiles what it needs).
KERNELS_WAIT_S = 600.0
#: Modules whose tests do not step (no time-domain run, in this process or in one it starts;
#: recorded in a run of the suite that logged each call of ``kernels.jit`` and each process
#: started), the longest first: with pytest-xdist one worker runs them while
#: tests/precompile.py compiles the kernels; the other tests wait for it
#: (:func:`wait_for_kernels`). A module listed here that came to step would compile the
#: kernels itself beside that process: slower, not wrong.
KERNEL_FREE = ("test_chains.py", "test_fit_exact.py", "test_receptance.py",
               "test_cli_soil_footprint.py", "test_report_critical.py", "test_transfer.py",
               "test_report_layout.py", "test_report_chains.py",
               "test_chains_receptance_valid.py", "test_transfer_layered.py",
               "test_extended_receptance.py")


def _xdist_workers(config) -> bool:
    """Whether this process is a pytest-xdist controller that will start workers."""
    try:
        n = config.getoption("numprocesses")
    except ValueError:  # -p no:xdist
        return False
    return bool(n) and config.getoption("dist") != "no"


def pytest_configure(config):
    """The time-stepping kernels compiled into numba's cache (or loaded) once for the session
    (tests/precompile.py): otherwise every process that steps first compiles them itself, 20 s
    of CPU each (each pytest-xdist worker, and each process a test starts that steps).

    With pytest-xdist the controller starts that compile in a process of its own and goes on:
    the workers start and collect beside it, and one of them (:data:`EARLY_WORKER`) runs the
    modules of :data:`KERNEL_FREE` (the compile keeps about 1.2 of two cores busy for 23 s on a
    cold cache); the other tests wait for it. The workers find the cache it filled. Without
    pytest-xdist it compiles here, first.
    """
    if hasattr(config, "workerinput"):  # a pytest-xdist worker: its controller started it
        return
    import precompile

    if not _xdist_workers(config):
        precompile.compile_kernels()
        return
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    folder = Path(tempfile.mkdtemp(prefix="clmfit-kernels-"))
    done = folder / "done"
    log = (folder / "log").open("w+", encoding="utf-8")
    config._clmfit_kernels = (subprocess.Popen(
        [sys.executable, precompile.__file__, str(done)], stdout=log, stderr=log), log, folder)
    os.environ[KERNELS_DONE_ENV] = str(done)  # the workers, started after this, inherit it


def pytest_unconfigure(config):
    """The controller waits for the kernels' compile (a short session may end before it) and
    prints what it said if it failed."""
    started = getattr(config, "_clmfit_kernels", None)
    if started is None:
        return
    import shutil
    import sys

    proc, log, folder = started
    if proc.wait() != 0:
        log.seek(0)
        print(f"tests/precompile.py failed:\n{log.read()}", file=sys.stderr)
    log.close()
    os.environ.pop(KERNELS_DONE_ENV, None)
    shutil.rmtree(folder, ignore_errors=True)


def wait_for_kernels() -> None:
    """In a pytest-xdist worker: wait until tests/precompile.py has ended (at most
    :data:`KERNELS_WAIT_S`); elsewhere return at once."""
    import time

    done = os.environ.get(KERNELS_DONE_ENV)
    if not done:
        return
    end = time.monotonic() + KERNELS_WAIT_S
    while not os.path.exists(done) and time.monotonic() < end:
        time.sleep(0.05)
    os.environ.pop(KERNELS_DONE_ENV)  # once is enough (nor do its subprocesses wait)


#: The pytest-xdist worker that runs the modules of :data:`KERNEL_FREE` while the kernels
#: compile; the others wait for the compile before their first test. The compile keeps about
#: 1.2 of two cores busy: one worker fills the rest; two would slow the compile and its helper
#: process (whose kernels the compile waits for only so long, compile_helper.WAIT_S, before
#: compiling them itself: a note test_compile_helper.py reads then calls them stale).
EARLY_WORKER = "gw0"


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    """Before the fixtures of a test: the kernels compiled, unless the test is one of
    :data:`KERNEL_FREE`'s and this the :data:`EARLY_WORKER`."""
    if item.path.name not in KERNEL_FREE or os.environ.get("PYTEST_XDIST_WORKER") != EARLY_WORKER:
        wait_for_kernels()


def plain_kernel(name):
    """Kernel ``name`` of :mod:`clmfit.run.kernels` as plain Python, calling the other kernels
    as plain Python too (numba's compiled kernels cannot be called from Python, see
    ``kernels.ENTRY``).

    For the tests that check a kernel's arithmetic against an independent solve: the same
    source lines as the compiled kernel, without compiling a copy of it for the test
    (``kernels.python_kernel`` does, uncached: 5-7 s of CPU a kernel). That the compiled step
    computes what this code does is the claim of the compiled-against-reference tests
    (test_simulate_fast.py, test_condensed_solve.py), which step with the cached kernels.
    """
    import types

    from clmfit.run import kernels

    space = dict(vars(kernels))
    for kernel in kernels._KERNELS:
        f = getattr(kernels, kernel)
        f = getattr(f, "py_func", f)  # the dispatcher's function once kernels.jit() has run
        space[kernel] = types.FunctionType(f.__code__, space, kernel, f.__defaults__,
                                           f.__closure__)
    return space[name]


TABLE1 = CLMParameters(m_f=146.78, k_f=36.24e6, d_f=73.56e3, k_c=12.43e6, d_c=-8.25e3)
#: Two further stable, passive sets with d_c < 0 (a stiffer and a softer soil).
OTHER_SETS = (
    CLMParameters(m_f=60.0, k_f=95.0e6, d_f=180.0e3, k_c=40.0e6, d_c=-30.0e3),
    CLMParameters(m_f=230.0, k_f=12.0e6, d_f=35.0e3, k_c=3.0e6, d_c=-2.0e3),
)


def chain_spectra_by_quadrature(params, freq_hz, n, spacing=0.6, n_theta=4096):
    """X_j of an infinite CLM chain by the trapezoidal rule over the chain wavenumber θ.

    X_j = (1/2π) ∫ e^{ijθ} / P(θ) dθ. The integrand is smooth and 2π-periodic, so the
    trapezoidal rule converges geometrically; with 4096 points the aliasing error is of the
    order of |r|^4096 (r the decay ratio of the chain, |r| < 1), far below round-off.
    """
    theta = 2 * np.pi * np.arange(n_theta) / n_theta - np.pi
    omega = 2 * np.pi * np.asarray(freq_hz)[:, None]
    inv = 1.0 / chain_stiffness(params, omega, theta[None, :])
    j = np.arange(-n, n + 1)
    X = inv @ np.exp(1j * np.outer(theta, j)) / n_theta
    return Spectra(np.asarray(freq_hz, float), j, X, spacing, source="chain")


@pytest.fixture
def table1_spectra():
    return chain_spectra_by_quadrature(TABLE1, np.arange(1.0, 101.0), n=40)


#: What :func:`no_pdf` writes in place of a report's PDF (a PDF header, then what it is).
NO_PDF = b"%PDF-1.4\n% placeholder of tests/conftest.py no_pdf: the test reads only the HTML\n"


@pytest.fixture
def no_pdf(monkeypatch):
    """Reports written in this test get :data:`NO_PDF` for their PDF instead of rendering it.

    For the tests whose claim is on a report's HTML, its warnings or its files, never on its
    PDF: rendering the PDF (matplotlib laying out every page's text) is two thirds of a
    report's CPU time. ``write_report`` still writes both files, atomically, as it does; the
    PDF's own tests (its pages, its text: test_report*.py, test_report_chain.py) render it.
    """
    import clmfit.report.pdf

    def placeholder(doc, fh):
        fh.write(NO_PDF)
        return 1

    monkeypatch.setattr(clmfit.report.pdf, "render_pdf", placeholder)


def table_lines(text):
    """Lines of a clmfit CSV without its ``#`` comment lines (provenance, the sets that ran)."""
    return [line for line in text.splitlines() if not line.startswith("#")]


#: The modules of the longest CPU time that step, the longest first (their fixtures run the
#: example scripts, regenerate the shipped reports; measured on the suite of 3357 tests).
LONGEST_STEPPING = ("test_examples.py", "test_report_chain.py", "test_report_hardening.py",
                    "test_timoshenko.py", "test_extended_report.py", "test_moving_load.py",
                    "test_report.py", "test_provenance.py", "test_extended_time.py",
                    "test_track_spectra.py", "test_track_length.py", "test_kernel_cache.py")
#: The order of the modules dealt first. With ``--dist loadscope --no-loadscope-reorder``
#: pytest-xdist deals the modules to its workers in the order collected, each to the first
#: worker free: those of :data:`KERNEL_FREE` first (the longest first: they keep the workers
#: busy while the kernels compile), then the long ones that step, so that no worker starts a
#: long module when the other is nearly done (the wall time is the later worker's finish);
#: the many short modules after them fill in.
LONGEST_FIRST = KERNEL_FREE + LONGEST_STEPPING


#: Module fixtures of 30 s of CPU or more: the tests that take them are marked ``slow``
#: (the example scripts of test_examples.py; the shipped reports regenerated in
#: test_report_chain.py).
SLOW_FIXTURES = ("runs", "regenerated")


def pytest_collection_modifyitems(items):
    """Collect the modules of :data:`LONGEST_FIRST` first, in its order; the others after them
    in their own order (a stable sort: the tests of a module keep theirs). The tests that take
    a fixture of :data:`SLOW_FIXTURES` are marked ``slow``."""
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))
    for item in items:
        if set(getattr(item, "fixturenames", ())) & set(SLOW_FIXTURES):
            item.add_marker(pytest.mark.slow)

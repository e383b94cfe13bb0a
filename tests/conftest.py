"""Shared fixtures: exact spectra of CLM chains, computed independently of the fit code; and
the time-stepping kernels compiled once before the tests start (:func:`pytest_configure`)."""

import numpy as np
import pytest

from clmfit.model import CLMParameters, chain_stiffness
from clmfit.spectra import Spectra


def pytest_configure(config):
    """Compile the time-stepping kernels into numba's cache (or load them) once, before any
    test runs: otherwise every process that steps first compiles them itself, 20 s of CPU each
    (each pytest-xdist worker, and each of the example scripts ``tests/test_examples.py``
    starts at once, which then run past their timeout on a busy machine). Runs of 10 cm on
    ten sleepers, one for each variant of the step kernel the suite takes (the recorded
    variants of :mod:`clmfit.run.kernel_signatures`: the CLM, the condensed ``clm-extended``
    and the ``clm-chains`` track); the xdist workers find the cache their controller filled.
    With only the CLM's compiled here, the report chain's fixture (test_report_chain.py) and
    an example runner compiled the ``clm-extended`` variant side by side, each with its own
    compile helper, on a machine whose two cores the suite already keeps busy.
    """
    if hasattr(config, "workerinput"):  # a pytest-xdist worker: its controller did it
        return
    from pathlib import Path

    import clmfit
    from clmfit.run.fe import assemble_track
    from clmfit.run.integrate import integrate
    from clmfit.run.vehicle import VehicleParameters
    from clmfit.track.parameters import TrackParameters
    from clmfit.track.soil_scaling import TABLE1_MANUAL

    data = Path(__file__).resolve().parents[1] / "datasets"
    extended = clmfit.fit_clm_extended(clmfit.load_spectra(data / "table1_soil.csv")).model
    # clm-chains before clm-extended: the other way round, the chains' step compiles with a
    # _band_sweeps signature that its recorded plan (each variant recorded in a process of its
    # own) does not hold, and the note the helper leaves (compile_helper.REPORT, checked by
    # test_compile_helper.py) calls it stale
    for foundation, soil in (("clm", TABLE1_MANUAL),
                             ("clm-chains", clmfit.load_chains(data / "chains_soft.json")),
                             ("clm-extended", extended)):
        fe = assemble_track(TrackParameters(), foundation, soil, 10, 1)
        integrate(fe, VehicleParameters(), 20.0, 1e-4, 1.0, 1.1)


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


#: The modules of the longest CPU time, the longest first (their fixtures run the example
#: scripts, regenerate the shipped reports, fit the chains; measured on the suite of 3212
#: tests). With ``--dist loadscope --no-loadscope-reorder`` pytest-xdist deals the modules to
#: its workers in the order collected: these first, so that no worker starts a long module
#: when the other is nearly done (the wall time is the later worker's finish); the many short
#: modules after them fill in.
LONGEST_FIRST = ("test_examples.py", "test_report_chain.py", "test_report_hardening.py",
                 "test_extended_report.py", "test_chains.py", "test_condensed_solve.py",
                 "test_cli_soil_footprint.py", "test_dispersion.py", "test_kernel_cache.py",
                 "test_timoshenko.py", "test_provenance.py", "test_fit_exact.py")


def pytest_collection_modifyitems(items):
    """Collect the modules of :data:`LONGEST_FIRST` first, in its order; the others after them
    in their own order (a stable sort: the tests of a module keep theirs)."""
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))

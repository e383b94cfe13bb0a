"""Compile the time-stepping kernels the suite takes into numba's cache (or load them): runs of
10 cm on ten sleepers, one for each variant of the step kernel (the recorded variants of
:mod:`clmfit.run.kernel_signatures`: the CLM, the condensed ``clm-extended`` and the
``clm-chains`` track).

``python tests/precompile.py DONE``: what tests/conftest.py starts beside the pytest-xdist
workers; it writes its exit status into the file DONE when it ends (also after an error), which
the workers wait for before a test that may step (conftest.wait_for_kernels). Without
pytest-xdist, conftest calls :func:`compile_kernels` in its own process.
"""

from __future__ import annotations

import os
import sys
import traceback
from pathlib import Path

DATA = Path(__file__).resolve().parents[1] / "datasets"


def compile_kernels() -> None:
    """Step each variant once: numba compiles it into its cache, or loads it from there."""
    import clmfit
    from clmfit.run.fe import assemble_track
    from clmfit.run.integrate import integrate
    from clmfit.run.vehicle import VehicleParameters
    from clmfit.track.parameters import TrackParameters
    from clmfit.track.soil_scaling import TABLE1_MANUAL

    extended = clmfit.fit_clm_extended(clmfit.load_spectra(DATA / "table1_soil.csv")).model
    # clm-chains before clm-extended: the other way round, the chains' step compiles with a
    # _band_sweeps signature that its recorded plan (each variant recorded in a process of its
    # own) does not hold, and the note the helper leaves (compile_helper.REPORT, checked by
    # test_compile_helper.py) calls it stale
    for foundation, soil in (("clm", TABLE1_MANUAL),
                             ("clm-chains", clmfit.load_chains(DATA / "chains_soft.json")),
                             ("clm-extended", extended)):
        fe = assemble_track(TrackParameters(), foundation, soil, 10, 1)
        integrate(fe, VehicleParameters(), 20.0, 1e-4, 1.0, 1.1)


def main(done: str) -> int:
    """Compile, then write the exit status into ``done`` (written whole: a reader sees it or
    nothing)."""
    status = 1
    try:
        compile_kernels()
        status = 0
    except BaseException:
        traceback.print_exc()
    finally:
        part = f"{done}.part"
        Path(part).write_text(str(status), encoding="utf-8")
        os.replace(part, done)
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))

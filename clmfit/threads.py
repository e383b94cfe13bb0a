"""How many threads the linear algebra may use: one, for the many small problems clmfit solves."""

from __future__ import annotations

import contextlib


def single_threaded_blas():
    """A context limiting BLAS to one thread (if threadpoolctl is installed).

    The matrices here are tiny (the networks' L-BFGS steps, the extended fit's least squares,
    a soil's solve in a sweep worker); a multi-threaded BLAS only spins, and on a busy machine
    it makes the L-BFGS steps an order of magnitude slower.
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - optional
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")

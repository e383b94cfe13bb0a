"""Checks of user-given counts shared by every layer (seeds, sizes, iteration limits)."""

from __future__ import annotations

import numpy as np

from clmfit.errors import InputError


def check_count(value, name: str, lo: int, hi: int | None = None) -> int:
    """``value`` as an int if it is an integer in [lo, hi]; :class:`InputError` otherwise.

    ``name`` is what the message calls it (an option such as ``--max-iter`` or ``--seed``).
    """
    ok = isinstance(value, int | np.integer) and not isinstance(value, bool)
    if not ok or value < lo or (hi is not None and value > hi):
        span = f"from {lo} to {hi}" if hi is not None else f">= {lo}"
        raise InputError(f"{name} {value}: expected an integer {span}")
    return int(value)

"""Number formatting shared by the report sections."""

from __future__ import annotations

import math


def fmt(value, digits: int = 5) -> str:
    """A number with ``digits`` significant digits, or an em dash when not finite.

    Parameters
    ----------
    value : float
        The number.
    digits : int
        Significant digits (default 5).

    Returns
    -------
    str
        The text.
    """
    value = float(value)
    if not math.isfinite(value):
        return "—"
    return f"{value:.{digits}g}"


def fixed(value, decimals: int = 2) -> str:
    """A number with ``decimals`` decimals, or an em dash when not finite.

    Parameters
    ----------
    value : float
        The number.
    decimals : int
        Digits after the decimal point (default 2).

    Returns
    -------
    str
        The text.
    """
    value = float(value)
    if not math.isfinite(value):
        return "—"
    return f"{value:.{decimals}f}"

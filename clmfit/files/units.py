"""Units of FE exports: frequency in Hz or rad/s, and the amplitude of the applied force.

FE codes write the frequency of a harmonic analysis in cycles per time (ABAQUS steady-state
dynamics) or in rad/s (some exports and user scripts). Readers take the unit as an option and
convert to Hz; :func:`check_frequency_unit` warns when values given as Hz look like rad/s.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from clmfit.errors import ClmfitWarning, InputError

FREQ_UNITS = ("hz", "rad/s")
#: The parameters checked here, as their messages name them (``field``).
FIELDS = ("force_n",)
_ALIASES = {"hz": "hz", "rad/s": "rad/s", "rad_s": "rad/s", "rads": "rad/s", "rad/sec": "rad/s"}
_NICE_STEPS = (5.0, 2.5, 2.0, 1.0)


def normalise_freq_unit(unit: str) -> str:
    """``"Hz"``, ``"rad/s"`` (or ``rad_s``) → ``"hz"`` / ``"rad/s"``; anything else an error.

    Parameters
    ----------
    unit : str
        The unit as written.

    Returns
    -------
    str
        ``"hz"`` or ``"rad/s"``.
    """
    key = str(unit).strip().lower()
    if key not in _ALIASES:
        raise InputError(f"freq_unit {unit!r}: expected one of {', '.join(FREQ_UNITS)}",
                         field="freq_unit")
    return _ALIASES[key]


def to_hz(freq, unit: str) -> np.ndarray:
    """Frequencies [Hz] from values in ``unit`` (``"hz"`` or ``"rad/s"``).

    Parameters
    ----------
    freq : array_like
        The frequencies.
    unit : str
        Their unit (``"hz"`` or ``"rad/s"``).

    Returns
    -------
    numpy.ndarray
        The frequencies [Hz].
    """
    f = np.asarray(freq, dtype=float)
    return f / (2 * math.pi) if normalise_freq_unit(unit) == "rad/s" else f


_HINT = "give --freq-unit rad/s if they are rad/s"


def check_frequency_unit(freq, unit: str, source: str, hint: str = _HINT) -> str | None:
    """Warn (:class:`ClmfitWarning`) when frequencies read as Hz look like rad/s.

    The test: the distinct values, divided by 2π, lie on a regular grid of a round step
    (1, 2, 2.5 or 5 × 10^k Hz) while the values themselves do not. An ABAQUS run asked for
    2, 4, …, 100 Hz and exported in rad/s (12.5664, 25.1327, …) is caught; a log-spaced sweep
    never triggers it.

    Parameters
    ----------
    freq : array_like
        The frequency values as read from the file.
    unit : str
        The unit they were declared in.
    source : str
        Name used in the message.
    hint : str
        What the message tells to do when they are rad/s.

    Returns
    -------
    str or None
        The warning message, when one was emitted.
    """
    if normalise_freq_unit(unit) != "hz":
        return None
    f = np.unique(np.asarray(freq, dtype=float))
    if f.size < 3 or not _on_round_grid(f / (2 * math.pi)) or _on_round_grid(f):
        return None
    msg = (
        f"{source}: the frequencies ({f[0]:g} … {f[-1]:g}) look like rad/s (divided by 2π they "
        f"are {f[0] / (2 * math.pi):.6g} … {f[-1] / (2 * math.pi):.6g} Hz on a round step); "
        f"they were read as Hz; {hint}"
    )
    warnings.warn(msg, ClmfitWarning, stacklevel=3)
    return msg


def _on_round_grid(v: np.ndarray) -> bool:
    """True when every value is a multiple of one round step no finer than a tenth of the mean."""
    mean_step = (v[-1] - v[0]) / (v.size - 1)
    if mean_step <= 0:
        return False
    top = math.floor(math.log10(mean_step))
    for k in range(top, top - 2, -1):
        for m in _NICE_STEPS:
            d = m * 10.0**k
            if d > mean_step * (1 + 1e-9) or d < mean_step / 10:
                continue
            q = v / d
            if np.all(np.abs(q - np.rint(q)) <= 1e-5 * np.maximum(1.0, np.abs(q))):
                return True
    return False


def resolve_force(force_n, header_value, source: str) -> tuple[float, str]:
    """The force amplitude [N] and where it came from (``option``, ``header`` or ``default``).

    Parameters
    ----------
    force_n : float or None
        The amplitude given by the user (wins over the header).
    header_value : str or None
        The value of a ``force_N`` key in the file's header.
    source : str
        Name used in messages.

    Returns
    -------
    force : float
        The amplitude [N].
    source : str
        ``option``, ``header`` or ``default``.
    """
    if force_n is not None:
        f = float(force_n)
        if not math.isfinite(f) or f <= 0:
            raise InputError(f"force_n {force_n!r}: expected a positive force amplitude [N]",
                             field="force_n")
        return f, "option"
    if header_value is not None:
        try:
            f = float(header_value)
        except ValueError:
            f = float("nan")
        if not math.isfinite(f) or f <= 0:
            raise InputError(
                f"{source}: header key force_N: {header_value!r}, expected a positive number [N]"
            )
        return f, "header"
    return 1.0, "default"


def per_newton(uz, force: float, source: str, lines=None) -> np.ndarray:
    """Displacements divided by the force amplitude [m/N], refused when not finite.

    Parameters
    ----------
    uz : array_like of complex
        Displacements [m].
    force : float
        Force amplitude [N], positive.
    source : str
        Name used in the message.
    lines : array_like, optional
        Line of each value in the source, for the message.

    Returns
    -------
    numpy.ndarray
        X [m/N], shaped like ``uz``.
    """
    uz = np.asarray(uz, dtype=complex)
    with np.errstate(over="ignore", invalid="ignore"):
        X = uz / force
    bad = np.flatnonzero(~np.isfinite(X))
    if bad.size:
        k = bad[0]
        where = f"line {lines[k]}: " if lines is not None else ""
        raise InputError(
            f"{source}: {where}|uz| = {abs(uz[k]):.4g} m divided by the force amplitude "
            f"{force:g} N is not a finite number (uz / force overflows); is the force amplitude "
            "far too small?"
        )
    return X


def header_force(keys: dict) -> str | None:
    """The value of a ``force_N`` (or ``force``, ``force amplitude``) key of a file's header.

    Parameters
    ----------
    keys : dict
        A file's header keys and values.

    Returns
    -------
    str or None
        The value's first word.
    """
    for k, v in keys.items():
        if k.strip().lower() in ("force_n", "force", "force amplitude"):
            return v.split()[0] if v.split() else v
    return None

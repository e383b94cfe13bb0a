"""The ranges of soil properties: what is physical, what is typical, and the likely unit slip.

Every path that takes soil properties (``clmfit soil`` options, a profile CSV, the ranges of
``clmfit dataset``, the soils of ``clmfit predict``) checks them here, before any work. A value
outside the *physical* range is refused with one line that names the likely mistake
("E = 160 Pa: … did you mean 160e6?"); a value outside the *typical* range of soils is accepted
with a :class:`~clmfit.errors.ClmfitWarning`.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from clmfit.errors import ClmfitWarning, InputError


@dataclass(frozen=True)
class PropertyRange:
    """The accepted and the typical range of one soil property.

    Parameters
    ----------
    label : str
        Name in messages (``"E"``).
    unit : str
        SI unit in messages (``"Pa"``).
    lo, hi : float
        Physical range: values outside are refused.
    typical_lo, typical_hi : float
        Typical range of soils: values outside are accepted with a warning.
    lo_open, hi_open : bool
        Whether ``lo`` / ``hi`` themselves are excluded.
    slips : tuple of (float, str)
        Unit slips to suggest: (factor, what the value was probably in).
    why : str
        Why the physical range is what it is, for the message.
    """

    label: str
    unit: str
    lo: float
    hi: float
    typical_lo: float
    typical_hi: float
    lo_open: bool = False
    hi_open: bool = False
    slips: tuple = ()
    why: str = ""

    def accepts(self, v: float) -> bool:
        """Whether a value lies in the range.

        Parameters
        ----------
        v : float
            The value of the property, in its SI unit.

        Returns
        -------
        bool
            Whether ``v`` lies in the range (each end open or closed as the range says).
        """
        above = v > self.lo if self.lo_open else v >= self.lo
        below = v < self.hi if self.hi_open else v <= self.hi
        return above and below

    def interval(self) -> str:
        """The range in interval notation, for messages.

        Returns
        -------
        str
            E.g. ``[0, 0.495]`` or ``(0, inf)``: brackets for closed ends, parentheses for open
            ones.
        """
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open else "]"
        return f"{left}{self.lo:g}, {self.hi:g}{right}"


#: The ranges, by the standard column names of the profile CSV.
RANGES = {
    "E_pa": PropertyRange(
        "E", "Pa", 1e5, 1e11, 5e6, 5e9,
        slips=((1e6, "MPa"), (1e3, "kPa"), (1e9, "GPa")),
        why="soils and rocks are 1e5–1e11 Pa"),
    "rho_kgm3": PropertyRange(
        "rho", "kg/m^3", 500.0, 5000.0, 1200.0, 2800.0,
        slips=((1e3, "t/m^3 or g/cm^3"),),
        why="soils are 500–5000 kg/m^3"),
    "nu": PropertyRange(
        "nu", "-", 0.0, 0.495, 0.1, 0.49,
        slips=((1e-2, "percent"),),
        why="0 <= nu <= 0.495 (0.5 is incompressible, which the soil solver cannot take; "
            "nu = 0 is solved exactly, see docs/soil.md)"),
    "beta_s": PropertyRange(
        "beta", "s", 0.0, 0.01, 1e-5, 3e-3, lo_open=True,
        slips=((1e-3, "ms"),),
        why="the solver needs damping > 0 (an undamped soil puts the Rayleigh pole on the "
            "real axis; 1e-5 s is small enough to be negligible) and beta <= 0.01 s (a loss "
            "factor of 6 at 100 Hz)"),
    "xi": PropertyRange(
        "xi", "-", 0.0, 0.5, 0.005, 0.1, lo_open=True,
        slips=((1e-2, "percent"),),
        why="the solver needs damping > 0 (an undamped soil puts the Rayleigh pole on the "
            "real axis; 1e-4 is small enough to be negligible) and xi <= 0.5"),
}

#: The fields :func:`check_property` checks (and names in an :class:`InputError`'s ``field``).
FIELDS = tuple(RANGES)
#: The four properties of a homogeneous soil the networks take, in their order.
INPUT_NAMES = ("E_pa", "rho_kgm3", "nu", "beta_s")


#: Unit slips of a length given in metres: (factor to metres, the unit it was probably in).
LENGTH_SLIPS = ((1e-2, "cm"), (1e-3, "mm"))


def slip_hint(value: float, slips, lo: float, hi: float, unit: str = "") -> str:
    """The "did you mean" of a value that is probably in another unit; ``""`` when none fits.

    Parameters
    ----------
    value : float
        The value as given.
    slips : tuple of (float, str)
        (factor, the unit the value was probably in): ``value * factor`` is the value in the
        expected unit.
    lo, hi : float
        The range a corrected value must land in to be suggested (the typical range).
    unit : str
        The expected unit, shown after each suggestion (``"m"``); none when empty.

    Returns
    -------
    str
        ``"; did you mean 0.6 m (the value in cm)?"``, every fitting slip joined by "or".
    """
    shown = f" {unit}" if unit else ""
    guesses = [f"{value * factor:g}{shown} (the value in {name})" for factor, name in slips
               if lo <= value * factor <= hi]
    return f"; did you mean {' or '.join(guesses)}?" if guesses else ""


def _slip_hint(rng: PropertyRange, v: float) -> str:
    return slip_hint(v, rng.slips, rng.typical_lo, rng.typical_hi)


def check_property(field: str, value, where: str = "", name: str | None = None,
                   warn: bool = True) -> float:
    """Check one soil property; return it as a float.

    Parameters
    ----------
    field : str
        Standard name: ``E_pa``, ``rho_kgm3``, ``nu``, ``beta_s`` or ``xi``.
    value : float
        The value, in SI units.
    where : str
        Where it comes from (``"layers.csv: line 3"``), put before the message.
    name : str, optional
        How the user wrote it (``"--E"``); the property's symbol by default.
    warn : bool
        Warn outside the typical range (False where the value was checked once already, e.g.
        inside the solver).

    Returns
    -------
    float
        The value [SI].

    Raises
    ------
    InputError
        Not a finite number, or outside the physical range; its ``field`` is ``field``.

    Warns
    -----
    ClmfitWarning
        Outside the typical range of soils.
    """
    rng = RANGES[field]
    name = name or rng.label
    prefix = f"{where}: " if where else ""
    unit = "" if rng.unit == "-" else f" {rng.unit}"
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"{prefix}{name} = {value!r}: expected a finite number [{rng.unit}]",
                         field=field)
    v = float(value)
    if not rng.accepts(v):
        raise InputError(f"{prefix}{name} = {v:g}{unit}: expected {rng.interval()} "
                         f"[{rng.unit}], {rng.why}{_slip_hint(rng, v)}", field=field)
    if warn and not rng.typical_lo <= v <= rng.typical_hi:
        span = f"{rng.typical_lo:g}–{rng.typical_hi:g}{unit}"
        advice = "check its unit" if unit else "check the value"
        warnings.warn(f"{prefix}{name} = {v:g}{unit} is outside the typical range of soils "
                      f"({span}); {advice}",
                      ClmfitWarning, stacklevel=2)
    return v


def check_soil(values: dict, where: str = "", names: dict | None = None,
               warn: bool = True) -> dict:
    """Check several soil properties (``{field: value}``); return them as floats.

    ``names`` maps a field to how the user wrote it (``{"E_pa": "--E"}``); ``warn`` as in
    :func:`check_property`.

    Parameters
    ----------
    values : dict
        ``{field: value}``: ``E_pa`` [Pa], ``rho_kgm3`` [kg/m³], ``nu`` [-], ``beta_s`` [s], ….
    where : str
        The object or file the values belong to, prefixed to messages (default none).
    names : dict, optional
        How the user wrote each field, for the messages (e.g. ``{"E_pa": "--E"}``).
    warn : bool
        Warn about values outside the usual range of soils (default True).

    Returns
    -------
    dict of str to float
        The checked values.
    """
    names = names or {}
    return {f: check_property(f, v, where, names.get(f), warn) for f, v in values.items()}


def validate_soils(soils, source: str = "soil") -> np.ndarray:
    """Check soil properties are physical; return them as an (n, 4) float array.

    The physical ranges are those of :mod:`clmfit.soil.properties` (the same as ``clmfit soil``
    takes: E 1e5–1e11 Pa, ρ 500–5000 kg/m³, 0 ≤ ν ≤ 0.495, 0 < β ≤ 0.01 s). Typical-range
    warnings are left to the callers that read the soils from the user.

    Parameters
    ----------
    soils : array_like, shape (n, 4) or (4,)
        Columns E [Pa], ρ [kg/m³], ν [-], β [s].
    source : str
        Named in error messages.

    Returns
    -------
    numpy.ndarray, shape (n, 4)
        E [Pa], ρ [kg/m³], ν [-], β [s].

    Raises
    ------
    InputError
        For a non-finite or non-physical value (the first offender named, with its soil number
        and the likely unit slip).
    """
    s = np.atleast_2d(np.asarray(soils, dtype=float))
    if s.ndim != 2 or s.shape[1] != 4:
        raise InputError(f"{source}: expected 4 soil properties {INPUT_NAMES}, got shape {s.shape}")
    for k, name in enumerate(INPUT_NAMES):
        rng = RANGES[name]
        col = s[:, k]
        with np.errstate(invalid="ignore"):
            above = col > rng.lo if rng.lo_open else col >= rng.lo
            below = col < rng.hi if rng.hi_open else col <= rng.hi
        bad = np.flatnonzero(~(above & below))
        if bad.size:
            i = bad[0]
            where = f"{source}: soil {i + 1}" if s.shape[0] > 1 else source
            check_property(name, float(col[i]), where)  # raises, with the standard message
    return s

"""Footprints of the foundations: presets, free sizes, and the ballast's spread.

- ``rail-seat`` (the default, today's): 0.25 m along the track × 0.40 m across, the part of a
  sleeper bearing under one rail seat; it carries one rail.
- ``sleeper``: a whole concrete monoblock sleeper, 0.25 m × 2.6 m, carrying both rails with
  half the axle's force on each.
- ``ballast-spread``: the sleeper's footprint widened by the ballast under it, the load spread
  at a slope V:H (2:1 by default, the usual "2:1 method"): each side grows by depth·H/V, so the
  footprint is (a + 2dH/V) × (b + 2dH/V) on the formation. The ballast itself is then not in
  the soil: to model its stiffness and mass, give it as the top layer of the profile instead
  (``--profile``, with the sleeper footprint), not both.

**Two rails in a one-rail model.** The CLM (and ``clmfit calibrate``) is a one-rail model: the
force on one rail seat is F. A sleeper carries both rails, each with F (a train loads both),
so its total force is 2F and the spectra are per newton on one rail: X_j = 2 × (displacement
per newton on the sleeper). A rail-seat footprint carries one rail and X_j is per newton on
it, as before. ``FoundationGeometry.rails`` holds that factor; the header records it.

Free sizes (``--patch-x``, ``--patch-y``) replace the preset's before any spread.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from clmfit.errors import InputError

#: name → (along the track [m], across [m], rails carried, what it is).
PRESETS = {
    "rail-seat": (0.25, 0.40, 1, "under one rail seat"),
    "sleeper": (0.25, 2.60, 2, "a whole sleeper, both rails"),
    "ballast-spread": (0.25, 2.60, 2, "a whole sleeper spread through the ballast"),
}

#: Default ballast depth under the sleeper [m] and the spread's slope, vertical:horizontal.
DEFAULT_BALLAST_DEPTH_M = 0.30
DEFAULT_SPREAD_SLOPE = "2:1"

#: Accepted ballast depths [m].
BALLAST_DEPTH_LIMITS_M = (0.0, 2.0)


@dataclass(frozen=True)
class Footprint:
    """A foundation's footprint.

    Attributes
    ----------
    name : str
        The preset's name (``rail-seat``, ``sleeper``, ``ballast-spread``).
    patch_x_m, patch_y_m : float
        Its sides along and across the track [m] (after any spread).
    rails : int
        Rails it carries (1 or 2).
    description : str
        One line, as the spectra header records it.
    """

    name: str
    patch_x_m: float
    patch_y_m: float
    rails: int
    description: str


def spread_ratio(slope: str, option: str = "--spread-slope") -> float:
    """Horizontal spread per metre of depth, H/V, of a slope written ``V:H`` (e.g. ``2:1``).

    Parameters
    ----------
    slope : str
        The slope, two positive numbers separated by a colon.
    option : str
        How the user wrote the parameter, for the message.

    Returns
    -------
    float
        H/V [-].
    """
    parts = str(slope).split(":")
    try:
        v, h = (float(p) for p in parts) if len(parts) == 2 else (math.nan, math.nan)
    except ValueError:
        v = h = math.nan
    if not (math.isfinite(v) and math.isfinite(h) and v > 0 and 0 <= h <= 10 * v):
        raise InputError(f"{option} {slope}: expected V:H, vertical to horizontal, e.g. 2:1 "
                         "(the load spreads 1 m sideways per 2 m of depth), with 0 <= H <= 10 V")
    return h / v


def make_footprint(name: str = "rail-seat", patch_x_m: float | None = None,
                   patch_y_m: float | None = None, ballast_depth_m: float | None = None,
                   spread_slope: str | None = None, names: dict | None = None) -> Footprint:
    """The footprint of a preset, with free sizes and the ballast's spread.

    Parameters
    ----------
    name : str
        ``rail-seat``, ``sleeper`` or ``ballast-spread``.
    patch_x_m, patch_y_m : float, optional
        Sides along and across the track replacing the preset's [m].
    ballast_depth_m : float, optional
        Ballast depth under the sleeper [m] (``ballast-spread`` only; default 0.3 m).
    spread_slope : str, optional
        The spread's slope V:H (``ballast-spread`` only; default 2:1).
    names : dict, optional
        How the user wrote each parameter (``{"footprint": "--footprint"}``), for messages.

    Returns
    -------
    Footprint
        The footprint's name, sides [m], rails and description.

    Raises
    ------
    InputError
        An unknown preset, a spread asked of another preset, a bad depth or slope.
    """
    names = {"footprint": "footprint", "ballast_depth_m": "ballast_depth_m",
             "spread_slope": "spread_slope", **(names or {})}
    if name not in PRESETS:
        raise InputError(f"{names['footprint']} {name!r}: expected one of "
                         f"{', '.join(PRESETS)}")
    a0, b0, rails, what = PRESETS[name]
    a = a0 if patch_x_m is None else patch_x_m
    b = b0 if patch_y_m is None else patch_y_m
    if name != "ballast-spread":
        given = [names[k] for k, v in (("ballast_depth_m", ballast_depth_m),
                                       ("spread_slope", spread_slope)) if v is not None]
        if given:
            raise InputError(f"{', '.join(given)} given with {names['footprint']} {name}: the "
                             "spread applies to the ballast-spread footprint only")
        sizes = "" if (a, b) == (a0, b0) else f", free sizes {a:g} x {b:g} m"
        return Footprint(name, a, b, rails, f"{name} ({what}{sizes})")
    depth = DEFAULT_BALLAST_DEPTH_M if ballast_depth_m is None else ballast_depth_m
    lo, hi = BALLAST_DEPTH_LIMITS_M
    if isinstance(depth, bool) or not (isinstance(depth, int | float) and math.isfinite(depth)
                                       and lo <= depth <= hi):
        raise InputError(f"{names['ballast_depth_m']} {depth!r}: expected a ballast depth "
                         f"from {lo:g} to {hi:g} m")
    slope = DEFAULT_SPREAD_SLOPE if spread_slope is None else spread_slope
    grow = 2.0 * depth * spread_ratio(slope, names["spread_slope"])
    return Footprint(name, a + grow, b + grow, rails,
                     f"ballast-spread ({a:g} x {b:g} m sleeper, {depth:g} m of ballast at "
                     f"{slope} (V:H): {a + grow:g} x {b + grow:g} m on the formation)")

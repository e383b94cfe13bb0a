"""The receivers of :func:`clmfit.vibration.ground_vibration` given by a user, checked.

A receiver across the track axis (y < 0) is taken at its mirror image, with a warning: the
field of foundations centred on the axis is symmetric about it. A receiver on the track (within
the foundations' half-width of the axis) and one given twice (also as its mirror image) are
refused in one line.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from clmfit.errors import ClmfitWarning, InputError
from clmfit.run.forces import SoilForces
from clmfit.soil.transfer import TransferFunctions


def _footprint(forces: SoilForces, transfer: TransferFunctions) -> tuple | None:
    """The foundations' extent ``(x_lo, x_hi, half_width)`` [m], from the forces' foundations
    and the transfer file's patch sizes; None when the file does not give them.
    """
    try:
        a, b = (float(transfer.metadata[k]) for k in ("patch_x_m", "patch_y_m"))
    except (KeyError, TypeError, ValueError):
        return None
    if not (math.isfinite(a) and math.isfinite(b)):
        return None
    return float(forces.x_m[0]) - a / 2, float(forces.x_m[-1]) + a / 2, b / 2


def check_receivers(receivers, forces: SoilForces, transfer: TransferFunctions) -> np.ndarray:
    """The receivers as an (nr, 2) array [m], those across the axis mirrored onto y > 0.

    The field of the foundations (centred on the track axis) is symmetric about it: a receiver
    at y < 0 is taken at −y, with one :class:`~clmfit.errors.ClmfitWarning` saying so.

    Parameters
    ----------
    receivers : array_like, shape (nr, 2)
        Positions (x along the track, y from its axis) [m].
    forces : SoilForces
        The soil forces of a run [N].
    transfer : TransferFunctions
        The transfer functions of the soil [m/N].

    Returns
    -------
    numpy.ndarray, shape (nr, 2)
        The receivers [m], y > 0.

    Raises
    ------
    InputError
        A receiver on the track (within the foundations' half-width of the axis), or one given
        twice (also as its mirror image).
    """
    rec = np.asarray(receivers, dtype=float).reshape(-1, 2)
    given = [f"{x:g}:{y:g}" for x, y in rec]
    foot = _footprint(forces, transfer)
    if foot is not None:
        lo, hi, half = foot
        for name, y in zip(given, rec[:, 1], strict=True):
            if abs(y) <= half:
                raise InputError(
                    f"receiver {name} is on the track, inside its footprint (the foundations "
                    f"cover x = {lo:g} to {hi:g} m, |y| <= {half:g} m); give a receiver beside "
                    f"it, at one of the transfer file's distances "
                    f"({', '.join(f'{v:g}' for v in transfer.y_m)} m)")
    mirrored = rec.copy()
    mirrored[:, 1] = np.abs(rec[:, 1])
    first: dict = {}
    for name, point in zip(given, map(tuple, mirrored), strict=True):
        if point in first:
            raise InputError(f"receiver {name} is given twice; give each receiver once"
                             if first[point] == name else
                             f"receivers {first[point]} and {name} are one point of the "
                             "field (it is symmetric about the track axis); give one of them")
        first[point] = name
    across = [f"{name} as {x:g}:{y:g}" for name, (x, y), y0
              in zip(given, mirrored, rec[:, 1], strict=True) if y0 < 0]
    if across:
        warnings.warn(f"receivers across the track axis are taken at their mirror image (the "
                      f"field is symmetric about the axis): {', '.join(across)}",
                      ClmfitWarning, stacklevel=3)
    return mirrored


def default_receivers(forces: SoilForces, transfer: TransferFunctions) -> np.ndarray:
    """The foundation nearest the middle of the forces' foundations, at every distance.

    Parameters
    ----------
    forces : SoilForces
        The soil forces of a run [N].
    transfer : TransferFunctions
        The transfer functions of the soil [m/N].

    Returns
    -------
    numpy.ndarray, shape (ny, 2)
        One receiver at each distance of the transfer functions [m].
    """
    x = forces.x_m
    xm = x[int(np.argmin(np.abs(x - 0.5 * (x[0] + x[-1]))))]
    return np.array([(xm, y) for y in transfer.y_m])

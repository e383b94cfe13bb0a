"""The footprint options of the commands that compute spectra (``clmfit soil``, ``clmfit
dataset``): footprint preset or size, flexible or rigid foundation, receiver, welding.
"""

from __future__ import annotations

from clmfit.soil.footprint import (
    DEFAULT_BALLAST_DEPTH_M,
    DEFAULT_SPREAD_SLOPE,
    PRESETS,
    make_footprint,
)
from clmfit.soil.foundations import FOUNDATIONS, RECEIVERS, FoundationRow

#: How the user writes the footprint's parameters (for messages).
FOOTPRINT_OPTIONS = {"footprint": "--footprint", "ballast_depth_m": "--ballast-depth",
                     "spread_slope": "--spread-slope", "foundation": "--foundation",
                     "receiver": "--receiver", "welded": "--welded"}


def add_footprint_args(group) -> None:
    """``--footprint``, ``--ballast-depth``, ``--spread-slope``, ``--foundation``,
    ``--welded`` and ``--receiver`` (see docs/soil.md).
    """
    group.add_argument("--footprint", default="rail-seat", metavar="NAME",
                       help=f"{' | '.join(PRESETS)} (default rail-seat: 0.25 x 0.40 m, one rail)")
    group.add_argument("--ballast-depth", type=float, metavar="M",
                       help="ballast depth under the sleeper, for --footprint ballast-spread [m] "
                            f"(default {DEFAULT_BALLAST_DEPTH_M:g})")
    group.add_argument("--spread-slope", metavar="V:H",
                       help="slope of the ballast's spread, for --footprint ballast-spread "
                            f"(default {DEFAULT_SPREAD_SLOPE})")
    group.add_argument("--foundation", default="flexible", metavar="MODEL",
                       help=f"{' | '.join(FOUNDATIONS)} (default flexible: uniform pressure)")
    group.add_argument("--welded", action="store_true",
                       help="with --foundation rigid: every foundation rigid and all interacting "
                            "(default: the others free, seeing foundation 0's field only)")
    group.add_argument("--receiver", default="mean", metavar="WHERE",
                       help=f"{' | '.join(RECEIVERS)} (default mean over the foundation)")


def foundations_from_args(args, spacing_m: float, n: int, patch_x_m=None, patch_y_m=None,
                          row_options=None) -> FoundationRow:
    """The validated foundations of the footprint options on a row of ``2n + 1`` foundations
    at ``spacing_m`` [m]; ``patch_x_m``/``patch_y_m`` [m] replace the preset's sizes;
    ``row_options`` names the row's own options in messages.
    """
    fp = make_footprint(args.footprint, patch_x_m, patch_y_m, args.ballast_depth,
                        args.spread_slope, FOOTPRINT_OPTIONS)
    geometry = FoundationRow(spacing_m, n, fp.patch_x_m, fp.patch_y_m, args.foundation,
                           args.receiver, fp.description, fp.rails, args.welded)
    return geometry.validate("", {**(row_options or {}), **FOOTPRINT_OPTIONS})

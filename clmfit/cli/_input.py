"""Input options shared by the commands that read spectra (``convert``, ``calibrate``, …).

``add_band_args(parser)`` adds the calibration band and weighting (``--fit-fmin``,
``--fit-fmax``, ``--weighting``; ``--fmin``/``--fmax`` are deprecated aliases). The band's
destinations stay ``args.fmin`` and ``args.fmax``.

``add_input_args(parser)`` adds ``--nodes``, ``--spacing``, ``--freq-unit``, ``--force`` and
``--columns``; ``load_input(args, paths)`` reads the spectra with
:func:`clmfit.io.load_spectra` (its warnings are printed by the command line, one line each).
"""

from __future__ import annotations

import math

from clmfit.cli._aliases import deprecated_alias
from clmfit.errors import InputError
from clmfit.files.units import FREQ_UNITS
from clmfit.fit import DEFAULT_FMAX_HZ, WEIGHTINGS
from clmfit.io import load_spectra
from clmfit.spectra import Spectra

INPUT_HELP = (
    "spectra CSV v1, ABAQUS XY report(s) (.rpt, several files = one per part) or a table "
    "with --columns"
)


def add_fit_band_args(parser, lowest: str = "the lowest in the file") -> None:
    """Add the calibration band: ``--fit-fmin``, ``--fit-fmax``.

    ``--fmin``/``--fmax`` stay one release as deprecated aliases; the values land in
    ``args.fmin`` and ``args.fmax`` whichever spelling is used. ``lowest`` says what the band
    starts at by default.
    """
    parser.add_argument("--fit-fmin", dest="fmin", type=float, default=None, metavar="HZ",
                        help=f"calibration band, lowest frequency [Hz] (default: {lowest})")
    parser.add_argument("--fit-fmax", dest="fmax", type=float, default=DEFAULT_FMAX_HZ,
                        metavar="HZ", help="calibration band, highest frequency [Hz] "
                                           f"(default: {DEFAULT_FMAX_HZ:g})")
    deprecated_alias(parser, "--fmin", "--fit-fmin", dest="fmin", type=float, metavar="HZ")
    deprecated_alias(parser, "--fmax", "--fit-fmax", dest="fmax", type=float, metavar="HZ")


def add_band_args(parser) -> None:
    """Add the calibration band (:func:`add_fit_band_args`) and ``--weighting``."""
    add_fit_band_args(parser)
    parser.add_argument("--weighting", choices=WEIGHTINGS, default="relative",
                        help="relative: each residual divided by |P| (default); absolute: in N/m")


def check_band_args(args) -> None:
    """Refuse a calibration band that no file could satisfy, naming the options, before work."""
    for opt, v in (("--fit-fmin", args.fmin), ("--fit-fmax", args.fmax)):
        if v is not None and not (math.isfinite(v) and v >= 0):
            raise InputError(f"{opt} {v:g}: expected a frequency >= 0 [Hz]")
    if args.fmin is not None and args.fmax is not None and args.fmin >= args.fmax:
        raise InputError(f"--fit-fmin {args.fmin:g} must be below --fit-fmax {args.fmax:g} [Hz]")


def add_input_args(parser) -> None:
    """Add the options that say how to read an FE export."""
    g = parser.add_argument_group("reading FE exports")
    g.add_argument("--nodes", metavar="CSV",
                   help="node table node,x_m[,y_m]: each FE node's foundation position along "
                        "the track [m], 0 at the loaded foundation; nodes sharing x_m are "
                        "averaged (needed for ABAQUS reports)")
    g.add_argument("--spacing", type=float, default=None, metavar="M",
                   help="foundation pitch [m] (default: inferred from the positions)")
    g.add_argument("--freq-unit", default="hz", choices=FREQ_UNITS,
                   help="unit of the frequency column (default: hz, as ABAQUS writes it)")
    g.add_argument("--force", type=float, default=None, metavar="N",
                   help="force amplitude [N] of the FE run (default: force_N in the file's "
                        "header, else 1 N)")
    g.add_argument("--columns", metavar="MAP",
                   help="column map of a generic table: freq=..,node=..,re=..,im=.. or "
                        "mag=..,phase=.. (phase in degrees; x=.. instead of node=..; "
                        "columns by name or 1-based position)")


def input_files(args, paths) -> list:
    """Every input file named on the command line (the spectra and the node table)."""
    return [*paths, *([args.nodes] if getattr(args, "nodes", None) else [])]


def spacing_option(args) -> float | None:
    """``--spacing`` [m], checked as ``clmfit soil`` checks it (60, in cm, gets "did you mean")."""
    if args.spacing is None:
        return None
    from clmfit.soil.geometry import check_length  # calibrate does not load the soil solver

    return check_length("track_pitch", args.spacing, "--spacing")


def load_input(args, paths) -> Spectra:
    """Read the spectra named on the command line (warnings go through :mod:`warnings`)."""
    return load_spectra(
        paths, nodes=args.nodes, spacing_m=spacing_option(args), freq_unit=args.freq_unit,
        force_n=args.force, columns=args.columns,
    )


def add_allow_mismatch(parser) -> None:
    """Add ``--allow-mismatch``: combine inputs of different soils or sleeper pitches, with a
    warning (they are refused by default).
    """
    parser.add_argument("--allow-mismatch", action="store_true",
                        help="combine inputs of different soils or sleeper pitches anyway, "
                             "with a warning (refused by default)")

"""The soil options two commands share (``clmfit soil``, ``clmfit dispersion``): a homogeneous
half-space from ``--E --rho --nu`` and its damping, or a ``--profile`` file.
"""

from __future__ import annotations

import math

from clmfit.cli._fields import SOIL_FIELDS, option_names
from clmfit.errors import InputError
from clmfit.io import read_profile
from clmfit.soil import Layer, SoilProfile
from clmfit.soil.properties import check_property

#: The soil properties' options (``--E``, ``--rho``, ``--nu``, ``--beta``, ``--xi``).
SOIL_OPTIONS = option_names(SOIL_FIELDS)


def add_soil_args(p, beta_help: str, xi_help: str) -> None:
    """Add the group "soil (a homogeneous half-space, or --profile)" to a parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser.
    beta_help, xi_help : str
        What the command does with ``--beta`` and ``--xi``.
    """
    soil = p.add_argument_group("soil (a homogeneous half-space, or --profile)")
    soil.add_argument("--E", type=float, metavar="PA", help="Young's modulus [Pa]")
    soil.add_argument("--rho", type=float, metavar="KGM3", help="density [kg/m^3]")
    soil.add_argument("--nu", type=float, help="Poisson's ratio, in [0, 0.495]")
    soil.add_argument("--beta", type=float, metavar="S", help=beta_help)
    soil.add_argument("--xi", type=float, help=xi_help)
    soil.add_argument("--profile", metavar="CSV",
                      help="layers.csv: thickness_m,E_pa,rho_kgm3,nu,beta_s (or xi), top down; "
                           "last row with empty thickness = half-space")


def soil_from_args(args, damping_required: bool) -> SoilProfile:
    """The soil of the options: the ``--profile`` file, or the homogeneous half-space of
    ``--E --rho --nu`` and its damping.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of :func:`add_soil_args`.
    damping_required : bool
        True: exactly one of ``--beta`` and ``--xi`` (``clmfit soil``, whose spectra need the
        damping); False: at most one, none meaning β = 0 (``clmfit dispersion``, whose curves
        are those of the elastic soil).

    Returns
    -------
    SoilProfile
        The soil, each property checked against its range.

    Raises
    ------
    InputError
        ``--profile`` together with a property, a missing property or damping, two dampings,
        a property out of its range (naming the option).
    """
    given = [opt for opt in SOIL_OPTIONS.values() if getattr(args, opt.lstrip("-")) is not None]
    if args.profile:
        if given:
            raise InputError(f"--profile and {', '.join(given)} given; the profile file holds "
                             "the soil, give one or the other")
        return read_profile(args.profile)
    missing = [k for k in ("--E", "--rho", "--nu") if k not in given]
    if missing:
        also = " and --beta (or --xi)" if damping_required else ""
        raise InputError(f"missing {', '.join(missing)}: give --E --rho --nu{also} for a "
                         "homogeneous half-space, or --profile layers.csv")
    if damping_required and (args.beta is None) == (args.xi is None):
        raise InputError("give exactly one damping: --beta S (E* = E(1 + i omega beta)) or "
                         "--xi (E* = E(1 + 2i xi))")
    if args.beta is not None and args.xi is not None:
        raise InputError("--beta and --xi given: give at most one damping")
    damping = "stiffness" if args.xi is None else "hysteretic"
    layer = Layer(math.inf, args.E, args.rho, args.nu, beta_s=args.beta or 0.0,
                  xi=args.xi or 0.0)
    if damping_required:
        layer.validate("", damping, SOIL_OPTIONS)
    else:
        damped = [k for k in ("beta_s", "xi") if getattr(layer, k)]
        for field in ("E_pa", "rho_kgm3", "nu", *damped):
            check_property(field, getattr(layer, field), "", SOIL_OPTIONS.get(field), True)
    return SoilProfile((layer,), damping)

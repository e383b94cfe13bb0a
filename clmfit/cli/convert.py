"""``clmfit convert``: turn an FE export into a spectra CSV v1."""

from __future__ import annotations

import sys
import warnings

from clmfit.cli._input import INPUT_HELP, add_input_args, input_files, spacing_option
from clmfit.cli._output import check_outputs
from clmfit.errors import ClmfitWarning
from clmfit.files.atomic import STDOUT
from clmfit.files.formats import format_names
from clmfit.io import load_spectra, write_spectra
from clmfit.spectra import direction_problem

HELP = "convert FE exports (ABAQUS XY reports, tables) to the spectra CSV v1"
DESCRIPTION = """\
Read vertical surface displacements of a harmonic FE run and write them as a spectra CSV v1
(freq_hz,x_m,uz_re,uz_im per 1 N), with the provenance (source file, node map, units, force)
in its header.

examples:
  clmfit convert ssd-u3.rpt --nodes nodes.csv --spacing 0.6 -o spectra.csv
  clmfit convert part1.rpt part2.rpt --nodes nodes.csv -o spectra.csv
  clmfit convert table.csv --nodes nodes.csv \\
      --columns freq=Freq,node=NodeID,mag=w_abs,phase=w_phase_deg -o spectra.csv
  clmfit convert export.txt --columns freq=1,x=2,re=3,im=4 --freq-unit rad/s -o spectra.csv
"""


def add_args(p):
    """Add the options of ``clmfit convert`` to its parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The parser of ``clmfit convert``.
    """
    p.add_argument("input", nargs="+", help=INPUT_HELP)
    p.add_argument("-o", "--output", required=True, metavar="CSV",
                   help="spectra CSV v1 to write ('-' for standard output)")
    p.add_argument("--one-sided", action="store_true",
                   help="write only x >= 0 (for symmetric spectra)")
    p.add_argument("--format", choices=format_names(), default=None,
                   help="format of the input (default: from its suffix and its first lines)")
    add_input_args(p)


def run(args) -> int:
    """Run ``clmfit convert`` with the parsed options ``args``; return the exit code (0)."""
    check_outputs(args, {"output": "-o"}, inputs=input_files(args, args.input))
    spectra = load_spectra(args.input, args.format, nodes=args.nodes,
                           spacing_m=spacing_option(args), freq_unit=args.freq_unit,
                           force_n=args.force, columns=args.columns)
    problem = direction_problem(spectra)
    if problem:
        warnings.warn(f"{problem}; written as read, calibrate will refuse it", ClmfitWarning,
                      stacklevel=2)
    write_spectra(args.output, spectra, one_sided=args.one_sided)
    side = "x >= 0 mirrored to x < 0" if spectra.mirrored else "both sides"
    summary = sys.stderr if args.output == STDOUT else sys.stdout
    print(
        f"{args.output}: {spectra.freq_hz.size} frequencies "
        f"({spectra.freq_hz.min():g}–{spectra.freq_hz.max():g} Hz), "
        f"{spectra.j.size} foundations at {spectra.spacing_m:g} m ({side}), from {spectra.source}",
        file=summary,
    )
    return 0

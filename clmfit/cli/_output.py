"""Checking every output of a command before it starts work.

``check_outputs(args, {"output": "-o", "json": "--json"}, figures=("plot",),
inputs=args.spectra)`` raises one :class:`~clmfit.errors.InputError` if any output cannot be
written (its folder is missing, it is a folder, a figure has an unknown suffix), if two outputs
name the same file, or if an output would overwrite an input. Call it first in ``run``.
"""

from __future__ import annotations

import os
from pathlib import Path

from clmfit.errors import InputError
from clmfit.io.atomic import FIGURE_SUFFIXES, STDOUT, check_output_path


def _key(path) -> str:
    return os.path.normcase(os.path.realpath(Path(path)))


def check_outputs(args, options: dict, figures=(), suffixes: dict | None = None,
                  inputs=()) -> None:
    """Raise :class:`InputError` now for any output named in ``args`` that cannot be written.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.
    options : dict
        Destination name → option as the user types it (``{"json": "--json"}``).
    figures : sequence of str
        The destinations that are figures (suffix ``.png``, ``.pdf`` or ``.svg``).
    suffixes : dict, optional
        Destination → allowed suffixes, for other typed outputs (``{"animate": (".gif",)}``).
    inputs : sequence of path-like
        Input files that no output may overwrite.
    """
    suffixes = dict(suffixes or {})
    for dest in figures:
        suffixes.setdefault(dest, FIGURE_SUFFIXES)
    seen = {_key(p): "input" for p in inputs or () if p and str(p) != STDOUT}
    stdout_taken = None
    for dest, option in options.items():
        path = getattr(args, dest, None)
        if path is None:
            continue
        check_output_path(path, option, suffixes.get(dest))
        if str(path) == STDOUT:
            if stdout_taken:
                raise InputError(f"{option} - and {stdout_taken} -: only one output can go to "
                                 "standard output")
            stdout_taken = option
            continue
        key = _key(path)
        if key in seen:
            other = seen[key]
            what = "is an input file" if other == "input" else f"is also the {other} output"
            raise InputError(f"{option} {path}: {what}; give another file name")
        seen[key] = option

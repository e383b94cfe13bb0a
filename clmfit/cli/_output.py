"""Checking every output of a command before it starts work.

``check_outputs(args, {"output": "-o", "json": "--json"}, figures=("plot",),
inputs=args.spectra)`` raises one :class:`~clmfit.errors.InputError` if any output cannot be
written (its folder is missing, it is a folder, a figure has an unknown suffix), if two outputs
name the same file, if an output would overwrite an input, or if one that cannot go to
standard output is ``-`` (a figure, a resumable dataset). Call it first in ``run``.
``check_folder_output`` does the same for an output folder.
"""

from __future__ import annotations

import os
from pathlib import Path

from clmfit.errors import InputError
from clmfit.files.atomic import FIGURE_SUFFIXES, STDOUT, check_output_path, file_key


def check_outputs(args, options: dict, figures=(), suffixes: dict | None = None,
                  inputs=(), no_stdout: dict | None = None) -> None:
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
    no_stdout : dict, optional
        Destination → what it holds, for outputs that cannot go to standard output (a figure
        never can: the figures are in it already).
    """
    suffixes = dict(suffixes or {})
    no_stdout = dict(no_stdout or {})
    for dest in figures:
        suffixes.setdefault(dest, FIGURE_SUFFIXES)
        no_stdout.setdefault(dest, "a figure")
    seen = {file_key(p): "input" for p in inputs or () if p and str(p) != STDOUT}
    stdout_taken = None
    for dest, option in options.items():
        path = getattr(args, dest, None)
        if path is None:
            continue
        check_output_path(path, option, suffixes.get(dest))
        if str(path) == STDOUT:
            if dest in no_stdout:
                raise InputError(f"{option} -: {no_stdout[dest]} cannot be written to standard "
                                 "output; give a file name")
            if stdout_taken:
                raise InputError(f"{option} - and {stdout_taken} -: only one output can go to "
                                 "standard output")
            stdout_taken = option
            continue
        key = file_key(path)
        if key in seen:
            other = seen[key]
            what = "is an input file" if other == "input" else f"is also the {other} output"
            raise InputError(f"{option} {path}: {what}; give another file name")
        seen[key] = option


def check_folder_output(folder, option: str, inputs=()) -> None:
    """Refuse an output folder that cannot be used: a file, a missing parent, not writable.

    The folder may exist (its files are replaced) or be created, one level, in an existing
    writable folder. ``inputs`` are files that must not lie inside it.
    """
    p = Path(folder)
    if not str(folder).strip():
        raise InputError(f"{option}: empty folder name")
    if p.exists() and not p.is_dir():
        raise InputError(f"{option} {folder}: is a file, expected a folder")
    parent = p if p.is_dir() else (p.parent if str(p.parent) else Path("."))
    if not parent.is_dir():
        raise InputError(f"{option} {folder}: folder {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"{option} {folder}: folder {parent} is not writable")
    for f in inputs:
        if f and str(f) != STDOUT and Path(f).resolve().parent == p.resolve():
            from clmfit.surrogate.export import exported_names

            if Path(f).name in exported_names():
                raise InputError(f"{option} {folder}: would overwrite {f}")

"""The file formats of clmfit's objects: spectra CSV, FE exports, calibration JSON, transfer,
forces, receptance and run files. Each format module imports its class; the classes save and
load themselves through the registry of :mod:`clmfit.files.formats`, which names every reader
and writer here. The generic helpers (atomic writes, text, CSV and JSON helpers) are in
:mod:`clmfit.files`.

Readers map the columns of a file to the standard names and SI units and return the same objects
the numerics use; writers write atomically so an interrupted run leaves no half-written file.
:func:`load_spectra` picks the reader from the registry of :mod:`clmfit.files.formats` (spectra CSV
v1, ABAQUS XY report, generic table); :func:`find_format` and :func:`register_format` are its
interface.

The names below are imported from their modules on first use, so that ``import clmfit.io``
does not load every reader (the soil-profile reader loads the soil solver).
"""

import importlib

#: Public name → the module that defines it (the generic helpers live in clmfit.files).
_HOME = {
    "NodeTable": "clmfit.io.nodes",
    "atomic_write": "clmfit.files.atomic",
    "Format": "clmfit.files.formats",
    "detect_format": "clmfit.io.load",
    "find_format": "clmfit.files.formats",
    "format_names": "clmfit.files.formats",
    "load_spectra": "clmfit.io.load",
    "parse_columns": "clmfit.io.table",
    "read_abaqus_report": "clmfit.io.abaqus",
    "read_node_table": "clmfit.io.nodes",
    "read_profile": "clmfit.io.profile_csv",
    "read_spectra": "clmfit.io.spectra_csv",
    "read_table": "clmfit.io.table",
    "spectra_from_records": "clmfit.io.spectra_csv",
    "register_format": "clmfit.files.formats",
    "write_abaqus_report": "clmfit.io.abaqus_writer",
    "write_spectra": "clmfit.io.spectra_csv",
}

__all__ = sorted(_HOME)


def __getattr__(name):
    if name not in _HOME:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_HOME[name]), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_HOME))

"""The registry of file formats: name, suffixes, sniffing, reader and writer of each.

Modelled on meshio's ``_helpers.register_format``. A format's reader, writer and sniffer are
named by ``"module:function"`` and imported when first used, so that this module (and finding
a format) loads no reader it does not need. :func:`find_format` picks a format by explicit
name, then by suffix, then by sniffing the first lines of the file::

    >>> from clmfit.io.formats import find_format
    >>> find_format("datasets/table1_soil.csv").name
    'spectra-csv'

Another package adds a format with :func:`register_format` (callables are accepted as well as
``"module:function"`` strings).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path

from clmfit.checks import check_path
from clmfit.errors import InputError

#: Lines of a file its sniffers see.
SNIFF_LINES = 200
#: What the formats of each kind return, for messages.
KIND_WHAT = {"spectra": "a spectra file", "dataset": "a clmfit dataset CSV",
             "dispersion": "a dispersion CSV"}


@dataclass(frozen=True)
class Format:
    """One file format.

    Attributes
    ----------
    name : str
        What ``format=`` and ``--format`` take.
    description : str
        One line for listings.
    suffixes : tuple of str
        Lower-case suffixes (with the dot) that point to this format.
    reader : str or callable
        ``"module:function"``: ``reader(path, **options)``.
    writer : str, callable or None
        ``"module:function"``: ``writer(path, obj, **options)``.
    sniff : str, callable or None
        ``"module:function"``: ``sniff(head_text) -> bool``, whether the first
        :data:`SNIFF_LINES` lines look like this format.
    kind : str
        What the reader returns (``"spectra"``, ``"dataset"``): formats compete only within a
        kind.
    fallback : bool
        Taken only when no other format's sniffer claims the file (a generic table).
    several : bool
        Whether one object is read from several files (an ABAQUS report per part).
    """

    name: str
    description: str
    suffixes: tuple
    reader: object
    writer: object = None
    sniff: object = None
    kind: str = "spectra"
    fallback: bool = False
    several: bool = False

    def __repr__(self) -> str:
        return f"Format({self.name!r}, kind={self.kind!r}, suffixes={self.suffixes!r})"

    def read(self, path, **options):
        """The object in ``path`` (see the reader for the options)."""
        return _resolve(self.reader)(path, **options)

    def write(self, path, obj, **options) -> None:
        """Write ``obj`` to ``path`` in this format."""
        if self.writer is None:
            raise InputError(f"format {self.name}: clmfit reads it but does not write it")
        _resolve(self.writer)(path, obj, **options)

    def claims(self, head: str) -> bool:
        """Whether the sniffer says ``head`` (the first lines of a file) is this format."""
        return self.sniff is not None and bool(_resolve(self.sniff)(head))


_REGISTRY: dict[str, Format] = {}


def register_format(name: str, description: str, suffixes, reader, writer=None, sniff=None,
                    kind: str = "spectra", fallback: bool = False,
                    several: bool = False) -> Format:
    """Add (or replace) a format; returns its record (see :class:`Format`)."""
    fmt = Format(name, description, tuple(s.lower() for s in suffixes), reader, writer, sniff,
                 kind, fallback, several)
    _REGISTRY[name] = fmt
    return fmt


def formats(kind: str | None = None) -> tuple[Format, ...]:
    """The registered formats (of one kind), in registration order."""
    return tuple(f for f in _REGISTRY.values() if kind is None or f.kind == kind)


def format_names(kind: str | None = "spectra") -> tuple[str, ...]:
    """Names of the registered formats of one kind (for ``--format`` choices and messages)."""
    return tuple(f.name for f in formats(kind))


def find_format(path, name: str | None = None, kind: str | None = "spectra") -> Format:
    """The format of one file: by explicit ``name``, else its suffix, else its first lines.

    A suffix that one format alone claims decides; a suffix several claim (``.csv``) or none
    does leaves the choice to the sniffers: the one format that claims the file among those of
    the suffix, else among all of the kind; only then a fallback (a generic table).

    Parameters
    ----------
    path : str or os.PathLike
        The file (read only when sniffing is needed).
    name : str, optional
        An explicit format name; it wins.
    kind : str or None
        Only formats of this kind compete (None: every format).

    Raises
    ------
    InputError
        An unknown name, or a file that no format (or more than one) claims: one line naming
        the file and listing the known formats.
    """
    pool = formats(kind)
    if name is not None:
        for f in pool:
            if f.name == name:
                return f
        raise InputError(f"format {name!r}: unknown; known formats: {_known(pool)}")
    suffix = Path(path).suffix.lower()
    by_suffix = [f for f in pool if suffix and suffix in f.suffixes]
    if len(by_suffix) == 1:
        return by_suffix[0]
    head = _head(path, KIND_WHAT.get(kind, "a data file"))
    for fallback in (False, True):
        for candidates in (by_suffix, pool):
            found = [f for f in candidates if f.fallback == fallback and f.claims(head)]
            if len(found) == 1:
                return found[0]
            if len(found) > 1:
                raise InputError(f"{path}: could be {' or '.join(f.name for f in found)}; give "
                                 f"the format explicitly (known formats: {_known(pool)})")
    raise InputError(f"{path}: not a format clmfit knows; known formats: {_known(pool)}")


def as_paths(path) -> list:
    """``[path]`` for one path, the list for several (the readers of several files)."""
    if isinstance(path, (str, Path)) or hasattr(path, "__fspath__"):
        return [path]
    if not isinstance(path, list | tuple):
        check_path(path)  # None, a number, ...: refused naming the parameter
    return [check_path(p) for p in path]


def _head(path, what: str) -> str:
    from clmfit.io.text import read_text

    lines = read_text(path, what).splitlines()[:SNIFF_LINES]
    return "\n".join(lines)


def _known(pool) -> str:
    return ", ".join(f"{f.name} ({f.description})" for f in pool)


def _resolve(ref):
    if callable(ref):
        return ref
    module, _, function = str(ref).partition(":")
    return getattr(importlib.import_module(module), function)


# The formats of clmfit itself: each module's reader, writer and sniffer, imported on use.
# Readers of kind "spectra" take the options of clmfit.io.load_spectra and one path or a list.
register_format("spectra-csv", "spectra CSV v1, what clmfit soil writes", (".csv",),
                "clmfit.io.spectra_csv:load", "clmfit.io.spectra_csv:write_spectra",
                "clmfit.io.spectra_csv:sniff")
register_format("abaqus", "ABAQUS/CAE XY-data report of a steady-state dynamics run", (".rpt",),
                "clmfit.io.abaqus:load", "clmfit.io.abaqus_writer:write_abaqus_report",
                "clmfit.io.abaqus:sniff", several=True)
register_format("table", "generic table of nodal displacements, read with --columns",
                (".csv", ".tsv", ".dat"), "clmfit.io.table:load", None,
                "clmfit.io.table:sniff", fallback=True)
register_format("clmfit-dataset", "the training dataset of clmfit dataset", (".csv",),
                "clmfit.io.dataset_table:read_dataset", None, "clmfit.io.dataset_table:sniff",
                kind="dataset")
register_format("clmfit-dispersion", "dispersion curves CSV v1, what clmfit dispersion writes",
                (".csv",), "clmfit.io.dispersion_csv:load_dispersion",
                "clmfit.io.dispersion_csv:write_dispersion", "clmfit.io.dispersion_csv:sniff",
                kind="dispersion")

"""Build a report document from result objects and write it as HTML and PDF.

``build_report`` takes whatever results it is given and lets each section of
:data:`clmfit.report.sections.SECTIONS` report the ones it accepts; ``write_report`` writes
``<prefix>.html`` and ``<prefix>.pdf`` both through temporary files, renamed only when both
are complete.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime as _dt
import os
from pathlib import Path

from clmfit import __version__
from clmfit.checks import check_object, check_path, shown
from clmfit.errors import InputError
from clmfit.files.atomic import (
    STDOUT,
    atomic_write,
    check_output_path,
    file_key,
    signals_held,
)
from clmfit.provenance import KEY as PROVENANCE_KEY
from clmfit.provenance import provenance_of
from clmfit.report.document import Document, Heading, KeyValues
from clmfit.report.extended_sections import report_sections
from clmfit.report.sections import SECTIONS as _SECTIONS

SECTIONS = report_sections(_SECTIONS)

DEFAULT_TITLE = "clmfit report"


def report_date(now: _dt.datetime | None = None) -> str:
    """The report's date line, in UTC to the minute.

    Honours ``SOURCE_DATE_EPOCH`` [s since 1970] when set, for reproducible builds.

    Parameters
    ----------
    now : datetime.datetime, optional
        The time to print (default now, or ``SOURCE_DATE_EPOCH``).

    Returns
    -------
    str
        ``YYYY-MM-DD HH:MM UTC``.
    """
    if now is None:
        epoch = os.environ.get("SOURCE_DATE_EPOCH")
        if epoch and epoch.strip().isdigit():
            now = _dt.datetime.fromtimestamp(int(epoch), tz=_dt.UTC)
        else:
            now = _dt.datetime.now(tz=_dt.UTC)
    return now.astimezone(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")


def build_report(results, metadata: dict | None = None, title: str = DEFAULT_TITLE,
                 date: str | None = None, info: dict | None = None,
                 timings: dict | None = None, warnings: tuple = ()) -> Document:
    """The report of some results: the answer on page 1, the evidence, references, appendix.

    Page 1 (:mod:`clmfit.report.summary`) holds ``info``, every warning the results carry
    (their ``warnings`` attribute, e.g. a poor calibration fit) in one box, the soil, the
    parameters with the fit's verdict and the one-line finding of each later section. Then one
    section per result, the works cited, and an appendix with the provenance (versions, the
    input files' headers, ``metadata``, ``timings``).

    Parameters
    ----------
    results : iterable
        Result objects (None entries are skipped). Each is reported by the first section of
        :data:`~clmfit.report.sections.SECTIONS` that accepts it; sections appear in that
        list's order whatever the order given here.
    metadata : dict, optional
        Extra provenance shown in the appendix (label → text).
    title : str
        Title of the report.
    date : str, optional
        The date line (default: now, see :func:`report_date`).
    info : dict, optional
        ``project``, ``author``, ``checked_by``, ``note`` for page 1 (any may be missing).
    timings : dict, optional
        Stage → wall time [s], shown in the appendix on one line.
    warnings : tuple of str
        Further warnings for page 1 (inputs combined although they do not belong together).

    Returns
    -------
    Document

    Raises
    ------
    InputError
        When ``results`` is not a list, or no section reports one of the results.
    """
    from clmfit.report.refs import reference_rows, resolve
    from clmfit.report.summary import summary_blocks

    if not isinstance(results, list | tuple):
        raise InputError(f"results = {shown(results)}: expected a list of result objects",
                         field="results")
    results = [r for r in results if r is not None]
    placed: list[list] = [[] for _ in SECTIONS]
    for r in results:
        for i, section in enumerate(SECTIONS):
            if section.accepts(r):
                placed[i].append(r)
                break
        else:
            raise InputError(f"results: no report section for a {type(r).__name__}",
                             field="results")
    findings, evidence = [], []
    for section, items in zip(SECTIONS, placed, strict=True):
        for r in items:
            evidence.extend(section.blocks(r))
            line = section.headline(r) if section.headline else None
            if line:
                findings.append((section.name, line))
    if evidence and isinstance(evidence[0], Heading):  # page 1 is the answer alone
        evidence[0] = dataclasses.replace(evidence[0], new_page=True)
    page1 = summary_blocks(results, info or {}, findings, (*warnings, *_warnings(results)))
    blocks = [*page1, *evidence]
    blocks, cited = resolve(blocks)
    if cited:
        blocks += (Heading("References"), KeyValues(rows=reference_rows(cited)))
    blocks += (Heading("Appendix: inputs, versions, settings and timings"),
               *_provenance(results, metadata, timings))
    return Document(title=title, date=date or report_date(), blocks=tuple(blocks))


def _where(result) -> str:
    """Which part of the report a result's warnings belong to."""
    model = getattr(result, "model", None)
    if hasattr(result, "path"):
        return str(result.path)
    if model in ("clm", "lysmer") and hasattr(result, "data"):
        return "CLM calibration" if model == "clm" else "Lysmer analogue"
    return type(result).__name__.removesuffix("Study").lower() or "result"


def _warnings(results) -> tuple:
    """Every warning the results carry, each naming the part of the report it belongs to."""
    return tuple(f"{_where(r)}: {w}" for r in results
                 for w in (getattr(r, "warnings", None) or ()))


#: Label of the appendix row of wall times (the one line that changes from run to run besides
#: the date).
TIMINGS_LABEL = "wall time [s]"


def _provenance(results, metadata, timings=None):
    from importlib.metadata import version

    rows = [
        ("clmfit version", __version__),
        ("figures drawn with", f"matplotlib {version('matplotlib')}"),
    ]
    rows += [(str(k), str(v)) for k, v in (metadata or {}).items()]
    if timings:
        rows.append((TIMINGS_LABEL, "; ".join(f"{k} {v:.2f}" for k, v in timings.items())))
    yield KeyValues(rows=tuple(rows), caption="Report")
    seen = set()
    for r in results:
        source = getattr(r, "source", None)
        header = getattr(r, "metadata", None)
        if not source or source in seen or not isinstance(header, dict):
            continue
        seen.add(source)
        rows = tuple((str(k), str(v)) for k, v in header.items()
                     if k != PROVENANCE_KEY) or (("(none)", ""),)
        yield KeyValues(rows=rows, caption=f"Header metadata of {source}")
        p = provenance_of(r)
        if p is not None:
            yield KeyValues(rows=tuple(tuple(line.split(": ", 1)) if ": " in line
                                       else (line, "") for line in p.lines()),
                            caption=f"Provenance of {getattr(r, 'loaded_from', '') or source}")


#: File name stem of a report written into a folder (``-o out/``).
FOLDER_STEM = "report"
#: Longest report title [characters]: it heads every PDF page.
MAX_TITLE_CHARS = 200


def _is_folder_prefix(prefix: str) -> bool:
    return prefix.endswith(("/", os.sep)) or Path(prefix).is_dir()


def report_paths(prefix) -> tuple[Path, Path]:
    """The HTML and PDF files of the report ``-o PREFIX`` (and ``calibrate --report PREFIX``).

    ``PREFIX.html`` and ``PREFIX.pdf`` (a trailing ``.html`` or ``.pdf`` of ``PREFIX`` is
    dropped); when ``PREFIX`` is an existing folder or ends with ``/``,
    ``PREFIX/report.html`` and ``PREFIX/report.pdf``. Only computes the names: see
    :func:`check_writable` for the checks.

    Parameters
    ----------
    prefix : str or os.PathLike
        The report's ``-o`` prefix.

    Returns
    -------
    html, pdf : pathlib.Path
        The two files.

    Raises
    ------
    InputError
        An empty prefix, or ``-`` (standard output).
    """
    name = str(prefix)
    if not name.strip():
        raise InputError("report: empty file name prefix, expected e.g. reports/calibration")
    if name == STDOUT:
        raise InputError("-: a report is two files (HTML and PDF), it cannot go to standard "
                         "output; give a prefix, e.g. reports/calibration")
    if _is_folder_prefix(name):
        folder = Path(name)
        return folder / f"{FOLDER_STEM}.html", folder / f"{FOLDER_STEM}.pdf"
    stem = Path(name)
    if stem.suffix.lower() in (".html", ".pdf"):
        stem = stem.with_suffix("")
    if not stem.name or stem.name in (".", ".."):
        raise InputError(f"{name}: expected a file name prefix, e.g. reports/calibration")
    return stem.with_name(stem.name + ".html"), stem.with_name(stem.name + ".pdf")


def check_writable(prefix, option: str = "-o", inputs=()) -> tuple[Path, Path]:
    """Raise :class:`InputError` now if the report ``prefix`` cannot be written.

    Call it before any computation. The report's folder must exist, or be one folder to create
    in an existing, writable folder (``-o out/`` with ``out`` missing); neither file may be a
    folder or one of ``inputs``. Nothing is created.

    Parameters
    ----------
    prefix : str or os.PathLike
        The report's ``-o`` prefix.
    option : str
        The option that gave it, for the messages (default ``-o``).
    inputs : iterable of str or os.PathLike
        Input files the report must not overwrite.

    Returns
    -------
    (Path, Path)
        The HTML and PDF files (:func:`report_paths`).
    """
    html_path, pdf_path = report_paths(prefix)
    folder = html_path.parent
    where = f"{option} {html_path}"
    if folder.exists() and not folder.is_dir():
        raise InputError(f"{where}: {folder} is a file, expected a folder")
    if not folder.is_dir():
        parent = folder.parent
        if not _is_folder_prefix(str(prefix)) or not parent.is_dir():
            raise InputError(f"{where}: folder {folder} does not exist (a prefix ending with / "
                             "creates one folder in an existing one)")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise InputError(f"{where}: cannot create {folder}: folder {parent} is not writable")
    else:
        for p in (html_path, pdf_path):
            check_output_path(p, option)
    taken = {file_key(i) for i in inputs if i and str(i) != STDOUT}
    for p in (html_path, pdf_path):
        if file_key(p) in taken:
            raise InputError(f"{option} {p}: is an input file; give another prefix")
    return html_path, pdf_path


def write_report(doc: Document, prefix) -> tuple[Path, Path]:
    """Write ``<prefix>.html`` and ``<prefix>.pdf``; on any failure neither is left half-written.

    Both are rendered in memory first (the long part, which Ctrl-C or SIGTERM may interrupt
    with nothing on disk), then written to temporary files beside their targets with those
    signals held, and renamed at the end. The paths are those of :func:`report_paths`; a folder
    prefix whose folder is missing creates that one folder (removed again if writing fails).

    Parameters
    ----------
    doc : Document
        The report.
    prefix : str or os.PathLike
        The report's ``-o`` prefix.

    Returns
    -------
    (Path, Path)
        The HTML and PDF files written.
    """
    import io

    from clmfit.report.html import render_html
    from clmfit.report.pdf import render_pdf

    check_object(doc, "doc", Document)
    html_path, pdf_path = check_writable(check_path(prefix, "prefix"))
    text = render_html(doc)
    pdf = io.BytesIO()
    render_pdf(doc, pdf)
    folder = html_path.parent
    created = False
    try:
        with signals_held():
            created = not folder.is_dir()
            if created:
                folder.mkdir()
            with atomic_write(html_path) as fh_html, atomic_write(pdf_path, "wb") as fh_pdf:
                fh_pdf.write(pdf.getvalue())
                fh_html.write(text)
    except BaseException:
        if created:
            _remove_new_folder(folder, (html_path, pdf_path))
        raise
    return html_path, pdf_path


def _remove_new_folder(folder: Path, targets) -> None:
    """Remove the folder this report created, with its own temporary files (a batch may still
    hold them when the signal held over the writing is raised) and nothing else.
    """
    for target in targets:
        for tmp in folder.glob(f".{target.name}.*.tmp"):
            with contextlib.suppress(OSError):
                tmp.unlink()
    with contextlib.suppress(OSError):
        folder.rmdir()  # only if nothing else landed in it

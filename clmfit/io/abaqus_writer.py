"""Write text in the layout of an ABAQUS/CAE XY-data report (``.rpt``).

What :func:`clmfit.io.abaqus.read_abaqus_report` reads; used to make the example reports and
the test files. Numbers are printed as ABAQUS/CAE prints them (:func:`abaqus_number`).
"""

from __future__ import annotations

import math

from clmfit.files.atomic import atomic_write


def write_abaqus_report(path, tables, header: dict | None = None, title: str = "") -> None:
    """Write tables in the layout of an ABAQUS/CAE XY report (atomically).

    Parameters
    ----------
    path : str or os.PathLike
        Output file.
    tables : sequence of (freq, columns)
        Each table: the ``X`` values (frequency) and a list of ``(heading, values)``.
    header : dict, optional
        ``key: value`` lines of a header block before the first table (e.g. ``force_N``).
    title : str
        First line of the header block.
    """
    with atomic_write(path) as fh:
        if header or title:
            fh.write("*" * 80 + "\n")
            if title:
                fh.write(f"{title}\n")
            fh.write("\n")
            for k, v in (header or {}).items():
                fh.write(f"   {k}: {v}\n")
        for freq, columns in tables:
            widths = [max(19, len(h) + 4) for h, _ in columns]
            fh.write("\n\n" + "X".rjust(13) + " " * 6)
            fh.write("".join(h.center(w) for (h, _), w in zip(columns, widths, strict=True)))
            fh.write("\n\n")
            for r, f in enumerate(freq):
                fh.write(_aligned(f, 19))
                for (_, vals), w in zip(columns, widths, strict=True):
                    fh.write(_aligned(vals[r], w))
                fh.write("\n")
        fh.write("\n")


def abaqus_number(v: float) -> str:
    """A number as ABAQUS/CAE prints it: 6 significant digits, exponents in steps of 3.

    ``0.``, ``47.9749``, ``1.00994``, ``856.05E-06``, ``-12.4583E-09``, ``1.5E+03``.

    Parameters
    ----------
    v : float
        The number.

    Returns
    -------
    str
        The text.
    """
    if v == 0 or not math.isfinite(v):
        return "0." if v == 0 else repr(v)
    e = math.floor(math.log10(abs(v)))
    if -1 <= e < 3:
        return f"{v:.{max(0, 5 - e)}f}".rstrip("0")
    e3 = 3 * math.floor(e / 3)
    mant = round(v / 10.0**e3, 5 - (e - e3))
    if abs(mant) >= 1000:
        e3 += 3
        mant = round(v / 10.0**e3, 5)
    s = f"{mant:.{max(0, 5 - (math.floor(math.log10(abs(mant)))))}f}".rstrip("0")
    return f"{s}E{'+' if e3 >= 0 else '-'}{abs(e3):02d}"


def _aligned(v: float, width: int) -> str:
    """Right part of a fixed-width column, the decimal points of a column in line."""
    s = abaqus_number(v)
    point = s.index(".") if "." in s else len(s)
    left = width // 2 + 2
    return (" " * max(1, left - point) + s).ljust(width)

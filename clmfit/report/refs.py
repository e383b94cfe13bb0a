"""Numbered figures and cited references of a report.

Sections write a citation as :func:`cite` and a figure reference as :func:`fig`: both are
markers resolved by :func:`resolve` once the whole document is known, so the numbers follow the
reading order: figures ``Figure 1``, ``Figure 2``… in the order they appear, references ``[1]``,
``[2]``… in the order they are first cited. Only the references cited are listed.
"""

from __future__ import annotations

import dataclasses
import re

from clmfit.report.document import Figure, KeyValues, Notice, Paragraph, Table

#: The works a report may cite: key → the entry of the reference list.
REFERENCES = {
    "clm-paper": "G. Kouroussis et al. A Coupled Lumped Mass System for Soil Representation in "
                 "Railway Dynamics and Vibration Modelling.",
    "clm-2011": "G. Kouroussis, G. Gazetas, I. Anastasopoulos, C. Conti and O. Verlinden. "
                "Discrete modelling of vertical track–soil coupling for vehicle–track dynamics. "
                "Soil Dynamics and Earthquake Engineering, 31(12):1711–1723, 2011.",
    "clm-2015": "G. Kouroussis and O. Verlinden. Prediction of railway ground vibrations: "
                "accuracy of a coupled lumped mass model for representing the track/soil "
                "interaction. Soil Dynamics and Earthquake Engineering, 69:220–226, 2015.",
    "kausel": "E. Kausel and J. M. Roësset. Stiffness matrices for layered soils. Bulletin of "
              "the Seismological Society of America, 71(6):1743–1761, 1981.",
    "lysmer": "J. Lysmer and F. E. Richart. Dynamic response of footings to vertical loading. "
              "Journal of the Soil Mechanics and Foundations Division, ASCE, 92(SM1):65–91, "
              "1966.",
    "newmark": "N. M. Newmark. A method of computation for structural dynamics. Journal of the "
               "Engineering Mechanics Division, ASCE, 85(EM3):67–94, 1959.",
    "hertz": "H. Hertz. Über die Berührung fester elastischer Körper. Journal für die reine "
             "und angewandte Mathematik, 92:156–171, 1882.",
    "vectfit": "B. Gustavsen and A. Semlyen. Rational approximation of frequency domain "
               "responses by vector fitting. IEEE Transactions on Power Delivery, "
               "14(3):1052–1061, 1999.",
    "wolf": "J. P. Wolf. Foundation Vibration Analysis Using Simple Physical Models. "
            "Prentice Hall, Englewood Cliffs, 1994.",
    "mevergnies": "G. Kouroussis, O. Verlinden and C. Conti. Free field vibrations caused by "
                  "high-speed lines: measurement and time domain simulation. Soil Dynamics and "
                  "Earthquake Engineering, 31(4):692–707, 2011.",
}

_MARK = "\x1f"
_PATTERN = re.compile(f"{_MARK}(ref|fig):([^{_MARK}]*){_MARK}")


def cite(*keys: str) -> str:
    """The citation ``[i]`` (or ``[i], [j]``) of the works ``keys`` of :data:`REFERENCES`.

    Parameters
    ----------
    *keys : str
        Keys of :data:`REFERENCES`.

    Returns
    -------
    str
        Markers that :func:`resolve` numbers.
    """
    for k in keys:
        if k not in REFERENCES:
            raise KeyError(f"no reference {k!r}")
    return ", ".join(f"{_MARK}ref:{k}{_MARK}" for k in keys)


def fig(key: str) -> str:
    """``Figure i``: the figure whose :attr:`~clmfit.report.document.Figure.key` is ``key``.

    Parameters
    ----------
    key : str
        The figure's key.

    Returns
    -------
    str
        A marker that :func:`resolve` numbers.
    """
    return f"{_MARK}fig:{key}{_MARK}"


def resolve(blocks) -> tuple[tuple, list[str]]:
    """Number the figures and citations of ``blocks``.

    Parameters
    ----------
    blocks : sequence
        The document's blocks.

    Returns
    -------
    (tuple, list of str)
        The blocks with every marker replaced and every figure caption starting with
        ``Figure i.``; the keys of the works cited, in the order of their numbers.

    Raises
    ------
    KeyError
        A reference to a figure that is not in the blocks.
    """
    figures = {}
    for b in blocks:
        if isinstance(b, Figure):
            figures[b.key or f"#{len(figures)}"] = len(figures) + 1
    cited: list[str] = []

    def sub(text: str) -> str:
        def one(m):
            kind, key = m.groups()
            if kind == "fig":
                if key not in figures:
                    raise KeyError(f"no figure {key!r} in the report")
                return f"Figure {figures[key]}"
            if key not in cited:
                cited.append(key)
            return f"[{cited.index(key) + 1}]"

        return _PATTERN.sub(one, text).replace(_MARK, "")

    out, number = [], 0
    for b in blocks:
        if isinstance(b, Figure):
            number += 1
            b = dataclasses.replace(b, caption=f"Figure {number}. {sub(b.caption)}")
        elif isinstance(b, Paragraph):
            b = Paragraph(sub(b.text))
        elif isinstance(b, Table):
            b = dataclasses.replace(b, caption=sub(b.caption),
                                    rows=tuple(tuple(map(sub, r)) for r in b.rows))
        elif isinstance(b, KeyValues):
            b = KeyValues(tuple((sub(k), sub(v)) for k, v in b.rows), sub(b.caption))
        elif isinstance(b, Notice):
            b = Notice(sub(b.title), tuple(map(sub, b.items)))
        out.append(b)
    return tuple(out), cited


def reference_rows(cited) -> tuple:
    """The reference list of the works ``cited``: rows ``("[i]", entry)``.

    Parameters
    ----------
    cited : sequence of str
        Keys of :data:`REFERENCES`, in the order of their numbers.

    Returns
    -------
    tuple of (str, str)
        The rows.
    """
    return tuple((f"[{i}]", REFERENCES[k]) for i, k in enumerate(cited, start=1))

"""The vibration summary JSON (``clmfit vibration --json``) as a registered format: its reader,
writer and sniffer; the class and its strict reader live in :mod:`clmfit.vibration.summary`.
"""

from __future__ import annotations

from clmfit.vibration.summary import VibrationSummary, load_vibration_summary

#: The keys only a vibration summary has, together.
KEYS = ('"receivers"', '"band_hz"', '"rms_window_s"')


def read_vibration_summary(path) -> VibrationSummary:
    """The summary a vibration summary JSON holds (:func:`load_vibration_summary`).

    Parameters
    ----------
    path : str or os.PathLike
        The JSON file.

    Returns
    -------
    VibrationSummary
        The summary, with its provenance.
    """
    return load_vibration_summary(path)


def write_vibration_summary(path, summary: VibrationSummary) -> None:
    """Write ``summary`` as the JSON of ``clmfit vibration --json`` (atomically).

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    summary : VibrationSummary
        The summary.
    """
    summary.save(path)


def sniff(head: str) -> bool:
    """Whether the first lines of a file look like a vibration summary JSON.

    Parameters
    ----------
    head : str
        The first :data:`clmfit.files.formats.SNIFF_LINES` lines of a file.

    Returns
    -------
    bool
        A JSON object with the keys ``receivers``, ``band_hz`` and ``rms_window_s``.
    """
    return head.lstrip().startswith("{") and all(k in head for k in KEYS)


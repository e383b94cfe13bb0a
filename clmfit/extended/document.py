"""The extended CLM calibration JSON read strictly: its keys and the kind of every value.

:meth:`clmfit.extended.result.ExtendedCalibrationResult.from_dict` calls :func:`check_document`
first, so that an unknown key, a number written as a string or ``"version": true`` is refused
in one line naming the key, as the train files' reader refuses them.
"""

from __future__ import annotations

from clmfit.errors import InputError
from clmfit.extended.candidate import CANDIDATE_KEYS
from clmfit.files.json_params import check_keys, json_number

#: The keys of the calibration JSON (:meth:`ExtendedCalibrationResult.to_dict`), of its fit
#: block and their kinds; a reader refuses any other key, as the train files' reader does.
DOCUMENT_KEYS = ("format", "version", "model", "parameters", "realisation", "fit", "candidates",
                 "chosen", "source", "warnings", "curves", "provenance")
_FIT_NUMBERS = ("neighbours", "order", "fmin_hz", "fmax_hz", "n_frequencies", "n", "spacing_m",
                "tolerance", "impedance_rel_rms", "impedance_rel_max",
                "track_receptance_rel_rms", "track_receptance_rel_max", "passivity_margin")
_FIT_TEXTS = ("model", "weighting", "solver")
FIT_KEYS = (*_FIT_NUMBERS, *_FIT_TEXTS, "band_requested_hz", "met", "track")


def _number_or_null(value, where: str) -> None:
    """A recorded number: a JSON number, or null where none was computed."""
    if value is not None:
        json_number(value, where, "a number (or null)")


def _numbers_or_null(value, where: str) -> None:
    """A list (of lists) of recorded numbers, nulls allowed."""
    if not isinstance(value, list):
        raise InputError(f"{where}: expected a list of numbers")
    for i, v in enumerate(value):
        (_numbers_or_null if isinstance(v, list) else _number_or_null)(v, f"{where}[{i}]")


def check_document(doc: dict, name: str) -> None:
    """Refuse an extended calibration JSON with unknown keys or values of the wrong kind
    (a string where a number is written, a bool where a count is), naming the key.

    Parameters
    ----------
    doc : dict
        The parsed calibration JSON.
    name : str
        The file, for the messages.
    """
    check_keys(doc, DOCUMENT_KEYS, name)
    fit = doc.get("fit", {})
    if not isinstance(fit, dict):
        raise InputError(f"{name}: fit: expected an object")
    check_keys(fit, FIT_KEYS, f"{name}: fit")
    for k in _FIT_NUMBERS:
        _number_or_null(fit.get(k), f"{name}: fit.{k}")
    for k in _FIT_TEXTS:
        if not isinstance(fit.get(k, ""), str):
            raise InputError(f"{name}: fit.{k}: {fit[k]!r}, expected a string")
    if not isinstance(fit.get("met", False), bool):
        raise InputError(f"{name}: fit.met: {fit['met']!r}, expected true or false")
    band = fit.get("band_requested_hz", [None, None])
    if not (isinstance(band, list) and len(band) == 2):
        raise InputError(f"{name}: fit.band_requested_hz: expected [fmin, fmax] [Hz]")
    _numbers_or_null(band, f"{name}: fit.band_requested_hz")
    track = fit.get("track", {})
    if not isinstance(track, dict):
        raise InputError(f"{name}: fit.track: expected an object of track parameters")
    for k, v in track.items():
        if not isinstance(v, str):
            json_number(v, f"{name}: fit.track.{k}")
    chosen = doc.get("chosen", 0)
    if isinstance(chosen, bool) or not isinstance(chosen, int):
        raise InputError(f"{name}: chosen: {chosen!r}, expected the index of a candidate")
    candidates = doc.get("candidates", [])
    if not (isinstance(candidates, list) and all(isinstance(c, dict) for c in candidates)):
        raise InputError(f"{name}: candidates: expected a list of objects")
    for i, c in enumerate(candidates):
        check_keys(c, CANDIDATE_KEYS, f"{name}: candidates[{i}]")
        for k, v in c.items():
            if k != "solver":
                _number_or_null(v, f"{name}: candidates[{i}].{k}")
    warnings = doc.get("warnings", [])
    if not (isinstance(warnings, list) and all(isinstance(w, str) for w in warnings)):
        raise InputError(f"{name}: warnings: expected a list of strings")
    curves = doc.get("curves", {})
    if not isinstance(curves, dict):
        raise InputError(f"{name}: curves: expected an object")
    check_keys(curves, ("freq_hz", "theta", "data"), f"{name}: curves")
    for k in ("freq_hz", "theta"):
        if k in curves:
            _numbers_or_null(curves[k], f"{name}: curves.{k}")
    data = curves.get("data", {})
    if not isinstance(data, dict):
        raise InputError(f"{name}: curves.data: expected an object {{re, im}}")
    check_keys(data, ("re", "im"), f"{name}: curves.data")
    for k, v in data.items():
        _numbers_or_null(v, f"{name}: curves.data.{k}")

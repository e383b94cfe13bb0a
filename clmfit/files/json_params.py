"""Small JSON parameter files (track, vehicle, calibration): reading and checking their keys."""

from __future__ import annotations

import math
from dataclasses import fields

from clmfit.checks import check_fields
from clmfit.errors import InputError
from clmfit.files.text import read_json


def read_json_object(path, what: str) -> dict:
    """The JSON object in ``path``; ``what`` names its content in error messages.

    Parameters
    ----------
    path : str or os.PathLike
        The JSON file.
    what : str
        Its content in words (e.g. ``"track parameters"``).

    Returns
    -------
    dict
        The object.

    Raises
    ------
    InputError
        Missing file, not text, invalid JSON (with the line), or not a JSON object.
    """
    name = str(path)
    doc = read_json(path, f"a JSON file of {what}")
    if not isinstance(doc, dict):
        raise InputError(f"{name}: expected a JSON object of {what}")
    return doc


def check_keys(values: dict, known, source: str, note: str = "") -> None:
    """Raise :class:`InputError` naming the keys of ``values`` that are not in ``known``
    (and ``note``, a parenthesis after the list of the known ones).

    Parameters
    ----------
    values : dict
        The mapping read.
    known : iterable of str
        The keys accepted.
    source : str
        The file or object, for the message.
    note : str
        Added in brackets after the known keys (default none).
    """
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise InputError(f"{source}: unknown key(s) {', '.join(unknown)}; expected some of "
                         f"{', '.join(known)}" + (f" ({note})" if note else ""))


def json_number(value, where: str, what: str = "a number in SI units") -> float:
    """A finite JSON number (not a bool, not a string) as a float.

    Parameters
    ----------
    value : object
        The JSON value.
    where : str
        The file and key, for the message.
    what : str
        What was expected, for the message (default ``"a number in SI units"``).

    Returns
    -------
    float
        The number.

    Raises
    ------
    InputError
        ``"{where}: {value!r}, expected {what}"``.
    """
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"{where}: {value!r}, expected {what}")
    return float(value)


def json_numbers(value, where: str, what: str = "numbers in SI units") -> list[float]:
    """A non-empty JSON list of finite numbers (:func:`json_number`) as floats.

    Parameters
    ----------
    value : object
        The JSON value.
    where : str
        The file and key, for the message.
    what : str
        What was expected, for the message (default ``"numbers in SI units"``).

    Returns
    -------
    list of float
        The numbers.
    """
    if not isinstance(value, list) or not value:
        raise InputError(f"{where}: expected a non-empty list of {what}")
    return [json_number(x, f"{where}[{i}]", what) for i, x in enumerate(value)]


def numeric_fields(values: dict, cls, source: str, required=()) -> dict:
    """Check ``values`` against the fields of dataclass ``cls``; return them as floats.

    Unknown keys, missing ``required`` keys and non-numbers raise :class:`InputError`.

    Parameters
    ----------
    values : dict
        The mapping read.
    cls : type
        A dataclass whose fields are the keys accepted.
    source : str
        The file or object, for the messages.
    required : collection of str
        Keys that must be present.

    Returns
    -------
    dict of str to float
        The values.
    """
    check_keys(values, sorted(f.name for f in fields(cls)), source)
    missing = [k for k in required if k not in values]
    if missing:
        raise InputError(f"{source}: missing key(s) {', '.join(missing)} (SI units)")
    clean = {}
    for k, v in values.items():
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise InputError(f"{source}: {k} = {v!r}, expected a number in SI units")
        clean[k] = float(v)
    return clean


def check_physical(obj, source: str, may_be_zero=(), text=()) -> None:
    """Every numeric field of dataclass ``obj`` (or of a mapping of fields) finite and
    positive (>= 0 for ``may_be_zero``; ``text`` the string fields of a mapping):
    :func:`clmfit.checks.check_fields`.

    Parameters
    ----------
    obj : dataclass instance or dict
        The fields to check.
    source : str
        The file or object, for the message.
    may_be_zero : collection of str
        Fields that may be zero (dampings).
    text : collection of str
        String fields of a mapping, left alone.
    """
    check_fields(obj, source, may_be_zero, text=text)

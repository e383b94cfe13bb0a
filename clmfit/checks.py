"""Checks of user-given arguments shared by every layer: counts, numbers, frequency grids,
objects, and the value objects' own fields.

The public functions check their arguments here, at the entry, so that a wrong type or value
is one :class:`~clmfit.errors.InputError` naming the parameter (``speed_kmh = -3: expected
...``, its ``field`` the parameter), not an AttributeError deep inside. The command line maps
the parameter to its option (:mod:`clmfit.cli._fields`).
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Mapping
from dataclasses import fields

import numpy as np

from clmfit.errors import InputError

#: Highest frequency any frequency grid may hold [Hz]: railway ground vibration and track
#: dynamics end well below it (rail modes near 1-2 kHz); above it the soil and track numerics
#: are not meant to hold (e^{-ikr} and ω² m overflow or lose every digit).
MAX_FREQ_HZ = 1e5
#: Plausible sleeper pitch of a track [m]: the range of a track file's ``spacing`` and of a
#: ``--spacing`` option (60, in cm, is refused; the library takes isolated foundations farther
#: apart).
SPACING_LIMITS_M = (0.1, 5.0)


def shown(value) -> str:
    """A short description of ``value`` for a message: its repr, or the type and shape.

    Parameters
    ----------
    value : object
        The value a message is about.

    Returns
    -------
    str
        Its repr when at most 40 characters, else its type (and an array's shape).
    """
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    if isinstance(value, Mapping):
        return f"a {type(value).__name__}"
    text = repr(value)
    return text if len(text) <= 40 else f"a {type(value).__name__}"


def is_number(value) -> bool:
    """True for a real number (int, float, numpy's), False for bool, str, None, arrays.

    Parameters
    ----------
    value : object
        Anything.

    Returns
    -------
    bool
        Whether ``value`` is a real number that is not a bool.
    """
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def check_count(value, name: str, lo: int, hi: int | None = None) -> int:
    """``value`` as an int if it is an integer in [lo, hi]; :class:`InputError` otherwise.

    ``name`` is what the message calls it (an option such as ``--max-iter`` or ``--seed``).

    Parameters
    ----------
    value : object
        What was given; an int or numpy integer, never a bool.
    name : str
        The option's name in the message (e.g. ``--seed``).
    lo : int
        Smallest accepted value.
    hi : int, optional
        Largest accepted value (default no upper limit).

    Returns
    -------
    int
        ``value`` as a Python int.
    """
    ok = isinstance(value, int | np.integer) and not isinstance(value, bool)
    if not ok or value < lo or (hi is not None and value > hi):
        span = f"from {lo} to {hi}" if hi is not None else f">= {lo}"
        raise InputError(f"{name} {value}: expected an integer {span}")
    return int(value)


def check_integer(value, name: str, lo: int | None = None, hi: int | None = None) -> int:
    """``value`` as an int (a Python or numpy integer, not a bool nor a float) in [lo, hi].

    Parameters
    ----------
    value : object
        What was given; an int or numpy integer, never a bool nor a float.
    name : str
        The parameter's name, for the message and the error's ``field``.
    lo, hi : int, optional
        Smallest and largest accepted values (default no limit).

    Returns
    -------
    int
        ``value`` as a Python int.

    Raises
    ------
    InputError
        ``name = 2.5: expected an integer >= 1``; its ``field`` is ``name``.
    """
    ok = isinstance(value, int | np.integer) and not isinstance(value, bool)
    if not ok or (lo is not None and value < lo) or (hi is not None and value > hi):
        span = (f" from {lo} to {hi}" if lo is not None and hi is not None
                else f" >= {lo}" if lo is not None else f" <= {hi}" if hi is not None else "")
        raise InputError(f"{name} = {shown(value)}: expected an integer{span}", field=name)
    return int(value)


def check_number(value, name: str, lo: float | None = None, hi: float | None = None, *,
                 above: bool = False, unit: str = "", what: str = "") -> float:
    """``value`` as a float if it is a finite real number in [lo, hi] (lo excluded if ``above``).

    Parameters
    ----------
    value : object
        What the caller gave.
    name : str
        The parameter's name, for the message and the error's ``field``.
    lo, hi : float, optional
        Bounds.
    above : bool
        ``lo`` itself is refused (a positive quantity: ``lo=0, above=True``).
    unit : str
        The unit, in brackets after the bounds (``"km/h"``).
    what : str
        What is expected instead of "a finite number" (``"a speed"``).

    Returns
    -------
    float
        ``value``.

    Raises
    ------
    InputError
        ``speed_kmh = -3: expected a speed > 0 [km/h]``; its ``field`` is ``name``.
    """
    ok = is_number(value) and math.isfinite(value)
    if ok:
        ok = ((lo is None or value > lo or (value == lo and not above))
              and (hi is None or value <= hi))
    if not ok:
        bound = []
        if lo is not None:
            bound.append(f"{'>' if above else '>='} {lo:g}")
        if hi is not None:
            bound.append(f"<= {hi:g}")
        want = (what or "a finite number") + (" " + " and ".join(bound) if bound else "")
        raise InputError(f"{name} = {shown(value)}: expected {want}"
                         + (f" [{unit}]" if unit else ""), field=name)
    return float(value)


def check_frequencies(freq_hz, name: str = "freq_hz", hi: float = MAX_FREQ_HZ,
                      lo: float = 0.0, lo_included: bool = False) -> np.ndarray:
    """``freq_hz`` as a 1-D float array of finite frequencies in (lo, hi] [Hz].

    A scalar counts as one frequency; ``lo_included`` lets ``lo`` itself in.

    Parameters
    ----------
    freq_hz : float or array_like
        The frequencies given [Hz].
    name : str
        The parameter's name, for the message and the error's ``field`` (default ``"freq_hz"``).
    hi : float
        Largest accepted frequency [Hz] (default :data:`MAX_FREQ_HZ`).
    lo : float
        Lower limit [Hz], excluded unless ``lo_included`` (default 0).
    lo_included : bool
        Accept ``lo`` itself (default False).

    Returns
    -------
    numpy.ndarray, shape (nf,)
        The frequencies as floats [Hz].

    Raises
    ------
    InputError
        Not numbers, not 1-D, empty, NaN or out of the range; its ``field`` is ``name``.
    """
    f = np.atleast_1d(as_array(freq_hz, name))
    if f.ndim != 1 or f.size == 0:
        raise InputError(f"{name} = {shown(freq_hz)}: expected a non-empty 1-D array of "
                         "frequencies [Hz]", field=name)
    above = (f >= lo) if lo_included else (f > lo)
    bad = ~(np.isfinite(f) & above & (f <= hi))
    if bad.any():
        low = f"{'>=' if lo_included else '>'} {lo:g}"
        raise InputError(f"{name}: {f[bad][0]:g} Hz, expected finite frequencies {low} and at "
                         f"most {hi:g} Hz", field=name)
    return f


def as_array(value, name: str, where: str = "", complex_ok: bool = False) -> np.ndarray:
    """``value`` as a float array (complex with ``complex_ok``), or :class:`InputError`.

    Refuses what is not numbers (None, strings, objects, booleans); ``where`` (the object
    or file) starts the message.

    Parameters
    ----------
    value : object
        What was given: a number, a sequence or an array.
    name : str
        The parameter's name, for the message and the error's ``field``.
    where : str
        The object or file the value belongs to, prefixed to the message (default none).
    complex_ok : bool
        Accept complex numbers and return a complex array (default False: real only).

    Returns
    -------
    numpy.ndarray
        A float (or complex) copy of ``value``.
    """
    kinds = "iufc" if complex_ok else "iuf"
    try:
        a = np.asarray(value)
    except (TypeError, ValueError):  # ragged nested lists
        a = np.array(None)
    if a.dtype.kind not in kinds:
        want = "numbers" if complex_ok else "real numbers"
        raise InputError((f"{where}: " if where else "")
                         + f"{name} = {shown(value)}: expected an array of {want}", field=name)
    return a.astype(complex if complex_ok else float)


def check_flag(value, name: str) -> bool:
    """``value`` if it is a bool (Python's or numpy's); :class:`InputError` otherwise.

    Parameters
    ----------
    value : object
        What was given.
    name : str
        The parameter's name, for the message and the error's ``field``.

    Returns
    -------
    bool
        ``value`` as a Python bool.
    """
    if not isinstance(value, bool | np.bool_):
        raise InputError(f"{name} = {shown(value)}: expected True or False", field=name)
    return bool(value)


def check_object(value, name: str, cls, load=None, where: str = ""):
    """``value`` if it is a ``cls``; the object ``load`` reads when it is a path.

    Parameters
    ----------
    value : object
        What the caller gave.
    name : str
        The parameter's name.
    cls : type or tuple of types
        What is expected.
    load : callable, optional
        ``load(path)``: the object of a file, for a ``str`` or ``os.PathLike`` value.
    where : str
        What the message starts with (the object whose field it is), if anything.

    Returns
    -------
    object
        ``value``, or what ``load`` read.

    Raises
    ------
    InputError
        ``track = a dict: expected a TrackParameters``; its ``field`` is ``name``.
    """
    if isinstance(value, cls):
        return value
    if load is not None and isinstance(value, str | os.PathLike):
        return load(value)
    names = " or ".join(c.__name__ for c in (cls if isinstance(cls, tuple) else (cls,)))
    also = " or the path of its file" if load is not None else ""
    raise InputError((f"{where}: " if where else "")
                     + f"{name} = {shown(value)}: expected a {names}{also}", field=name)


def check_path(value, name: str = "path"):
    """``value`` if it is a path (a ``str`` or ``os.PathLike``); :class:`InputError` otherwise.

    An int would be taken for an open file descriptor by :func:`os.stat`, None and lists fail
    deep inside: all are refused here, naming the parameter.

    Parameters
    ----------
    value : object
        What was given.
    name : str
        The parameter's name, for the message and the error's ``field`` (default ``"path"``).

    Returns
    -------
    str or os.PathLike
        ``value`` itself.
    """
    if isinstance(value, str | os.PathLike):
        return value
    raise InputError(f"{name} = {shown(value)}: expected the path of a file (a str or "
                     "os.PathLike)", field=name)


def check_fields(obj, source: str, may_be_zero=(), signed=(), text=()) -> None:
    """Every numeric field of ``obj`` a finite number, positive unless said otherwise.

    The one check of a parameter set's fields, for its construction and for the file that
    gives them (then ``source`` is the file), so that both say the same.

    Parameters
    ----------
    obj : dataclass instance or mapping
        The parameter set, or ``{field: value}`` read from a file.
    source : str
        What the message starts with: the class, or the file.
    may_be_zero : iterable of str
        Fields that may be 0 (dampings).
    signed : iterable of str
        Fields of any sign (only finite).
    text : iterable of str
        Fields that are strings (a choice, checked by its owner); a dataclass's fields
        declared ``str`` are always among them.

    Raises
    ------
    InputError
        ``source: m_s = nan, expected a positive number (SI units)``; ``field`` the field.
    """
    if isinstance(obj, Mapping):
        values, skip = obj, set(text)
    else:
        values = {f.name: getattr(obj, f.name) for f in fields(obj)}
        skip = set(text) | {f.name for f in fields(obj) if f.type in (str, "str")}
    for name, v in values.items():
        if name in skip:
            continue
        if not is_number(v):
            raise InputError(f"{source}: {name} = {shown(v)}, expected a number in SI units",
                             field=name)
        positive = name not in may_be_zero and name not in signed
        if not math.isfinite(v) or (name not in signed and (v < 0 or (positive and v == 0))):
            want = ("a finite number" if name in signed else
                    "a positive number" if positive else "a number >= 0")
            raise InputError(f"{source}: {name} = {float(v)!r}, expected {want} (SI units)",
                             field=name)


def optional_number(value, name: str, **bounds) -> float | None:
    """None, or :func:`check_number` of ``value``.

    Parameters
    ----------
    value : object
        What was given; None passes through.
    name : str
        The parameter's name, for the message.
    **bounds
        Keyword arguments of :func:`check_number` (``lo``, ``hi``, ``above``, ``unit``, ``what``).

    Returns
    -------
    float or None
        The checked number, or None.
    """
    return None if value is None else check_number(value, name, **bounds)

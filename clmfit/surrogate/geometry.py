"""Which foundation model the networks were trained on, and the check that refuses spectra of
another one.

A weights file's ``info.settings`` records the row's dimensions (``geometry``: spacing_m, n,
patch_x_m, patch_y_m) and, since the rigid foundations, the foundation model (``foundation``:
foundation, receiver, footprint, rails); a file without the latter was trained on today's
defaults (flexible, mean, rail-seat, one rail). The spectra CSV records the same keys in its
header (a file without them, e.g. an FE export, is taken as those defaults).
"""

from __future__ import annotations

from dataclasses import asdict

from clmfit.errors import InputError

#: The numeric dimensions of :class:`clmfit.soil.FoundationGeometry` (``settings.geometry``).
DIMENSIONS = ("spacing_m", "n", "patch_x_m", "patch_y_m")
#: Its model fields (``settings.foundation``) and their defaults.
MODEL_DEFAULTS = {"foundation": "flexible", "receiver": "mean", "footprint": "rail-seat",
                  "rails": 1, "welded": False}
#: The model fields that change what X_j means (the footprint's name is descriptive only).
COMPARED = ("foundation", "receiver", "rails", "welded")


def split_geometry(geometry) -> tuple[dict, dict]:
    """(dimensions, model) of a :class:`clmfit.soil.FoundationGeometry` (or
    :class:`clmfit.soil.FoundationRow`), as the settings keep them.

    Parameters
    ----------
    geometry : FoundationGeometry or FoundationRow
        The foundations of the soil model.

    Returns
    -------
    dimensions, model : dict
        The sizes [m] and the foundation model.
    """
    d = {**MODEL_DEFAULTS, **asdict(geometry)}
    return ({k: d[k] for k in DIMENSIONS}, {k: d[k] for k in MODEL_DEFAULTS})


def trained_model(settings: dict | None) -> dict:
    """The foundation model the weights' ``settings`` record (defaults where absent).

    Parameters
    ----------
    settings : dict or None
        The ``settings`` of a weights file.

    Returns
    -------
    dict
        The foundation model.
    """
    rec = (settings or {}).get("foundation") or {}
    return {**MODEL_DEFAULTS, **rec}


def check_model_block(block, where: str) -> None:
    """Raise :class:`InputError` unless ``block`` is a valid ``settings.foundation`` object.

    Parameters
    ----------
    block : object
        The parsed JSON value.
    where : str
        Where it is, for the message (``weights.json: info.settings``).
    """
    from clmfit.soil.foundations import FOUNDATIONS, RECEIVERS

    allowed = {"foundation": FOUNDATIONS, "receiver": RECEIVERS, "rails": (1, 2),
               "welded": (True, False)}
    if not isinstance(block, dict):
        raise InputError(f"{where}.foundation is {type(block).__name__}, expected an object "
                         "{\"foundation\": \"flexible\", \"receiver\": \"mean\", ...}")
    for k, v in block.items():
        if k not in MODEL_DEFAULTS:
            raise InputError(f"{where}.foundation.{k}: unknown, expected "
                             f"{', '.join(MODEL_DEFAULTS)}")
        if k == "footprint":
            ok = isinstance(v, str) and v != ""
        else:
            ok = v in allowed[k] and isinstance(v, bool) == (k == "welded")
        if not ok:
            shown = " or ".join(str(a) for a in allowed.get(k, ("a name",)))
            raise InputError(f"{where}.foundation.{k} is {v!r}, expected {shown}")


def spectra_model(metadata: dict) -> dict:
    """The foundation model a spectra header states (defaults where absent).

    Parameters
    ----------
    metadata : dict
        A spectra file's header.

    Returns
    -------
    dict
        ``foundation``, ``receiver``, ``rails`` and the other keys of :data:`MODEL_DEFAULTS`.
    """
    out = dict(MODEL_DEFAULTS)
    for k in MODEL_DEFAULTS:
        if k in metadata:
            out[k] = metadata[k]
    try:
        out["rails"] = int(float(out["rails"]))
    except (TypeError, ValueError):
        pass
    out["welded"] = metadata.get("coupling", "free") == "welded"
    return out


def check_spectra_model(metadata: dict, settings: dict | None, source: str = "spectra") -> None:
    """Refuse spectra of another foundation model than the networks were trained on.

    Parameters
    ----------
    metadata : dict
        The spectra's header.
    settings : dict or None
        The weights' ``info.settings``.
    source : str
        The spectra's name, for the message.

    Raises
    ------
    InputError
        One line: what the file says and what the weights were trained on.
    """
    trained, stated = trained_model(settings), spectra_model(metadata)
    diffs = [f"{k} {stated[k]} in the file, {trained[k]} in the weights" for k in COMPARED
             if str(stated[k]) != str(trained[k])]
    if diffs:
        raise InputError(f"{source}: the networks were trained on another foundation model ("
                         + "; ".join(diffs) + "): they do not answer for these spectra; "
                         "calibrate them directly (clmfit report --no-networks), or train the "
                         "networks on a dataset of this foundation model")

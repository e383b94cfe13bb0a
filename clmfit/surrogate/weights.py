"""The weights file: five networks, their scales and provenance, as JSON (never pickle).

Layout (version 2)::

    {
      "format": "clmfit-surrogate-weights", "version": 2, "clmfit_version": "...",
      "parameters": ["m_f", "k_f", "d_f", "k_c", "d_c"],
      "inputs": ["E_pa", "rho_kgm3", "nu", "beta_s"],
      "input_scales": [4e8, 2600, 0.45, 0.0013],
      "training_range": {"E_pa": [min, max], ...},
      "networks": {"m_f": {"W1": [[...H...] x 5], "W2": [...H+1...],
                           "output_offset": -100.1, "output_scale": 155.7,
                           "clip_at_zero": true, "target": "m_f_unc", "why": "..."}, ...},
      "info": {geometry, band, dataset checksum, seed, validation errors, ...}
    }

``W1``'s last row and ``W2``'s last entry are the biases: parameter =
offset + scale · sigm([sigm([x, 1] · W1), 1] · W2) with x = inputs / input_scales, then
max(0, ·) where ``clip_at_zero`` is true. Version 1 files (no ``clip_at_zero``: no clipping)
are still read; a clmfit that reads only version 1 refuses version 2 files rather than
returning the negative m_f of a clipped network.
"""

from __future__ import annotations

import json
import math
from dataclasses import fields
from importlib import resources

import numpy as np

from clmfit import __version__
from clmfit.errors import InputError
from clmfit.files.atomic import atomic_write
from clmfit.files.text import parse_json, read_json
from clmfit.model import PARAMETER_NAMES
from clmfit.surrogate.mlp import Network
from clmfit.surrogate.predictor import INPUT_NAMES, Surrogate

FORMAT = "clmfit-surrogate-weights"
VERSION = 2
#: Versions :func:`surrogate_from_dict` reads (version 1 has no ``clip_at_zero``).
READABLE_VERSIONS = (1, 2)
#: Why a network is clipped at zero, written next to ``clip_at_zero`` in the file.
CLIP_REASON = (
    "trained on m_f_unc, the m_f of the same fit without the constraint m_f >= 0: a smooth "
    "function of the soil, where the constrained m_f has a kink at 0 (held at its bound for "
    "most stiff soils). The fit is a strictly convex least-squares problem, so the constrained "
    "m_f is exactly max(0, m_f_unc); the prediction is max(0, network)."
)
#: File name of the weights shipped inside the package (clmfit/data/).
SHIPPED = "weights.json"


def surrogate_to_dict(model: Surrogate) -> dict:
    """The JSON-ready dict of a :class:`Surrogate` (see the module docstring).

    Parameters
    ----------
    model : Surrogate
        The networks.

    Returns
    -------
    dict
        The weights file's content.
    """
    return {
        "format": FORMAT,
        "version": VERSION,
        "clmfit_version": __version__,
        "parameters": list(PARAMETER_NAMES),
        "inputs": list(INPUT_NAMES),
        "input_scales": model.input_scales.tolist(),
        "training_range": {
            name: model.training_range[i].tolist() for i, name in enumerate(INPUT_NAMES)
        },
        "networks": {
            name: {
                "W1": net.W1.tolist(),
                "W2": net.W2.tolist(),
                "output_offset": float(model.output_offsets[k]),
                "output_scale": float(model.output_scales[k]),
                "clip_at_zero": bool(model.clip_at_zero[k]),
                **({"target": f"{name}_unc", "why": CLIP_REASON}
                   if model.clip_at_zero[k] else {}),
            }
            for k, (name, net) in enumerate(zip(PARAMETER_NAMES, model.networks, strict=True))
        },
        "info": _jsonable(model.info),
    }


def save_weights(path, model: Surrogate) -> None:
    """Write the weights file atomically (JSON, numbers written to round-trip exactly).

    Parameters
    ----------
    path : str or os.PathLike
        The JSON file to write (replaced atomically).
    model : Surrogate
        The networks.
    """
    text = json.dumps(surrogate_to_dict(model), indent=1, allow_nan=False)
    with atomic_write(path) as fh:
        fh.write(text + "\n")


def surrogate_from_dict(d, source: str = "weights") -> Surrogate:
    """Validate a weights dict and build the :class:`Surrogate`.

    Parameters
    ----------
    d : dict
        The parsed weights file.
    source : str
        The file, for the messages (default ``"weights"``).

    Returns
    -------
    Surrogate
        The networks.

    Raises
    ------
    InputError
        Wrong format or version, missing keys, wrong shapes or non-finite numbers.
    """
    if not isinstance(d, dict) or d.get("format") != FORMAT:
        raise InputError(f"{source}: not a clmfit weights file (expected \"format\": \"{FORMAT}\")")
    if d.get("version") not in READABLE_VERSIONS:
        raise InputError(
            f"{source}: weights format version {d.get('version')!r}, this clmfit "
            f"{__version__} reads version(s) {', '.join(map(str, READABLE_VERSIONS))}"
        )
    for key, want in (("parameters", PARAMETER_NAMES), ("inputs", INPUT_NAMES)):
        if tuple(d.get(key, ())) != tuple(want):
            raise InputError(f"{source}: \"{key}\" is {d.get(key)!r}, expected {list(want)}")
    scales = _array(d, "input_scales", source, (4,))
    if np.any(scales <= 0):
        raise InputError(f"{source}: \"input_scales\" must be positive")
    tr = d.get("training_range")
    if not isinstance(tr, dict) or set(tr) != set(INPUT_NAMES):
        raise InputError(
            f"{source}: \"training_range\" must give [min, max] for {list(INPUT_NAMES)}"
        )
    rng = np.vstack([_array(tr, name, f"{source}: training_range", (2,)) for name in INPUT_NAMES])
    for name, (lo, hi) in zip(INPUT_NAMES, rng, strict=True):
        if lo > hi:
            raise InputError(f"{source}: training_range.{name} is [{lo:g}, {hi:g}], expected "
                             "[min, max]")
    nets = d.get("networks")
    if not isinstance(nets, dict) or set(nets) != set(PARAMETER_NAMES):
        raise InputError(f"{source}: \"networks\" must hold one network for each of "
                         f"{list(PARAMETER_NAMES)}")
    networks, offsets, out_scales, clip = [], [], [], []
    for name in PARAMETER_NAMES:
        nd = nets[name]
        where = f"{source}: network {name}"
        if not isinstance(nd, dict):
            raise InputError(
                f"{where}: expected an object with W1, W2, output_offset, output_scale"
            )
        W1 = _array(nd, "W1", where, None)
        if W1.ndim != 2 or W1.shape[0] != len(INPUT_NAMES) + 1 or W1.shape[1] < 1:
            raise InputError(f"{where}: W1 has shape {W1.shape}, expected "
                             f"({len(INPUT_NAMES) + 1}, H)")
        W2 = _array(nd, "W2", where, (W1.shape[1] + 1,))
        networks.append(Network(W1, W2))
        offsets.append(float(_array(nd, "output_offset", where, ())))
        s = float(_array(nd, "output_scale", where, ()))
        if s == 0:
            raise InputError(f"{where}: output_scale must not be zero")
        out_scales.append(s)
        c = nd.get("clip_at_zero", False)
        if not isinstance(c, bool):
            raise InputError(f"{where}: \"clip_at_zero\" must be true or false")
        clip.append(c)
    info = d.get("info", {})
    if not isinstance(info, dict):
        raise InputError(f"{source}: \"info\" must be an object")
    check_info(info, source)
    return Surrogate(tuple(networks), scales, np.array(offsets), np.array(out_scales), rng, info,
                     tuple(clip))


def load_weights(path=None) -> Surrogate:
    """Read a weights file; without a path, the weights shipped with clmfit.

    The file is read with :func:`clmfit.files.text.read_json` (bounded size, line length, nesting
    and number length).

    Parameters
    ----------
    path : str or os.PathLike, optional
        The weights JSON (default the shipped weights).

    Returns
    -------
    Surrogate
        The networks.

    Raises
    ------
    InputError
        Missing file, invalid JSON, or anything :func:`surrogate_from_dict` rejects.
    """
    if path is None:
        source = f"clmfit/data/{SHIPPED}"
        try:
            text = resources.files("clmfit").joinpath("data", SHIPPED).read_text(encoding="utf-8")
        except FileNotFoundError:
            raise InputError(f"{source}: no weights shipped with this installation; "
                             "train some with 'clmfit train' and pass --weights") from None
        d = parse_json(text, source)
    else:
        source = str(path)
        d = read_json(path, "a weights JSON file")
    return surrogate_from_dict(d, source)


def _array(d: dict, key: str, where: str, shape) -> np.ndarray:
    if key not in d:
        raise InputError(f"{where}: missing \"{key}\"")
    if not _numbers_only(d[key]):
        raise InputError(f"{where}: \"{key}\" must hold numbers only")
    try:
        a = np.asarray(d[key], dtype=float)
    except (TypeError, ValueError):  # ragged nested lists
        raise InputError(f"{where}: \"{key}\" must be a number or a rectangular array of "
                         "numbers") from None
    if shape is not None and a.shape != tuple(shape):
        raise InputError(f"{where}: \"{key}\" has shape {a.shape}, expected {tuple(shape)}")
    if not np.isfinite(a).all():
        raise InputError(f"{where}: \"{key}\" holds a non-finite number")
    return a


def _numbers_only(v) -> bool:
    """Whether ``v`` is a number or nested lists of numbers (never true/false or a string)."""
    if isinstance(v, list):
        return all(_numbers_only(x) for x in v)
    return isinstance(v, int | float) and not isinstance(v, bool)


def _is_number(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


#: Keys of ``info.settings`` (those of :class:`clmfit.surrogate.sweep.SweepSettings`).
SETTINGS_KEYS = ("geometry", "freq_hz", "fmin_hz", "fmax_hz", "weighting", "model",
                 "foundation")
#: The model name of spectra computed by clmfit's soil solver.
SOIL_MODEL = "clmfit.soil.foundation_spectra"


def check_info(info: dict, source: str) -> None:
    """Validate the fields of a weights file's ``info`` block that clmfit uses.

    ``stand_in`` (true/false) and ``settings`` (the soil model's geometry, frequencies [Hz],
    calibration band [Hz], weighting and model name) are read by ``predict``, ``report --soil``
    and the Table 1 comparison; every other field is provenance, only echoed.

    Parameters
    ----------
    info : dict
        The ``info`` block of a weights file.
    source : str
        The file, for the messages.

    Raises
    ------
    InputError
        One line naming the file and the field, and what was expected.
    """
    from clmfit.fit import WEIGHTINGS

    if "fit_quality" in info:
        from clmfit.surrogate.fit_quality import check_quality_table

        check_quality_table(info["fit_quality"], source)
    if "stand_in" in info and not isinstance(info["stand_in"], bool):
        raise InputError(f"{source}: info.stand_in is {info['stand_in']!r}, expected true or "
                         "false")
    s = info.get("settings")
    if s is None:
        return
    where = f"{source}: info.settings"
    if not isinstance(s, dict):
        raise InputError(f"{where} is {_short(s)}, expected an object")
    unknown = sorted(set(s) - set(SETTINGS_KEYS))
    missing = [k for k in ("geometry", "freq_hz", "fmax_hz") if k not in s]
    if unknown or missing:
        what = "unknown" if unknown else "missing"
        raise InputError(f"{where}: {what} field(s) {', '.join(unknown or missing)}; expected "
                         f"{', '.join(SETTINGS_KEYS)}")
    geometry = s["geometry"]
    if not isinstance(geometry, dict) or not geometry:
        raise InputError(f"{where}.geometry is {_short(geometry)}, expected an object of "
                         "foundation dimensions, e.g. {\"spacing_m\": 0.6, \"n\": 20}")
    for k, v in geometry.items():
        if not _is_number(v) or v <= 0:
            raise InputError(f"{where}.geometry.{k} is {_short(v)}, expected a number > 0")
    if s.get("model", SOIL_MODEL) == SOIL_MODEL:
        from clmfit.soil import FoundationGeometry
        from clmfit.surrogate.geometry import DIMENSIONS, check_model_block

        known = [f.name for f in fields(FoundationGeometry) if f.name in DIMENSIONS]
        if "foundation" in s:
            check_model_block(s["foundation"], where)
        extra = [k for k in geometry if k not in known]
        if extra:
            raise InputError(f"{where}.geometry.{extra[0]}: not a dimension of the soil "
                             f"solver's foundation geometry ({', '.join(known)})")
    freq = s["freq_hz"]
    if (not isinstance(freq, list) or not freq
            or not all(_is_number(f) and f > 0 for f in freq)):
        raise InputError(f"{where}.freq_hz is {_short(freq)}, expected a list of frequencies "
                         "> 0 [Hz]")
    for key in ("fmin_hz", "fmax_hz"):
        v = s.get(key)
        if v is None and key == "fmin_hz":
            continue
        if not _is_number(v) or v <= 0:
            raise InputError(f"{where}.{key} is {_short(v)}, expected a frequency > 0 [Hz], "
                             "a number without unit" + (" or null" if key == "fmin_hz" else ""))
    if s.get("fmin_hz") is not None and s["fmin_hz"] >= s["fmax_hz"]:
        raise InputError(f"{where}: fmin_hz {s['fmin_hz']:g} is not below fmax_hz "
                         f"{s['fmax_hz']:g}")
    if "weighting" in s and s["weighting"] not in WEIGHTINGS:
        raise InputError(f"{where}.weighting is {_short(s['weighting'])}, expected one of "
                         f"{', '.join(WEIGHTINGS)}")
    if "model" in s and not isinstance(s["model"], str):
        raise InputError(f"{where}.model is {_short(s['model'])}, expected a name (string)")


def _short(v) -> str:
    """``v`` as JSON, cut to 40 characters."""
    text = json.dumps(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return _jsonable(v.tolist())
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not np.isfinite(v):
        return None
    return v

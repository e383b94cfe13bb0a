"""Read the calibration JSON that ``clmfit calibrate -o`` writes (its ``parameters`` block).

Every parameter of the model named in the file is required: m_f, k_f, d_f, k_c and d_c for
``fit.model: "clm"`` (the default when absent), m_f, k_f and d_f for ``"lysmer"`` (whose k_c and
d_c, when written, must be 0). Values must be finite JSON numbers: ``"36e6"`` or ``true`` are
refused, as in a track JSON. Nothing is taken as 0 because it is missing.
"""

from __future__ import annotations

import math

from clmfit.errors import InputError
from clmfit.fit import CALIBRATION_FORMAT, CALIBRATION_VERSION
from clmfit.io.json_params import numeric_fields, read_json_object
from clmfit.model import PARAMETER_NAMES, CLMParameters

MODELS = ("clm", "lysmer")
#: The parameters each model needs (SI units).
MODEL_PARAMETERS = {"clm": PARAMETER_NAMES, "lysmer": ("m_f", "k_f", "d_f")}
_MODEL_NAMES = {"clm": "CLM", "lysmer": "Lysmer"}


def read_calibration(path, model: str | None = None) -> tuple[CLMParameters, str]:
    """The fitted parameters of a calibration JSON and the model they belong to.

    Parameters
    ----------
    path : str or os.PathLike
        A calibration JSON: ``parameters`` → m_f [kg], k_f [N/m], d_f [N s/m], k_c [N/m],
        d_c [N s/m]; ``fit.model`` → ``"clm"`` (the default when absent) or ``"lysmer"``.
    model : {"clm", "lysmer"}, optional
        The model the caller needs; a file of the other model is refused. None accepts both.

    Returns
    -------
    parameters : CLMParameters
        For a Lysmer file k_c = d_c = 0.
    model : str
        The model named in the file.

    Raises
    ------
    InputError
        Missing file, invalid JSON, another format or version, a file of the other model,
        missing or unknown keys, values that are not finite JSON numbers.
    """
    return calibration_from_doc(read_json_object(path, "calibration results"), str(path), model)


def calibration_from_doc(doc: dict, name: str, model: str | None = None):
    """:func:`read_calibration` of a document already read (``name`` for the messages)."""
    if model is not None and model not in MODELS:
        raise ValueError(f"model {model!r}: expected one of {', '.join(MODELS)}")
    if "version" in doc and (
        doc.get("format", CALIBRATION_FORMAT) != CALIBRATION_FORMAT
        or doc["version"] != CALIBRATION_VERSION
    ):
        raise InputError(
            f"{name}: {doc.get('format', 'calibration')} version {doc['version']!r}; this clmfit "
            f"reads {CALIBRATION_FORMAT} version {CALIBRATION_VERSION}"
        )
    if not isinstance(doc.get("parameters"), dict):
        raise InputError(f"{name}: expected a JSON object with a 'parameters' object (SI units)")
    fit = doc.get("fit") if isinstance(doc.get("fit"), dict) else {}
    found = fit.get("model", "clm")
    if found not in MODELS:
        raise InputError(f"{name}: fit.model {found!r}, expected one of {', '.join(MODELS)}")
    if model is not None and found != model:
        raise InputError(
            f"{name}: a {_MODEL_NAMES[found]} calibration (fit.model {found!r}); expected a "
            f"{_MODEL_NAMES[model]} calibration (fit.model {model!r}); no conversion is made"
        )
    return _parameters(doc["parameters"], found, f"{name}: parameters"), found


def _parameters(values: dict, model: str, source: str) -> CLMParameters:
    """The parameters of one model, every one required, finite numbers only."""
    required = MODEL_PARAMETERS[model]
    clean = numeric_fields(values, CLMParameters, f"{source} of a {_MODEL_NAMES[model]} "
                           "calibration", required=required)
    for k, v in clean.items():
        if not math.isfinite(v):
            raise InputError(f"{source}: {k} = {values[k]!r}, expected a finite number "
                             "in SI units")
    extra = [k for k in PARAMETER_NAMES if k not in required and clean.get(k, 0.0) != 0.0]
    if extra:
        raise InputError(
            f"{source}: {', '.join(f'{k} = {clean[k]:g}' for k in extra)} in a Lysmer "
            "calibration, which has no coupling; expected 0 or absent (is it a CLM file with "
            "the wrong fit.model?)"
        )
    return CLMParameters(**{k: clean.get(k, 0.0) for k in PARAMETER_NAMES})

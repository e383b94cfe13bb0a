"""Training the five networks on a dataset of soils and their calibrated CLM parameters.

Outputs are scaled as in the paper (parameter = scale · y, y ∈ (0, 1)); when the data do not
fit under the paper's maximum (targets above :data:`MAX_TARGET`, or the other sign) the scale is
chosen from the data instead and the reason recorded. The loss is the mean squared error of the
scaled output (the paper's); ``weighting="relative"`` weights it by 1/max(|target|, 0.3·max)²
instead, which leans towards the soft soils (small k_f, d_f) by up to a factor 11. On the shipped
dataset both give held-out errors within each other's scatter, so the paper's plain MSE is the
default.

m_f: the constrained fit holds m_f at its bound m_f ≥ 0 for most stiff soils, so m_f(soil) has
a kink at zero that a smooth network rounds off. Given ``m_f_unc`` (the m_f of the same fit
without m_f ≥ 0, a smooth function of the soil whose positive part is exactly the constrained
m_f), the m_f network is trained on it, with an offset and scale covering its negative and
positive values, and its prediction is clipped: m_f = max(0, network).
"""

from __future__ import annotations

import numpy as np

from clmfit.checks import check_count
from clmfit.errors import InputError
from clmfit.model import PARAMETER_NAMES
from clmfit.surrogate.mlp import LIMITS, train_network
from clmfit.surrogate.predictor import (
    INPUT_NAMES,
    PAPER_INPUT_SCALES,
    PAPER_OUTPUT_SCALES,
    Surrogate,
    validate_soils,
)

#: Largest scaled target accepted under the paper's scale (the sigmoid saturates towards 1).
MAX_TARGET = 0.9
#: Below this largest scaled target the data use too little of the paper's scale: the targets
#: would all lie in the sigmoid's exponential tail, where it fits a kink (a parameter reaching
#: its constraint) poorly.
MIN_TARGET = 0.3
#: Scaled value of the data's extreme when the scale is chosen from the data.
DATA_TARGET = 0.8
WEIGHTINGS = ("relative", "none")
#: Floor of |target| in the relative weighting, as a fraction of the largest |target|.
_WEIGHT_FLOOR = 0.3
#: Fewest distinct soils :func:`train_surrogate` trains on. Below, the validation set holds
#: one or two soils, its errors (medians, percentiles) mean nothing, and early stopping has
#: nothing to stop on; a network of H hidden units has 6 H + 1 weights, so even 12 soils only
#: make a smoke test (the documented sweep has 600).
MIN_SOILS = 12
#: Fewest soils in each of the validation and training sets.
MIN_VALIDATION = 3
MIN_TRAINING = 8
#: Iterations of the pilot run that times training, and the safety factor of the estimate:
#: later L-BFGS iterations take 2-4x the first ones (longer line searches; measured on the
#: shipped training set, H = 20).
_PILOT_ITERATIONS = 20
_SAFETY = 4.0


def choose_output_scales(values) -> tuple[np.ndarray, np.ndarray, list]:
    """Offsets, scales and the reason for each, for outputs (n, 5) [SI].

    The paper's scale is kept when every value has its sign (or is zero: a parameter held at its
    constraint) and the largest lies between :data:`MIN_TARGET` and :data:`MAX_TARGET` of it;
    otherwise the scale puts the data's extreme at :data:`DATA_TARGET`, and data of both signs
    get an offset as well.

    Parameters
    ----------
    values : array_like, shape (n, 5)
        The parameters of the training soils [SI].

    Returns
    -------
    offsets, scales : numpy.ndarray, shape (5,)
        Offset and scale of each output [SI].
    reasons : list of str
        Why each scale was chosen.
    """
    Y = np.asarray(values, dtype=float)
    offsets, scales, reasons = np.zeros(5), np.zeros(5), []
    for k, name in enumerate(PARAMETER_NAMES):
        y = Y[:, k]
        S = PAPER_OUTPUT_SCALES[name]
        t = y / S
        if np.all(t >= 0) and MIN_TARGET <= t.max() <= MAX_TARGET:
            scales[k] = S
            reasons.append(f"paper's scale: the data give targets {t.min():.3f}..{t.max():.3f}")
        elif np.all(y >= 0) or np.all(y <= 0):
            ext = y[np.argmax(np.abs(y))]
            scales[k] = _round_up(ext / DATA_TARGET)
            if np.sign(ext) == np.sign(S) and abs(ext / S) > MAX_TARGET:
                why = f"the data reach {ext:.3g}, beyond {MAX_TARGET:.0%} of the paper's {S:.3g}"
            elif np.sign(ext) == np.sign(S):
                why = (f"the data reach only {ext:.3g}, {abs(ext / S):.0%} of the paper's "
                       f"{S:.3g}")
            else:
                why = f"the data have the sign opposite to the paper's {S:.3g}"
            reasons.append(
                f"scale from the data ({why}): extreme at {abs(ext / scales[k]):.3f}"
            )
        else:
            lo, hi = float(y.min()), float(y.max())
            span = hi - lo
            offsets[k] = lo - 0.1 * span
            scales[k] = span / DATA_TARGET
            reasons.append(
                f"offset and scale from the data: values of both signs ({lo:.3g}..{hi:.3g}) "
                "cannot be written as scale * sigmoid"
            )
    return offsets, scales, reasons


def _round_up(v: float) -> float:
    """|v| rounded up to two significant digits, with the sign of v."""
    mag = 10 ** (np.floor(np.log10(abs(v))) - 1)
    return float(np.sign(v) * np.ceil(abs(v) / mag) * mag)


def split_sizes(n: int, val_fraction: float) -> tuple[int, int]:
    """Numbers of training and validation soils of a split of ``n`` soils.

    Parameters
    ----------
    n : int
        Soils.
    val_fraction : float
        Share of validation soils, strictly between 0 and 1.

    Returns
    -------
    n_train, n_val : int
        The sizes.

    Raises
    ------
    InputError
        ``val_fraction`` not strictly between 0 and 1, or a split leaving fewer than
        :data:`MIN_TRAINING` training or :data:`MIN_VALIDATION` validation soils.
    """
    if not (isinstance(val_fraction, float | int) and 0 < val_fraction < 1):
        raise InputError(f"validation fraction {val_fraction}: expected a number strictly "
                         "between 0 and 1 (default 0.2)")
    n_val = max(1, round(val_fraction * n))
    if n_val < MIN_VALIDATION or n - n_val < MIN_TRAINING:
        raise InputError(
            f"validation fraction {val_fraction:g} of {n} soils: {n - n_val} for training and "
            f"{n_val} for validation; expected at least {MIN_TRAINING} and {MIN_VALIDATION}"
        )
    return n - n_val, n_val


def split_indices(n: int, val_fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A seeded random split of range(n) into training and validation indices.

    Parameters
    ----------
    n : int
        Soils.
    val_fraction : float
        Share of validation soils, 0 to 1.
    seed : int
        The random seed.

    Returns
    -------
    train, validation : numpy.ndarray of int
        Sorted indices.
    """
    _, n_val = split_sizes(n, val_fraction)
    perm = np.random.default_rng(seed).permutation(n)
    return np.sort(perm[n_val:]), np.sort(perm[:n_val])


def check_training_data(soils, source: str = "training data") -> None:
    """Refuse too few distinct soils to support the networks, in one line.

    Parameters
    ----------
    soils : numpy.ndarray, shape (n, 4)
        The soils [SI].
    source : str
        What the message calls the data (default ``"training data"``).

    Raises
    ------
    InputError
        Fewer than :data:`MIN_SOILS` distinct soils.
    """
    n = soils.shape[0]
    distinct = np.unique(soils, axis=0).shape[0]
    if distinct < MIN_SOILS:
        rows = f" ({n} rows)" if distinct != n else ""
        raise InputError(f"{source}: {distinct} distinct soil(s){rows}; training needs at "
                         f"least {MIN_SOILS} (a sweep of 600 is the documented default)")


def estimate_seconds(soils, values, n_val: int, *, hidden: int, max_iter: int, restarts: int,
                     optimizer: str = "lbfgs") -> float:
    """An upper estimate of the time :func:`train_surrogate` takes on this machine [s].

    Times a pilot of :data:`_PILOT_ITERATIONS` iterations of one network on the data (its
    inputs and one parameter) and counts every run to ``max_iter``, times a safety factor of
    :data:`_SAFETY` (early stopping usually ends runs sooner).

    Parameters
    ----------
    soils : numpy.ndarray, shape (n, 4)
        The soils [SI].
    values : numpy.ndarray, shape (n,)
        One parameter of each soil [SI].
    n_val : int
        Soils held back for validation.
    hidden, max_iter, restarts, optimizer
        As :func:`train_surrogate`.

    Returns
    -------
    float
        The estimate [s].
    """
    import time

    x = np.asarray(soils, float) / np.asarray(PAPER_INPUT_SCALES)
    v = np.asarray(values, float)
    t = 0.1 + 0.8 * (v - v.min()) / max(np.ptp(v), np.finfo(float).tiny)
    pilot = min(_PILOT_ITERATIONS, max_iter)
    train_network(x[n_val:], t[n_val:], x[:n_val], t[:n_val], hidden=hidden, max_iter=1,
                  restarts=1, optimizer=optimizer)  # imports and first-call costs, untimed
    start = time.perf_counter()
    train_network(x[n_val:], t[n_val:], x[:n_val], t[:n_val], hidden=hidden, max_iter=pilot,
                  patience=pilot, restarts=1, optimizer=optimizer)
    per_iteration = (time.perf_counter() - start) / pilot
    return _SAFETY * per_iteration * 5 * restarts * max_iter


def relative_errors(predicted, reference) -> np.ndarray:
    """|predicted − reference| / |reference|, elementwise.

    Parameters
    ----------
    predicted, reference : array_like
        Values of equal shape.

    Returns
    -------
    numpy.ndarray
        The errors (inf or nan where the reference is 0).
    """
    p = np.asarray(predicted, float)
    r = np.asarray(reference, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.abs(p - r) / np.abs(r)


#: Below this fraction of a parameter's largest |value| a relative error means nothing.
NEAR_ZERO = 0.01


def error_summary(predicted, reference, near_zero: float = NEAR_ZERO) -> dict:
    """Median, 95th percentile and maximum relative error of each parameter (fractions).

    Soils whose reference value is zero or nearly so (|value| below ``near_zero`` times the
    parameter's largest |value| in ``reference``: a parameter held at its constraint, up to the
    solver's tolerance, or a k_c changing sign) have no meaningful relative error; they are
    counted in ``near_zero`` and their largest absolute error [SI] is ``max_abs_error_near_zero``;
    ``near_zero_predicted_zero`` of them are predicted exactly 0 (a clipped m_f).
    ``median_all``, ``p95_all``, ``max_all`` take every soil: a near-zero reference counts as
    exact (0) when predicted exactly 0, as infinite otherwise. ``rms_over_range`` is the RMS
    error of all soils divided by the range of the reference; ``p50_abs``, ``p95_abs`` and
    ``max_abs`` are percentiles of the absolute error of all soils [SI].

    Parameters
    ----------
    predicted, reference : array_like, shape (n, 5)
        The networks' and the direct parameters [SI].
    near_zero : float
        Share of a parameter's largest |value| below which a reference counts as zero (default
        :data:`NEAR_ZERO`).

    Returns
    -------
    dict
        One entry per parameter with the statistics named above.
    """
    p = np.asarray(predicted, float)
    r = np.asarray(reference, float)
    out = {}
    for k, name in enumerate(PARAMETER_NAMES):
        nz = np.abs(r[:, k]) > near_zero * np.abs(r[:, k]).max()
        e = relative_errors(p[nz, k], r[nz, k])
        span = np.ptp(r[:, k])
        e_all = np.where(p[~nz, k] == 0, 0.0, np.inf)
        e_all = np.sort(np.concatenate([e, e_all]))
        err = np.abs(p[:, k] - r[:, k])
        out[name] = {
            "median": float(np.median(e)) if e.size else float("nan"),
            "p95": float(np.percentile(e, 95)) if e.size else float("nan"),
            "max": float(e.max()) if e.size else float("nan"),
            "n": int(e.size),
            "near_zero": int((~nz).sum()),
            "max_abs_error_near_zero": (float(np.abs(p[~nz, k] - r[~nz, k]).max())
                                        if (~nz).any() else 0.0),
            "rms_over_range": (float(np.sqrt(np.mean((p[:, k] - r[:, k]) ** 2)) / span)
                               if span > 0 else float("nan")),
            "p95_abs": float(np.percentile(err, 95)),
            "p50_abs": float(np.median(err)),
            "max_abs": float(err.max()),
            "near_zero_predicted_zero": int(np.sum(p[~nz, k] == 0)),
            "median_all": float(np.percentile(e_all, 50, method="lower")),
            "p95_all": float(np.percentile(e_all, 95, method="higher")),
            "max_all": float(e_all.max()),
        }
    return out


def train_surrogate(
    soils,
    parameters,
    *,
    hidden: int = 20,
    seed: int = 0,
    val_fraction: float = 0.2,
    optimizer: str = "lbfgs",
    max_iter: int = 4000,
    patience: int = 400,
    restarts: int = 3,
    weighting: str = "none",
    info: dict | None = None,
    m_f_unc=None,
    progress=None,
) -> Surrogate:
    """Train the five networks.

    Parameters
    ----------
    soils : array_like, shape (n, 4)
        E [Pa], ρ [kg/m³], ν [-], β [s] of each soil.
    parameters : array_like, shape (n, 5)
        Calibrated m_f, k_f, d_f, k_c, d_c [SI] of each soil.
    hidden : int
        Hidden units of each network (the paper uses 10 to 20).
    seed : int
        Seed of the train/validation split and of the initial weights.
    val_fraction : float
        Share of the soils held back for validation and early stopping.
    optimizer, max_iter, patience, restarts
        See :func:`clmfit.surrogate.mlp.train_network`.
    weighting : {"none", "relative"}
        ``none``: the plain mean squared error of the scaled outputs; ``relative``: each
        sample's squared error weighted by 1/max(|target|, 0.3·max|target|)².
    info : dict, optional
        Provenance to record (dataset, geometry, band); training settings are added.
    m_f_unc : array_like, shape (n,), optional
        m_f of the fit released from m_f ≥ 0 [kg]. When given, the m_f network is trained on it
        and clipped at zero (see the module docstring); otherwise on the constrained m_f.
    progress : callable, optional
        Called with numbers of iterations done; they add up to ``5·restarts·max_iter``.

    Returns
    -------
    Surrogate
        With ``info["validation"]`` (relative errors on the validation soils) and
        ``info["training"]`` (settings, losses, scales and their reasons).

    Raises
    ------
    InputError
        Bad settings, or data that cannot support the networks (:func:`check_training_data`).
    """
    if weighting not in WEIGHTINGS:
        raise InputError(f"weighting {weighting!r}: expected one of {', '.join(WEIGHTINGS)}")
    for name, value in (("hidden", hidden), ("max_iter", max_iter), ("patience", patience),
                        ("restarts", restarts)):
        check_count(value, name, *LIMITS[name])
    check_count(seed, "seed", 0)
    S = validate_soils(soils, "training data")
    Y = np.asarray(parameters, dtype=float)
    if Y.shape != (S.shape[0], 5) or not np.isfinite(Y).all():
        raise InputError(f"training data: expected finite parameters of shape {(S.shape[0], 5)}")
    targets = Y.copy()
    clip = np.zeros(5, bool)
    if m_f_unc is not None:
        m_unc = np.asarray(m_f_unc, dtype=float)
        if m_unc.shape != (S.shape[0],) or not np.isfinite(m_unc).all():
            raise InputError(f"training data: expected {S.shape[0]} finite values of m_f_unc")
        targets[:, 0] = m_unc
        clip[0] = True
    check_training_data(S)
    train, val = split_indices(S.shape[0], val_fraction, seed)
    for k, name in enumerate(PARAMETER_NAMES):
        if np.ptp(targets[train, k]) == 0:
            raise InputError(f"training data: {name} is {targets[train[0], k]:g} for all "
                             f"{train.size} training soils; nothing for a network to learn "
                             "(and no scale to give it): a target must vary with the soil")
    x = S / np.asarray(PAPER_INPUT_SCALES)
    offsets, scales, reasons = choose_output_scales(targets[train])
    T = (targets - offsets) / scales
    networks, per_net = [], {}
    for k, name in enumerate(PARAMETER_NAMES):
        t = T[:, k]
        if weighting == "relative":
            floor = _WEIGHT_FLOOR * np.abs(t).max()
            w = 1.0 / np.maximum(np.abs(t), floor) ** 2
            w = w / w[train].mean()
        else:
            w = np.ones_like(t)
        res = train_network(
            x[train], t[train], x[val], t[val], hidden=hidden, seed=seed + 1000 * k,
            w_train=w[train], w_val=w[val], optimizer=optimizer, max_iter=max_iter,
            patience=patience, restarts=restarts, progress=progress,
        )
        networks.append(res.network)
        per_net[name] = {
            "hidden": hidden, "train_loss": res.train_loss, "val_loss": res.val_loss,
            "iterations": res.iterations, "best_restart": res.best_restart,
            "stopped_early": res.stopped_early, "output_offset": float(offsets[k]),
            "output_scale": float(scales[k]), "scale_reason": reasons[k],
            "target": f"{name}_unc" if clip[k] else name, "clip_at_zero": bool(clip[k]),
        }
    info = dict(info or {})
    rng_lo, rng_hi = S.min(axis=0), S.max(axis=0)
    model = Surrogate(
        networks=tuple(networks), input_scales=np.asarray(PAPER_INPUT_SCALES),
        output_offsets=offsets, output_scales=scales,
        training_range=np.column_stack([rng_lo, rng_hi]), info=info,
        clip_at_zero=tuple(clip),
    )
    info["training"] = {
        "seed": seed, "hidden": hidden, "optimizer": optimizer, "max_iter": max_iter,
        "patience": patience, "restarts": restarts, "weighting": weighting,
        "val_fraction": val_fraction, "n_train": int(train.size), "n_val": int(val.size),
        "inputs": list(INPUT_NAMES), "networks": per_net,
    }
    info["validation"] = error_summary(model.predict(S[val]), Y[val])
    return model

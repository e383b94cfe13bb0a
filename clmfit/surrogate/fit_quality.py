"""How well the direct CLM fit follows a soil's spectra, estimated from the training soils.

The networks reproduce the direct calibration of each training soil, good or poor: where the
five-parameter CLM cannot follow a soil's spectra (soft, lightly damped soils: P1 misfits up to
40 % in the shipped dataset), a prediction there is as poor as that fit. The weights file keeps
each training soil's misfits (``info.fit_quality``, written by ``clmfit train``), and
:func:`expected_misfit` estimates a new soil's from its nearest training soils, in coordinates
where each property spans the training range once (E and β on a log scale, as they act).
"""

from __future__ import annotations

import numpy as np

from clmfit.errors import InputError

#: Training soils averaged for an estimate.
NEIGHBOURS = 5
#: How far below the threshold an estimate still warns [-]: the largest error of the P1
#: estimate on the 64 held-out soils of ``datasets/heldout.csv`` (2.9 %; median 0.4 %).
MARGIN = 0.03
#: Significant digits kept in the weights file (the misfits are quoted to 0.1 %).
DIGITS = 4
#: The properties spanned on a log scale (E, β), by column.
LOG_COLUMNS = (0, 3)


def quality_table(soils, misfit) -> dict:
    """``info.fit_quality`` of a weights file: the training soils and their misfits.

    Parameters
    ----------
    soils : array_like, shape (n, 4)
        E [Pa], ρ [kg/m³], ν [-], β [s].
    misfit : array_like, shape (n, 2)
        Relative RMS misfit of P1 and P2 of each direct fit [-].

    Returns
    -------
    dict
        ``soils`` and ``rel_rms`` as lists of rows, rounded to :data:`DIGITS` digits.
    """
    def short(a):
        return [[float(f"{v:.{DIGITS}g}") for v in row] for row in np.asarray(a, float)]

    return {"soils": short(soils), "rel_rms": short(misfit)}


def check_quality_table(table, source: str) -> tuple[np.ndarray, np.ndarray]:
    """The soils (n, 4) and misfits (n, 2) of ``info.fit_quality``.

    Parameters
    ----------
    table : object
        ``info.fit_quality`` of a weights file: ``[soils, misfits]`` as lists of rows.
    source : str
        The weights file, for the message.

    Returns
    -------
    soils : numpy.ndarray, shape (n, 4)
        The training soils [SI].
    misfits : numpy.ndarray, shape (n, 2)
        Their relative RMS misfits of P1 and P2 [-].

    Raises
    ------
    InputError
        One line naming ``source``: not two lists of rows of 4 and 2 finite numbers of the same
        length, or a misfit below zero.
    """
    where = f"{source}: info.fit_quality"
    try:
        soils = np.array(table["soils"], dtype=float)
        misfit = np.array(table["rel_rms"], dtype=float)
    except (KeyError, TypeError, ValueError):
        raise InputError(f"{where}: expected soils (rows of E, rho, nu, beta) and rel_rms "
                         "(rows of the P1 and P2 misfits)") from None
    if soils.ndim != 2 or soils.shape[1:] != (4,) or misfit.shape != (soils.shape[0], 2) \
            or not soils.shape[0] or not (np.isfinite(soils).all() and np.isfinite(misfit).all()
                                         and (misfit >= 0).all() and (soils > 0).all()):
        raise InputError(f"{where}: expected as many rows of 4 positive soil values as of 2 "
                         "misfits >= 0, all finite")
    return soils, misfit


def _coordinates(soils, lo, hi) -> np.ndarray:
    s = np.array(soils, dtype=float)
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    for k in LOG_COLUMNS:
        s[:, k], lo[k], hi[k] = np.log(s[:, k]), np.log(lo[k]), np.log(hi[k])
    return (s - lo) / np.where(hi > lo, hi - lo, 1.0)


def expected_misfit(table, soils, k: int = NEIGHBOURS) -> np.ndarray:
    """The misfits a direct fit of each soil would have [-], shape (n, 2): the mean of its
    ``k`` nearest training soils' (``table``: :func:`check_quality_table`'s output), found
    with a k-d tree (about 1 µs a soil on two cores).

    Parameters
    ----------
    table : tuple of numpy.ndarray
        The training soils (n, 4) and misfits (n, 2) (:func:`check_quality_table`).
    soils : array_like, shape (n, 4)
        E [Pa], ρ [kg/m³], ν [-], β [s] of each soil.
    k : int
        Nearest neighbours averaged (default :data:`NEIGHBOURS`).

    Returns
    -------
    numpy.ndarray, shape (n, 2)
        Expected relative RMS misfits of P1 and P2 [-].
    """
    from scipy.spatial import cKDTree

    train, misfit = table
    lo, hi = train.min(axis=0), train.max(axis=0)
    k = min(k, train.shape[0])
    _, nearest = cKDTree(_coordinates(train, lo, hi)).query(
        _coordinates(np.atleast_2d(soils), lo, hi), k=k, workers=-1)
    return misfit[np.asarray(nearest).reshape(-1, k)].mean(axis=1)


def poor_fit_line(model, soils) -> str | None:
    """One line when a direct CLM fit of some of ``soils`` would be poor, or may be (its
    expected misfit above :data:`clmfit.calibration.MISFIT_WARNING`, or within
    :data:`MARGIN` below it), or None (also for weights that keep no misfits).

    Parameters
    ----------
    model : Surrogate
        The networks; their ``fit_quality`` holds the training misfits.
    soils : array_like, shape (n, 4)
        E [Pa], ρ [kg/m³], ν [-], β [s] of each soil.

    Returns
    -------
    str or None
        The line.
    """
    from clmfit.calibration import MISFIT_WARNING

    table = getattr(model, "fit_quality", None)
    if table is None:
        return None
    est = expected_misfit(table, soils)
    poor = est.max(axis=1) > MISFIT_WARNING - MARGIN
    if not poor.any():
        return None
    worst = est[poor].max(axis=0)
    verb = "would" if worst.max() > MISFIT_WARNING else "may"
    which = ("this soil" if est.shape[0] == 1 else
             f"{int(poor.sum())} of {est.shape[0]} soils (rows {_rows(np.flatnonzero(poor))})")
    return (f"a direct CLM fit of {which} {verb} be poor: its {NEIGHBOURS} nearest training "
            f"soils were fitted with misfits of P1 {100 * worst[0]:.1f} %, P2 "
            f"{100 * worst[1]:.1f} % on average (poor above {100 * MISFIT_WARNING:g} %); the "
            "networks reproduce those fits, which cannot follow such a soil's spectra")


def _rows(index, most: int = 5) -> str:
    shown = ", ".join(str(i + 1) for i in index[:most])
    return shown + (", …" if index.size > most else "")

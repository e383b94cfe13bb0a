"""Figures of the surrogate: the sensitivity bars of the paper's Figure 9."""

from __future__ import annotations

import numpy as np

from clmfit.model import PARAMETER_NAMES

_LABELS = {"E_pa": "E", "rho_kgm3": "ρ", "nu": "ν", "beta_s": "β"}
_COLORS = ["#4477aa", "#66ccee", "#228833", "#ccbb44"]


def sensitivity_figure(result, fig=None, title: str | None = None, rows: int = 1):
    """Draw the bars of the sensitivity over the range, R = (∂p/∂s)·Δs/Δp, into ``fig``.

    Parameters
    ----------
    result : Sensitivity
    fig : matplotlib.figure.Figure or matplotlib.figure.SubFigure, optional
        Where to draw; a new 13 in × 3.4 in figure when None.
    title : str, optional
        Figure title (default: what is plotted and over how many soils); "" for none.
    rows : int
        Rows of panels (1: the five parameters side by side; 2 for a narrow page).

    Returns
    -------
    matplotlib.figure.Figure or matplotlib.figure.SubFigure
        One panel per CLM parameter, one bar per soil property [-].
    """
    from clmfit.surrogate.predictor import INPUT_NAMES

    if fig is None:
        from clmfit.plotting import new_figure

        fig = new_figure(13, 3.4)
    cols = -(-len(PARAMETER_NAMES) // rows)
    w, h = fig.bbox.width / fig.dpi, fig.bbox.height / fig.dpi  # [in]
    grid = {"left": 0.75 / w, "right": 1 - 0.15 / w, "bottom": 0.4 / h, "top": 1 - 0.6 / h,
            "hspace": 0.45, "wspace": 0.12}
    axes = fig.subplots(rows, cols, sharey=True, squeeze=False, gridspec_kw=grid).ravel()
    x = np.arange(len(INPUT_NAMES))
    for i, name in enumerate(PARAMETER_NAMES):
        ax = axes[i]
        ax.bar(x, result.over_range[i], color=_COLORS)
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xticks(x, [_LABELS[k] for k in INPUT_NAMES])
        ax.set_title(name)
        ax.grid(axis="y", alpha=0.3)
        if i % cols == 0:
            ax.set_ylabel("mean of (∂p/∂s)·Δs/Δp")
    for ax in axes[len(PARAMETER_NAMES):]:
        ax.set_visible(False)
    if title is None:
        title = f"Normalised sensitivity over the training range ({result.n_soils} soils)"
    if title:
        fig.suptitle(title)
    return fig


def plot_sensitivity(result, path, title: str | None = None) -> None:
    """Save :func:`sensitivity_figure` to ``path`` (format from the suffix, e.g. ``.png``).

    Parameters
    ----------
    result : Sensitivity
    path : str or os.PathLike
        Output image.
    title : str, optional
    """
    from clmfit.plotting import save_figure

    save_figure(sensitivity_figure(result, title=title), path)

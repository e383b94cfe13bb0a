"""The one plotting convention of clmfit: style, detached figures, saving.

Every figure function of the library takes a result (and optionally axes or a figure to draw
into) and returns the matplotlib figure; none touches pyplot's global state or calls
``matplotlib.use``. matplotlib is imported inside the functions, so importing this module
costs nothing.
"""

from __future__ import annotations

from pathlib import Path

from clmfit.errors import InputError

#: Style shared by every figure (sizes in points, for a 7 in wide figure).
STYLE = {
    "font.size": 8.0,
    "axes.titlesize": 8.5,
    "axes.labelsize": 8.0,
    "legend.fontsize": 7.5,
    "xtick.labelsize": 7.5,
    "ytick.labelsize": 7.5,
    "lines.linewidth": 1.3,
    "lines.markersize": 3.0,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "svg.hashsalt": "clmfit-report",
    "svg.fonttype": "path",
    "pdf.fonttype": 3,
}
#: Resolution of saved raster figures [dots per inch].
SAVE_DPI = 130


def style():
    """A context manager applying :data:`STYLE` (draw and save figures inside it)."""
    import matplotlib

    return matplotlib.rc_context(STYLE)


def new_figure(width_in: float, height_in: float, **kwargs):
    """A matplotlib ``Figure`` of the given size [in], detached from pyplot.

    Extra keyword arguments go to ``Figure`` (e.g. ``layout="constrained"``).
    """
    from matplotlib.figure import Figure

    return Figure(figsize=(width_in, height_in), **kwargs)


def figure_and_axes(ax=None, size_in: tuple = (7.0, 3.0)):
    """The figure and axes a ``plot(ax=None)`` method draws into.

    Parameters
    ----------
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; their figure is returned with them. None makes a new detached
        figure of ``size_in`` with one axes.
    size_in : (float, float)
        Size of the new figure [in].

    Returns
    -------
    (matplotlib.figure.Figure, matplotlib.axes.Axes)
    """
    if ax is not None:
        return ax.figure, ax
    fig = new_figure(*size_in)
    fig.set_layout_engine("constrained")  # labels inside the figure, whatever its size
    return fig, fig.add_subplot(1, 1, 1)


def save_figure(fig, path) -> None:
    """Save a figure atomically, the format from the extension (PNG when there is none).

    Saved files carry no date, so equal inputs give equal files.

    Raises
    ------
    InputError
        A format matplotlib cannot write.
    """
    from clmfit.io.atomic import atomic_write

    fmt = Path(path).suffix.lstrip(".").lower() or "png"
    try:
        with style(), atomic_write(path, "wb") as fh:
            fig.savefig(fh, format=fmt, dpi=SAVE_DPI, metadata=_metadata(fmt))
    except InputError:  # the file's own (cannot write it: disk full, ...)
        raise
    except ValueError as exc:
        raise InputError(f"{path}: cannot write the figure ({exc})") from None


def _metadata(fmt: str):
    """Metadata that keeps saved files free of dates, so equal inputs give equal files."""
    if fmt == "svg":
        return {"Date": None}
    if fmt == "pdf":
        return {"CreationDate": None, "ModDate": None}
    return None

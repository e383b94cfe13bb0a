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
#: Tick values that log axes label as plain numbers (:func:`plain_log_ticks`): from 0.001 to
#: below 100 000; smaller and larger ones keep the powers of ten.
PLAIN_RANGE = (1e-3, 1e5)
#: Resolution of saved raster figures [dots per inch].
SAVE_DPI = 130


def style():
    """A context manager applying :data:`STYLE` (draw and save figures inside it).

    Returns
    -------
    contextlib.AbstractContextManager
        The matplotlib rc context.
    """
    import matplotlib

    return matplotlib.rc_context(STYLE)


def new_figure(width_in: float, height_in: float, **kwargs):
    """A matplotlib ``Figure`` of the given size [in], detached from pyplot.

    Extra keyword arguments go to ``Figure`` (e.g. ``layout="constrained"``).

    Parameters
    ----------
    width_in, height_in : float
        Size of the figure [in].
    **kwargs
        Passed on to :class:`matplotlib.figure.Figure`.

    Returns
    -------
    matplotlib.figure.Figure
        The new figure.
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

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to save.
    path : str or os.PathLike
        The file to write (replaced atomically); its extension chooses the format.

    Raises
    ------
    InputError
        A format matplotlib cannot write.
    """
    from clmfit.files.atomic import atomic_write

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


def plain_number(x: float) -> str:
    """A tick value as a person writes it: ``30``, ``0.5``, ``2000`` (no ``3×10¹``).

    Parameters
    ----------
    x : float
        The tick value.

    Returns
    -------
    str
        ``x`` rounded to 6 significant digits, positional notation, no trailing zeros.
    """
    import numpy as np

    return np.format_float_positional(float(f"{x:.6g}"), trim="-")


def plain_log_ticks(*axes) -> None:
    """Label every log-scaled axis of ``axes`` with plain numbers (30, 0.5), not 3×10¹, for
    values in :data:`PLAIN_RANGE` (powers of ten elsewhere: 10⁻⁹ m/N stays 10⁻⁹).

    Keeps matplotlib's choice of which major and minor ticks carry a label; only the text
    changes. Call it after the axis is made logarithmic (``loglog``, ``semilogx``).

    Parameters
    ----------
    *axes : matplotlib.axes.Axes
        The axes whose logarithmic x and y axes are relabelled (linear ones are left alone).
    """
    from matplotlib.ticker import LogFormatterSciNotation

    class PlainLogFormatter(LogFormatterSciNotation):
        def __call__(self, x, pos=None):
            text = super().__call__(x, pos)
            return plain_number(x) if text and PLAIN_RANGE[0] <= x < PLAIN_RANGE[1] else text

    for ax in axes:
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_scale() != "log":
                continue
            for which, current in (("major", axis.get_major_formatter()),
                                   ("minor", axis.get_minor_formatter())):
                if not isinstance(current, LogFormatterSciNotation):
                    continue  # a formatter the figure chose itself
                plain = PlainLogFormatter(base=current._base,
                                          labelOnlyBase=current.labelOnlyBase,
                                          minor_thresholds=current.minor_thresholds,
                                          linthresh=current._linthresh)
                getattr(axis, f"set_{which}_formatter")(plain)


def pi_multiple(theta: float) -> str:
    """θ [rad] as a multiple of π for a legend: ``0``, ``π``, ``π/2``, ``3π/4``; other values
    as a decimal multiple (``0.37π``).

    Parameters
    ----------
    theta : float
        Phase angle [rad].

    Returns
    -------
    str
        The label, with a Unicode minus for negative values.
    """
    import math
    from fractions import Fraction

    ratio = theta / math.pi
    frac = Fraction(ratio).limit_denominator(12)
    if abs(float(frac) - ratio) > 1e-9 * max(1.0, abs(ratio)):
        return f"{ratio:.2g}π"
    if frac == 0:
        return "0"
    num = {1: "", -1: "−"}.get(frac.numerator, f"{frac.numerator}".replace("-", "−"))
    return f"{num}π" + (f"/{frac.denominator}" if frac.denominator != 1 else "")

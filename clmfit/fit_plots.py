"""Figures of a calibration (:class:`clmfit.calibration.CalibrationResult`): data against fit.

Every figure function takes a result and an optional figure (a matplotlib ``Figure`` or a
``SubFigure`` of a report page) to draw into, lays its axes out relative to that figure, and
returns it; :func:`impedance_axes_plot` draws into given axes. The conventions are those of
:mod:`clmfit.plotting`: no pyplot, matplotlib imported only inside the functions. They live
here, beside the result, so that ``CalibrationResult.plot`` imports nothing above it; the
report (:mod:`clmfit.report.figures`) uses them as they are.
"""

from __future__ import annotations

import numpy as np

from clmfit.plotting import new_figure, style

#: Width of every figure [in]; height of one impedance row of the fit figure and its margins [in].
WIDTH_IN = 7.0
FIT_ROW_IN = 2.4
FIT_EXTRA_IN = 0.3
#: Size of the residuals figure [in].
RESIDUALS_SIZE_IN = (WIDTH_IN, 2.4)


def fit_size_in(result) -> tuple[float, float]:
    """Preferred size [in] of :func:`impedance_fit_figure` for ``result``.

    Parameters
    ----------
    result : CalibrationResult or ExtendedCalibrationResult
        The fit to draw; one row of axes per impedance in its ``data``.

    Returns
    -------
    tuple of float
        Width and height [in].
    """
    return WIDTH_IN, FIT_ROW_IN * len(result.data) + FIT_EXTRA_IN


def _height_in(fig) -> float:
    """Height of a figure or subfigure [in] (for margins of a fixed size in inches)."""
    return fig.bbox.height / fig.dpi


def _label(result) -> str:
    return "CLM fit" if result.model == "clm" else "Lysmer fit"


def impedance_fit_figure(result, fig=None):
    """The paper's Figure 4 for each impedance: real and imaginary parts, data against fit.

    One row per impedance of the fit (P1 and P2 for the CLM, P0 for the Lysmer analogue), the
    real part [MN/m] on the left and the imaginary part [MN/m] on the right, against frequency
    [Hz]; the model is drawn on a fine grid over the band.

    Parameters
    ----------
    result : clmfit.fit.CalibrationResult
        A CLM or Lysmer calibration.
    fig : matplotlib.figure.Figure or matplotlib.figure.SubFigure, optional
        Where to draw; a new figure of :func:`fit_size_in` when None.

    Returns
    -------
    matplotlib.figure.Figure or matplotlib.figure.SubFigure
        ``fig``, drawn.
    """
    with style():
        if fig is None:
            fig = new_figure(*fit_size_in(result))
        keys = list(result.data)
        rows = len(keys)
        h = _height_in(fig)
        gs = fig.add_gridspec(rows, 2, left=0.09, right=0.985, top=1 - 0.25 / h,
                              bottom=0.45 / h, hspace=0.55, wspace=0.25)
        f = np.asarray(result.freq_hz, dtype=float)
        fine = np.linspace(f.min(), f.max(), 300)
        model = result.evaluate(fine)
        for r, k in enumerate(keys):
            data = np.asarray(result.data[k])
            for c, (part, fn) in enumerate((("Re", np.real), ("Im", np.imag))):
                ax = fig.add_subplot(gs[r, c])
                ax.plot(f, fn(data) / 1e6, "o", color="C0", mfc="none", label="data")
                ax.plot(fine, fn(model[k]) / 1e6, "-", color="C1", label=_label(result))
                ax.set_ylabel(f"{part} {k} [MN/m]")
                ax.set_title(f"{'real' if c == 0 else 'imaginary'} part of {k}")
                if r == rows - 1:
                    ax.set_xlabel("frequency [Hz]")
                if r == 0 and c == 0:
                    ax.legend(loc="best")
    return fig


def residuals_figure(result, fig=None):
    """Relative residuals (P_fit − P)/|P| [%] of each impedance, real and imaginary parts.

    Parameters
    ----------
    result : clmfit.fit.CalibrationResult
        A CLM or Lysmer calibration.
    fig : matplotlib.figure.Figure or matplotlib.figure.SubFigure, optional
        Where to draw; a new figure of :data:`RESIDUALS_SIZE_IN` when None.

    Returns
    -------
    matplotlib.figure.Figure or matplotlib.figure.SubFigure
        ``fig``, drawn.
    """
    with style():
        if fig is None:
            fig = new_figure(*RESIDUALS_SIZE_IN)
        keys = list(result.data)
        h = _height_in(fig)
        gs = fig.add_gridspec(1, 2, left=0.09, right=0.985, top=1 - 0.25 / h, bottom=0.45 / h,
                              wspace=0.25)
        f = np.asarray(result.freq_hz, dtype=float)
        model = result.evaluate(f)
        for c, k in enumerate(keys):
            data = np.asarray(result.data[k])
            rel = (model[k] - data) / np.abs(data) * 100
            ax = fig.add_subplot(gs[0, c])
            ax.axhline(0.0, color="0.5", lw=0.8)
            ax.plot(f, rel.real, ".-", color="C2", lw=0.8, label="real part")
            ax.plot(f, rel.imag, ".-", color="C3", lw=0.8, label="imaginary part")
            ax.set_title(f"{k}: relative RMS misfit {100 * result.rel_rms[k]:.3g} %")
            ax.set_ylabel(f"(fit − data) / |{k}| [%]")
            ax.set_xlabel("frequency [Hz]")
            ax.legend(loc="best")
    return fig


def impedance_axes_plot(result, ax):
    """Every part of every impedance in one axes: data (markers) against fit (lines) [MN/m].

    Parameters
    ----------
    result : clmfit.calibration.CalibrationResult
        A CLM or Lysmer calibration that holds its curves.
    ax : matplotlib.axes.Axes
        Where to draw.

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``, drawn.
    """
    f = np.asarray(result.freq_hz, dtype=float)
    fine = np.linspace(f.min(), f.max(), 300)
    model = result.evaluate(fine)
    colours = iter(f"C{i}" for i in range(10))
    for k in result.data:
        data = np.asarray(result.data[k])
        for part, fn in (("Re", np.real), ("Im", np.imag)):
            c = next(colours)
            ax.plot(f, fn(data) / 1e6, "o", color=c, mfc="none", label=f"{part} {k} data")
            ax.plot(fine, fn(model[k]) / 1e6, "-", color=c, label=f"{part} {k} {_label(result)}")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("impedance [MN/m]")
    ax.legend(loc="best")
    return ax


def calibration_figure(result, fig=None):
    """Data against fitted model for each impedance, with the residuals underneath.

    :func:`impedance_fit_figure` above :func:`residuals_figure` in one figure (what
    ``clmfit calibrate --plot`` saves).

    Parameters
    ----------
    result : clmfit.fit.CalibrationResult
        A CLM (P1, P2) or Lysmer (P0) calibration.
    fig : matplotlib.figure.Figure or matplotlib.figure.SubFigure, optional
        Where to draw; a new 7 in wide figure when None.

    Returns
    -------
    matplotlib.figure.Figure or matplotlib.figure.SubFigure
        ``fig``, drawn.
    """
    _, h_fit = fit_size_in(result)
    h_res = RESIDUALS_SIZE_IN[1]
    with style():
        if fig is None:
            fig = new_figure(WIDTH_IN, h_fit + h_res)
        top, bottom = fig.subfigures(2, 1, height_ratios=[h_fit, h_res])
        impedance_fit_figure(result, top)
        residuals_figure(result, bottom)
    return fig

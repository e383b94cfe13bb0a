"""The free-field transfer functions as a result: :class:`TransferFunctions` prints, plots and saves
itself (transfer CSV v1, :mod:`clmfit.io.transfer_csv`); :func:`load_transfer` reads one back.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from clmfit.checks import MAX_FREQ_HZ, as_array, check_fields, check_path
from clmfit.errors import InputError
from clmfit.plotting import plain_log_ticks
from clmfit.soil.frames import transfer_frame


@dataclass(frozen=True)
class TransferFunctions:
    """Free-field transfer functions H(x, y, ω) of a unit force on foundation 0.

    Attributes
    ----------
    freq_hz : numpy.ndarray, shape (nf,)
        Frequencies [Hz], increasing.
    x_m : numpy.ndarray, shape (nx,)
        Offsets along the track from the loaded foundation, j·spacing, j = 0…nx−1 [m].
    y_m : numpy.ndarray, shape (nd,)
        Lateral distances from the track axis [m], increasing.
    H : numpy.ndarray of complex, shape (nf, nd, nx)
        Vertical surface displacement per unit force [m/N].
    spacing_m : float
        Pitch of the foundations, the step of ``x_m`` [m].
    rayleigh_speed_ms : float
        Rayleigh-wave speed of the (undamped) soil [m/s]; the free-field code removes the
        delay r/c_R before it interpolates H in frequency.
    metadata : dict
        Soil, geometry, method, as header strings of the transfer CSV.
    source : str
        Where it came from (a file, or a description).
    """

    freq_hz: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    H: np.ndarray
    spacing_m: float
    rayleigh_speed_ms: float
    metadata: dict = field(default_factory=dict)
    source: str = ""

    def __post_init__(self):
        where = self.source or type(self).__name__
        f, x, y = (as_array(getattr(self, k), k, where) for k in ("freq_hz", "x_m", "y_m"))
        H = as_array(self.H, "H", where, complex_ok=True)
        if H.shape != (f.size, y.size, x.size) or f.ndim != 1 or f.size == 0:
            raise InputError(f"{where}: H has shape {H.shape}, expected (frequencies, "
                             f"distances, offsets) = {(f.size, y.size, x.size)}", field="H")
        for name, val in (("freq_hz", f), ("x_m", x), ("y_m", y), ("H", H)):
            val.setflags(write=False)
            object.__setattr__(self, name, val)
        check_fields({"spacing_m": self.spacing_m, "rayleigh_speed_ms": self.rayleigh_speed_ms},
                     where)
        for name, val, ok, want in (
                ("freq_hz", f, (f > 0) & (f <= MAX_FREQ_HZ), f"in (0, {MAX_FREQ_HZ:g}] Hz"),
                ("x_m", x, x >= 0, ">= 0 m"), ("y_m", y, y >= 0, ">= 0 m"),
                ("H", H, np.ones(H.shape, bool), "[m/N]")):
            bad = ~(np.isfinite(val) & ok)
            if bad.any():
                raise InputError(f"{where}: {name} holds {val[bad].flat[0]:g}, expected finite "
                                 f"values {want}", field=name)

    @property
    def provenance(self):
        """Where the transfer functions came from (:class:`clmfit.provenance.Provenance`): the
        soil of the header, the pitch, the band.
        """
        from clmfit.provenance import stored

        band = (float(self.freq_hz[0]), float(self.freq_hz[-1])) if self.freq_hz.size else None
        return stored(self.metadata, "transfer", self.source).with_(spacing_m=float(self.spacing_m),
                                                       band_hz=band)

    @property
    def x_max_m(self) -> float:
        """Largest offset held [m]."""
        return float(self.x_m[-1])

    def __repr__(self) -> str:
        return (f"TransferFunctions({self.freq_hz.size} frequencies {self.freq_hz[0]:g}-"
                f"{self.freq_hz[-1]:g} Hz, y = {_list(self.y_m)} m, x = 0-{self.x_max_m:g} m "
                f"step {self.spacing_m:g} m)")

    def __str__(self) -> str:
        lines = [repr(self), f"  source: {self.source or 'computed'}",
                 "  |H| at x = 0 [m/N]:",
                 "  " + "f [Hz]".rjust(8) + "".join(f"{f'y = {y:g} m':>13}" for y in self.y_m)]
        for i in _sample_rows(self.freq_hz.size):
            row = "".join(f"{abs(h):13.3e}" for h in self.H[i, :, 0])
            lines.append(f"  {self.freq_hz[i]:8.3g}{row}")
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        head = "".join(f"<th>y = {y:g} m</th>" for y in self.y_m)
        rows = "".join(
            f"<tr><td>{self.freq_hz[i]:g}</td>"
            + "".join(f"<td>{abs(h):.3e}</td>" for h in self.H[i, :, 0]) + "</tr>"
            for i in _sample_rows(self.freq_hz.size))
        return (f"<p>{_html(repr(self))}</p><table><tr><th>f [Hz]</th>{head}</tr>{rows}"
                "</table><p>|H| at x = 0 [m/N]</p>")

    def plot(self, ax=None):
        """|H| against frequency at x = 0 for each distance (log scales).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; a new figure when omitted.

        Returns
        -------
        matplotlib.figure.Figure
        """
        if ax is None:
            from matplotlib.figure import Figure

            fig = Figure(figsize=(6.4, 4.2), layout="constrained")
            ax = fig.add_subplot()
        for d, y in enumerate(self.y_m):
            ax.loglog(self.freq_hz, np.abs(self.H[:, d, 0]), label=f"y = {y:g} m")
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("|H| at x = 0 [m/N]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        plain_log_ticks(ax)
        return ax.figure

    def save(self, path) -> None:
        """Write the transfer CSV v1 (format ``clmfit-transfer``, :mod:`clmfit.io.transfer_csv`).

        Parameters
        ----------
        path : str or os.PathLike
            The CSV file to write (replaced atomically).
        """
        from clmfit.files.formats import get_format

        get_format("clmfit-transfer").write(path, self)

    to_dataframe = transfer_frame


def load_transfer(path) -> TransferFunctions:
    """Read a transfer CSV v1 (:func:`clmfit.io.transfer_csv.read_transfer`).

    Parameters
    ----------
    path : str or os.PathLike
        The transfer CSV.

    Returns
    -------
    TransferFunctions
        The transfer functions the file holds.
    """
    from clmfit.files.formats import get_format

    return get_format("clmfit-transfer").read(check_path(path))


def _list(values) -> str:
    return ",".join(f"{v:g}" for v in values)


def _html(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _sample_rows(n: int, most: int = 8) -> list:
    """At most ``most`` indices spread over 0…n−1, the first and last included."""
    return sorted(set(np.linspace(0, n - 1, min(n, most)).round().astype(int).tolist()))

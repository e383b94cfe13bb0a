"""Surface displacement spectra under a loaded foundation, and their sums P1, P2.

A :class:`Spectra` holds X_j(ω): the vertical displacement of foundation j per unit force on
foundation 0, on a uniform grid of foundations x_j = j·spacing, j = −n…n. The sums of the
paper's Eqs. (2)–(3) turn it into the two impedances

    P1 = F / Σ_j X_j,        P2 = F / Σ_j (−1)^j X_j.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from clmfit.errors import ClmfitWarning, InputError
from clmfit.frames import spectra_frame

#: Largest :func:`asymmetry` of spectra that are calibrated (a row of foundations loaded at
#: its centre answers symmetrically; FE meshes not quite symmetric about the load differ by
#: a fraction of a percent).
SYMMETRY_TOLERANCE = 0.05
#: Asymmetry above which a calibration warns, below :data:`SYMMETRY_TOLERANCE`.
SYMMETRY_WARNING = 0.01


@dataclass(frozen=True)
class Spectra:
    """Receptances of a row of foundations to a force on the central one.

    Parameters
    ----------
    freq_hz : numpy.ndarray, shape (nf,)
        Frequencies [Hz], strictly increasing and positive.
    j : numpy.ndarray of int, shape (nr,)
        Foundation indices −n…n, increasing, contiguous and symmetric about 0.
    X : numpy.ndarray of complex, shape (nf, nr)
        Displacement per unit force X_j(ω) [m/N].
    spacing_m : float
        Pitch of the foundations along the track [m].
    metadata : dict
        Header metadata of the source (soil, geometry, provenance), as strings.
    mirrored : bool
        True when only x ≥ 0 was given and X(−x) = X(x) was used.
    source : str
        Where the spectra came from (a file name, or a description).
    """

    freq_hz: np.ndarray
    j: np.ndarray
    X: np.ndarray
    spacing_m: float
    metadata: dict = field(default_factory=dict)
    mirrored: bool = False
    source: str = ""

    def __post_init__(self):
        f = np.asarray(self.freq_hz, dtype=float)
        j = np.asarray(self.j, dtype=int)
        X = np.asarray(self.X, dtype=complex)
        if X.shape != (f.size, j.size):
            raise ValueError(f"X has shape {X.shape}, expected {(f.size, j.size)}")
        n = j.size // 2
        if j.size % 2 != 1 or not np.array_equal(j, np.arange(-n, n + 1)):
            raise ValueError("j must be -n..n, contiguous and symmetric")
        for name, val in (("freq_hz", f), ("j", j), ("X", X)):
            val.setflags(write=False)
            object.__setattr__(self, name, val)

    @property
    def n(self) -> int:
        """Number of receivers on each side of the loaded foundation."""
        return self.j.size // 2

    @property
    def x_m(self) -> np.ndarray:
        """Receiver positions along the track [m]."""
        return self.j * self.spacing_m

    @property
    def provenance(self):
        """Where the spectra came from (:class:`clmfit.provenance.Provenance`): the soil of the
        header, the pitch, the band and the inputs recorded when they were written.
        """
        from clmfit.provenance import stored

        band = (float(self.freq_hz.min()), float(self.freq_hz.max())) if self.freq_hz.size \
            else None
        return stored(self.metadata, "spectra", self.source).with_(spacing_m=float(self.spacing_m),
                                                      band_hz=band)

    @property
    def omega(self) -> np.ndarray:
        """Circular frequencies [rad/s]."""
        return 2 * np.pi * self.freq_hz

    def summary_rows(self) -> list:
        """``(label, text)`` pairs: source, frequencies, receivers, spacing, force, mirroring.

        Returns
        -------
        list of (str, str)
            The pairs.
        """
        f = self.freq_hz
        band = f"{f.min():g}–{f.max():g} Hz ({f.size} frequencies)" if f.size else "none"
        return [
            ("source", self.source or "—"),
            ("frequencies", band),
            ("receivers", f"2n+1 = {self.j.size} (n = {self.n}), "
                          f"x = ±{self.n * self.spacing_m:g} m"),
            ("spacing", f"{self.spacing_m:g} m"),
            ("force", self._force_text()),
            ("mirrored", "yes, x < 0 from x > 0 by symmetry" if self.mirrored else "no"),
        ]

    def _force_text(self) -> str:
        """How X_j is normalised: per newton, or per newton on one rail of a two-rail sleeper."""
        if str(self.metadata.get("rails", "1")).strip() in ("2", "2.0"):
            return ("1 N on one rail of a two-rail footprint (X_j is the displacement per "
                    "newton on one rail, twice that per newton on the footprint) [m/N]")
        return "1 N (X_j is the displacement per unit force) [m/N]"

    def __str__(self) -> str:
        """What the spectra hold, one line per item."""
        return "Spectra\n" + "\n".join(f"  {k:<12} {v}" for k, v in self.summary_rows())

    def __repr__(self) -> str:
        f = self.freq_hz
        band = f"{f.min():g}–{f.max():g} Hz" if f.size else "no frequencies"
        return (f"<Spectra {self.source or 'unnamed'}: {f.size} frequencies {band}, "
                f"2n+1 = {self.j.size} receivers at {self.spacing_m:g} m>")

    def _repr_html_(self) -> str:
        import html

        rows = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
                       f"<td style='text-align:left'>{html.escape(v)}</td></tr>"
                       for k, v in self.summary_rows())
        return f"<table><caption>Spectra</caption>{rows}</table>"

    def plot(self, ax=None, receivers=(0, 1, 2, 5)):
        """|X_j| against frequency for a few receivers (log–log).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into; a new detached figure when None.
        receivers : sequence of int
            Foundation indices j to draw (those beyond n are left out).

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn into.
        """
        from clmfit.plotting import figure_and_axes, plain_log_ticks, style

        with style():
            fig, ax = figure_and_axes(ax, (7.0, 3.2))
            for j in [j for j in receivers if abs(j) <= self.n]:
                ax.loglog(self.freq_hz, np.abs(self.at(j)),
                          label=f"j = {j} (x = {j * self.spacing_m:g} m)")
            ax.set_xlabel("frequency [Hz]")
            ax.set_ylabel("|X_j| [m/N]")
            ax.set_title(self.source or "spectra")
            ax.legend(loc="best")
            plain_log_ticks(ax)
        return fig

    def save(self, path, one_sided: bool = False) -> None:
        """Write the spectra CSV, version 1, atomically
        (format ``spectra-csv``, :func:`clmfit.io.spectra_csv.write_spectra`; ``one_sided``
        writes x ≥ 0 only).

        Parameters
        ----------
        path : str or os.PathLike
            The CSV file to write (replaced atomically).
        one_sided : bool
            Write the receivers at x ≥ 0 only (default False: all).
        """
        from clmfit.files.formats import get_format

        get_format("spectra-csv").write(path, self, one_sided=one_sided)

    def at(self, j: int) -> np.ndarray:
        """X_j(ω) for one foundation index [m/N].

        Parameters
        ----------
        j : int
            Foundation index, −n ≤ j ≤ n.

        Returns
        -------
        numpy.ndarray of complex, shape (nf,)
            X_j(ω) [m/N].
        """
        return self.X[:, j + self.n]

    def select(self, fmin_hz: float = -np.inf, fmax_hz: float = np.inf) -> Spectra:
        """The spectra restricted to fmin_hz ≤ f ≤ fmax_hz.

        Parameters
        ----------
        fmin_hz, fmax_hz : float
            The band kept [Hz], both ends included (default all frequencies).

        Returns
        -------
        Spectra
            A new object; ``self`` is unchanged.
        """
        keep = (self.freq_hz >= fmin_hz) & (self.freq_hz <= fmax_hz)
        return Spectra(
            self.freq_hz[keep], self.j, self.X[keep], self.spacing_m,
            dict(self.metadata), self.mirrored, self.source,
        )

    def truncate(self, n: int) -> Spectra:
        """The spectra of the 2n+1 central foundations only.

        Parameters
        ----------
        n : int
            Foundations kept on each side of the loaded one, 0 ≤ n ≤ ``self.n``.

        Returns
        -------
        Spectra
            A new object with indices −n…n.
        """
        if not 0 <= n <= self.n:
            raise InputError(f"{self.source}: n = {n} outside 0..{self.n}")
        cut = slice(self.n - n, self.n + n + 1)
        return Spectra(
            self.freq_hz, self.j[cut], self.X[:, cut], self.spacing_m,
            dict(self.metadata), self.mirrored, self.source,
        )

    to_dataframe = spectra_frame


def direction_problem(spectra: Spectra) -> str | None:
    """Why the spectra look sign-flipped, or None when they do not.

    At low frequency a passive soil moves with the force: X_0 tends to the positive static
    compliance, and with e^{iωt} the driving point absorbs energy (Im X_0 ≤ 0). At the lowest
    frequency of the spectra, Re X_0 < 0 together with Im X_0 ≥ 0 is the displacement opposite
    to the force (e.g. U3 positive upward under a downward force). Re X_0 < 0 with Im X_0 < 0
    is left alone: a foundation above a resonance moves so.

    Parameters
    ----------
    spectra : Spectra
        The spectra to check; X_0 at the lowest frequency decides.

    Returns
    -------
    str or None
        One line for an :class:`InputError`, naming the source.
    """
    if spectra.freq_hz.size == 0:
        return None
    x0 = complex(spectra.X[0, spectra.n])
    if x0.real < 0 and x0.imag >= 0:
        return (
            f"{spectra.source}: at {spectra.freq_hz[0]:g} Hz the loaded foundation moves "
            f"against the force (X_0 = {x0.real:.4g}{x0.imag:+.4g}i m/N, Re X_0 < 0 and "
            "Im X_0 >= 0): a passive soil moves with the force at low frequency; are the "
            "displacements or the force sign-flipped (e.g. U3 positive upward under a downward "
            "force)? Negate the displacements"
        )
    return None


def check_direction(spectra: Spectra) -> None:
    """Raise :class:`InputError` when the spectra look sign-flipped (:func:`direction_problem`).

    Parameters
    ----------
    spectra : Spectra
        The spectra to check.
    """
    problem = direction_problem(spectra)
    if problem:
        raise InputError(problem)


def asymmetry(spectra: Spectra) -> tuple[float, float]:
    """How much the two sides of the spectra differ, in terms of the sums P1, P2 use.

    The median over ω of |Σ_{j>0} s_j X_j − Σ_{j<0} s_j X_j| / |Σ_j s_j X_j| (the larger of
    s_j = 1, P1, and s_j = (−1)^j, P2): the part of each sum that is not symmetric. The median,
    not the largest: shifted positions or a lopsided mesh show at every frequency, while noise
    on the X_j is large only where a sum nearly cancels (0.2 % noise reaches 5 % there).

    Parameters
    ----------
    spectra : Spectra
        The spectra to measure.

    Returns
    -------
    (value, freq_hz)
        The ratio [-] and the frequency [Hz] where it is largest (0 for mirrored spectra or a
        single foundation).
    """
    f = spectra.freq_hz
    if spectra.mirrored or spectra.n == 0 or f.size == 0:
        return 0.0, float(f[0]) if f.size else 0.0
    n = spectra.n
    worst = np.zeros(f.size)
    for sign in (np.ones(spectra.j.size), np.where(spectra.j % 2 == 0, 1.0, -1.0)):
        Xs = spectra.X * sign
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.abs(Xs[:, n + 1:].sum(axis=1) - Xs[:, :n].sum(axis=1)) / np.abs(Xs.sum(axis=1))
        worst = np.maximum(worst, np.where(np.isfinite(r), r, 0.0))
    k = int(np.argmax(worst))
    return float(np.median(worst)), float(f[k])


def check_symmetry(spectra: Spectra) -> None:
    """Refuse spectra whose two sides differ (:data:`SYMMETRY_TOLERANCE`); warn above
    :data:`SYMMETRY_WARNING`.

    X(−x) = X(x) for a row of foundations loaded at its centre; two sides that differ point to
    shifted positions (an ``x_m`` column or node map off by one pitch, a load not at x = 0) or
    to a mesh that is not symmetric, and the fit of k_c, d_c would absorb the error silently.

    Parameters
    ----------
    spectra : Spectra
        The spectra to check (mirrored ones always pass).
    """
    value, f = asymmetry(spectra)
    if value <= SYMMETRY_WARNING:
        return
    text = (f"{spectra.source or 'spectra'}: not symmetric: the receivers at x > 0 and at "
            f"x < 0 differ by {100 * value:.3g} % of the sum of X_j (the median over the "
            f"frequencies; most at {f:g} Hz)")
    if value > SYMMETRY_TOLERANCE:
        raise InputError(
            f"{text}, above {100 * SYMMETRY_TOLERANCE:g} %; a foundation loaded at the centre "
            "of a row answers the same on both sides: check the receiver positions (x_m, the "
            "node map) and that the load is at x = 0, or give only x >= 0 to use the symmetry")
    warnings.warn(f"{text} (above {100 * SYMMETRY_WARNING:g} %); the fit uses both sides as "
                  "given", ClmfitWarning, stacklevel=3)


def impedance_sums(X, j) -> tuple[np.ndarray, np.ndarray]:
    """The overall impedances of the paper's Eqs. (2)–(3) for a unit force.

    Parameters
    ----------
    X : array_like, shape (nf, nr)
        Displacement per unit force X_j(ω) [m/N].
    j : array_like of int, shape (nr,)
        Foundation index of each column.

    Returns
    -------
    P1, P2 : numpy.ndarray, shape (nf,)
        1/Σ_j X_j and 1/Σ_j (−1)^j X_j [N/m].
    """
    X = np.asarray(X, dtype=complex)
    sign = np.where(np.asarray(j) % 2 == 0, 1.0, -1.0)
    return 1.0 / X.sum(axis=1), 1.0 / (X @ sign)


def spectra_impedances(spectra: Spectra) -> tuple[np.ndarray, np.ndarray]:
    """P1(ω), P2(ω) [N/m] of a :class:`Spectra` (see :func:`impedance_sums`).

    Parameters
    ----------
    spectra : Spectra
        The soil spectra [m/N].

    Returns
    -------
    P1, P2 : numpy.ndarray of complex, shape (nf,)
        In-phase and alternating impedances [N/m].
    """
    return impedance_sums(spectra.X, spectra.j)


def spectra_arg(value, name: str = "spectra") -> Spectra:
    """``value`` if it is a :class:`Spectra`, the spectra of the file if it is a path (any
    spectra format, through the registry's ``load_spectra``); :class:`InputError` naming
    ``name`` otherwise.
    """
    from clmfit.checks import check_object

    return check_object(value, name, Spectra, load=_load_spectra)


def _load_spectra(path) -> Spectra:
    from clmfit.files.formats import loader

    return loader("spectra")(path)

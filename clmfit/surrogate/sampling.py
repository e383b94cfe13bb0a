"""The soils of a sweep: a space-filling sample of (E, ρ, ν, β) within ranges.

A Latin hypercube or a scrambled Sobol sequence (:func:`sample_soils`) over the bounds of
:class:`SoilRanges`, seeded through ``numpy.random.default_rng(seed)``; at most
:data:`MAX_SAMPLES` soils (about :data:`SECONDS_PER_SOIL` s of one core each with the default
settings).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from clmfit.checks import check_count
from clmfit.errors import InputError
from clmfit.soil.properties import RANGES, check_property
from clmfit.surrogate.predictor import INPUT_NAMES

DESIGNS = ("lhs", "sobol")
#: Most soils in one dataset.
MAX_SAMPLES = 100_000
#: One core's time per soil with the default settings [s], for the estimates (means over
#: datasets/training.csv, 600 soils, shared 2-core machine: soil solver 0.51 s, each of the two
#: fits 0.02 s, plus the start of the worker).
SECONDS_PER_SOIL = 0.6
#: The option that sets each range, for messages.
RANGE_OPTIONS = {"E_pa": "--E-range", "rho_kgm3": "--rho-range", "nu": "--nu-range",
                 "beta_s": "--beta-range"}


@dataclass(frozen=True)
class SoilRanges:
    """Bounds of the soil space sampled by a sweep, SI units.

    Defaults follow the paper's normalisation maxima: E 20–400 MPa, ρ 1400–2600 kg/m³,
    ν 0.20–0.45, β 1e-4–1.3e-3 s.

    Parameters
    ----------
    E_pa : tuple of float
        Lowest and highest Young's modulus [Pa].
    rho_kgm3 : tuple of float
        Lowest and highest density [kg/m³].
    nu : tuple of float
        Lowest and highest Poisson's ratio [-].
    beta_s : tuple of float
        Lowest and highest damping coefficient β [s].
    """

    E_pa: tuple = (20e6, 400e6)
    rho_kgm3: tuple = (1400.0, 2600.0)
    nu: tuple = (0.20, 0.45)
    beta_s: tuple = (1e-4, 1.3e-3)

    def as_array(self) -> np.ndarray:
        """(4, 2) array of [low, high] per input, ordered as :data:`INPUT_NAMES`.

        Returns
        -------
        numpy.ndarray, shape (4, 2)
            The ranges [SI].
        """
        return np.array([getattr(self, k) for k in INPUT_NAMES], dtype=float)

    def as_dict(self) -> dict:
        """{input: [low, high]}.

        Returns
        -------
        dict of str to list of float
            The ranges [SI].
        """
        return {k: [float(v) for v in getattr(self, k)] for k in INPUT_NAMES}

    def validate(self) -> SoilRanges:
        """Raise :class:`InputError` unless each end of each range is physical and low < high.

        Each end goes through :func:`clmfit.soil.properties.check_property` (refused outside
        the physical range, with the likely unit slip; a warning outside the typical range).

        Returns
        -------
        SoilRanges
            ``self``.
        """
        for name, (lo, hi) in zip(INPUT_NAMES, self.as_array(), strict=True):
            where = f"{RANGE_OPTIONS[name]} {lo:g} {hi:g}"
            for v in (lo, hi):
                check_property(name, float(v), where)
            if not lo < hi:
                unit = "" if RANGES[name].unit == "-" else f" [{RANGES[name].unit}]"
                raise InputError(f"{where}: the low end {lo:g} must be below the high end "
                                 f"{hi:g}{unit}")
        return self


#: The ranges of a sweep unless given.
DEFAULT_RANGES = SoilRanges()


def check_samples(n) -> int:
    """Return ``n`` if it is a number of soils clmfit computes (1 to :data:`MAX_SAMPLES`).

    Parameters
    ----------
    n : int
        Soils asked for (``--samples``).

    Returns
    -------
    int
        ``n``.
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer):
        raise InputError(f"n_samples {n!r}: expected a whole number of soils", field="n_samples")
    n = int(n)
    if n < 1:
        raise InputError(f"n_samples {n}: expected at least 1", field="n_samples")
    if n > MAX_SAMPLES:
        raise InputError(f"n_samples {n}: at most {MAX_SAMPLES} soils per dataset; this many "
                         f"would take about {duration_text(n * SECONDS_PER_SOIL)} of one core "
                         f"(~{SECONDS_PER_SOIL:g} s per soil)", field="n_samples")
    return n


def check_seed(seed) -> int:
    """Return ``seed`` if it is an integer >= 0.

    Parameters
    ----------
    seed : int
        The random seed asked for (``--seed``).

    Returns
    -------
    int
        ``seed``.
    """
    return check_count(seed, "--seed", 0)


def estimate_seconds(n_soils: int, workers: int) -> float:
    """Rough wall time of ``n_soils`` soils on ``workers`` processes [s].

    Parameters
    ----------
    n_soils : int
        Soils to compute.
    workers : int
        Processes computing them.

    Returns
    -------
    float
        The time [s].
    """
    return n_soils * SECONDS_PER_SOIL / max(1, min(int(workers), n_soils))


def duration_text(seconds: float) -> str:
    """``"40 s"``, ``"12 min"``, ``"3.5 h"`` or ``"12 days"`` for a time [s].

    Parameters
    ----------
    seconds : float
        The time [s].

    Returns
    -------
    str
        The time in words.
    """
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 2 * 3600:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.3g} days"


def sample_soils(n: int, ranges: SoilRanges = DEFAULT_RANGES, seed: int = 0,
                 design: str = "lhs") -> np.ndarray:
    """A space-filling sample of soils.

    Parameters
    ----------
    n : int
        Number of soils.
    ranges : SoilRanges
        Bounds of each property; sampled uniformly between them.
    seed : int
        Seed of the scrambling.
    design : {"lhs", "sobol"}
        Latin hypercube (scipy.stats.qmc.LatinHypercube) or scrambled Sobol (first n points).

    Returns
    -------
    numpy.ndarray, shape (n, 4)
        E [Pa], ρ [kg/m³], ν [-], β [s].
    """
    n = check_samples(n)
    ranges.validate()
    rng = np.random.default_rng(check_seed(seed))
    if design == "lhs":
        u = qmc_engine("LatinHypercube", rng).random(int(n))
    elif design == "sobol":
        with warnings.catch_warnings():  # the balance warning for n not a power of 2
            warnings.simplefilter("ignore", UserWarning)
            u = qmc_engine("Sobol", rng, scramble=True).random(int(n))
    else:
        raise InputError(f"design {design!r}: expected one of {', '.join(DESIGNS)}")
    r = ranges.as_array()
    return r[:, 0] + u * (r[:, 1] - r[:, 0])


def qmc_engine(name: str, rng, d: int = 4, **kwargs):
    """A ``scipy.stats.qmc`` engine seeded by a Generator (``rng=`` since SciPy 1.15, ``seed=``
    before).

    Parameters
    ----------
    name : str
        The engine's class in :mod:`scipy.stats.qmc` (``"Sobol"``, ``"Halton"``,
        ``"LatinHypercube"``).
    rng : numpy.random.Generator
        The random source.
    d : int
        Dimensions (default 4: the soil properties).
    **kwargs
        Further arguments of the engine (e.g. ``scramble``).

    Returns
    -------
    scipy.stats.qmc.QMCEngine
        The engine.
    """
    from scipy.stats import qmc

    cls = getattr(qmc, name)
    try:
        return cls(d=d, rng=rng, **kwargs)
    except TypeError:  # SciPy < 1.15
        return cls(d=d, seed=rng, **kwargs)

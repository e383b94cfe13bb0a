"""Normalised sensitivity of each CLM parameter to each soil property, from the networks.

Two normalisations, both from the networks' analytic gradients
(:meth:`clmfit.surrogate.predictor.Surrogate.gradient`) on a Latin-hypercube sample of the
training range:

- over the range (plotted, the paper's Figure 9): R_pk = (∂p/∂s_k) · Δs_k / Δp, with Δs_k the
  width of input k's training range and Δp the spread of p over the sample. R = 1 means that
  sweeping s_k across its range alone moves p across its whole spread. It stays finite where p
  is zero (m_f held at m_f ≥ 0 for stiff soils);
- elasticity: S_pk = (∂p/∂s_k) · s_k / p, the percentage change of p for a 1 % change of s_k,
  averaged over the soils where |p| exceeds 1 % of its largest value (elsewhere it is
  meaningless).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from clmfit.model import PARAMETER_NAMES
from clmfit.surrogate.predictor import INPUT_NAMES, Surrogate

#: Width of one input's cells in the printed table: R, [share], S.
_CELL = 23
#: Soils where |p| is below this fraction of its largest value are left out of the elasticity.
NEAR_ZERO = 0.01


@dataclass(frozen=True)
class Sensitivity:
    """Normalised sensitivities over a sample of soils; arrays (5, 4), rows
    :data:`PARAMETER_NAMES`, columns :data:`INPUT_NAMES`, all dimensionless.

    Attributes
    ----------
    over_range : numpy.ndarray
        Mean of R_pk = (∂p/∂s_k)·Δs_k/Δp.
    share : numpy.ndarray
        Mean |R_pk| normalised so each row sums to 1.
    elasticity : numpy.ndarray
        Mean of S_pk = (∂p/∂s_k)·s_k/p where |p| is not near zero.
    n_soils : int
        Soils in the sample.
    seed : int
        Seed of the sample (−1 when the soils were given).
    constant : numpy.ndarray of bool, shape (5,)
        Parameters that take one value over the whole sample (a network in saturation, or m_f
        clipped at 0 for every soil): their rows are 0, shares included.
    """

    over_range: np.ndarray
    share: np.ndarray
    elasticity: np.ndarray
    n_soils: int
    seed: int
    constant: np.ndarray = field(default_factory=lambda: np.zeros(5, bool))

    def __str__(self) -> str:
        """The table ``clmfit sensitivity`` prints: mean R [share] and elasticity S."""
        lines = [f"sensitivity over the training range, {self.n_soils} soils: R = mean of "
                 "(dp/ds)(range of s)/(spread of p), its share of mean |R|, elasticity S = "
                 "(dp/ds)(s/p)",
                 (f"  {'':6}" + "".join(f"{n:^{_CELL}}" for n in INPUT_NAMES)).rstrip(),
                 f"  {'':6}" + f" {'R':>7} {'share':>6} {'S':>7}" * len(INPUT_NAMES)]
        for i, name in enumerate(PARAMETER_NAMES):
            cells = [f" {self.over_range[i, k]:+7.3f} [{100 * self.share[i, k]:3.0f}%] "
                     f"{self.elasticity[i, k]:+7.3f}" for k in range(4)]
            note = "  (constant over the sample: no sensitivity)" if self.constant[i] else ""
            lines.append(f"  {name:6}" + "".join(cells) + note)
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"<Sensitivity of the 5 CLM parameters over {self.n_soils} soils, seed {self.seed}>"

    def plot(self, fig=None, title: str | None = None):
        """The bars of the paper's Figure 9 (:func:`clmfit.surrogate.plots.sensitivity_figure`).

        Parameters
        ----------
        fig : matplotlib.figure.Figure or matplotlib.figure.SubFigure, optional
            Where to draw; a new figure when None.
        title : str, optional
            Figure title (default: what is plotted and over how many soils); "" for none.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn into.
        """
        from clmfit.surrogate.plots import sensitivity_figure

        return sensitivity_figure(self, fig, title)

    def to_dict(self) -> dict:
        """JSON-ready dict {parameter: {input: {over_range, share, elasticity}}}.

        Returns
        -------
        dict
            The sensitivities.
        """
        return {
            p: {s: {"over_range": float(self.over_range[i, k]), "share": float(self.share[i, k]),
                    "elasticity": float(self.elasticity[i, k])}
                for k, s in enumerate(INPUT_NAMES)}
            for i, p in enumerate(PARAMETER_NAMES)
        }


def sensitivity(model: Surrogate, n_soils: int = 2000, seed: int = 0) -> Sensitivity:
    """Normalised sensitivities over the training range of ``model``.

    Parameters
    ----------
    model : Surrogate
    n_soils : int
        Soils in the Latin-hypercube sample of the training range.
    seed : int
        Seed of the sample.

    Returns
    -------
    Sensitivity
        The sensitivities.
    """
    from clmfit.surrogate.sampling import qmc_engine

    r = model.training_range
    u = qmc_engine("LatinHypercube", np.random.default_rng(seed)).random(int(n_soils))
    soils = r[:, 0] + u * (r[:, 1] - r[:, 0])
    return sensitivity_at(model, soils, seed)


def sensitivity_at(model: Surrogate, soils, seed: int = -1) -> Sensitivity:
    """Normalised sensitivities at the given soils (n, 4) [SI]; Δs is the training range.

    Parameters
    ----------
    model : Surrogate
        The networks.
    soils : array_like, shape (n, 4)
        E [Pa], ρ [kg/m³], ν [-], β [s] of each soil.
    seed : int
        The seed the soils were drawn with, recorded in the result (default −1: not drawn).

    Returns
    -------
    Sensitivity
        The sensitivities.
    """
    values, grads = model.gradient(soils)
    s = np.atleast_2d(np.asarray(soils, float))
    width = model.training_range[:, 1] - model.training_range[:, 0]
    spread = np.ptp(values, axis=0)
    constant = spread == 0
    R = grads * width[None, None, :] / np.where(constant, 1.0, spread)[None, :, None]
    R[:, constant, :] = 0.0
    keep = np.abs(values) > NEAR_ZERO * np.abs(values).max(axis=0)
    keep[:, constant] = False
    with np.errstate(divide="ignore", invalid="ignore"):
        S = grads * s[:, None, :] / values[:, :, None]
    S = np.where(keep[:, :, None], S, 0.0)
    n_keep = np.maximum(keep.sum(axis=0), 1)[:, None]
    mean_abs = np.abs(R).mean(axis=0)
    total = mean_abs.sum(axis=1, keepdims=True)
    return Sensitivity(
        over_range=R.mean(axis=0),
        share=mean_abs / np.where(total > 0, total, 1.0),
        elasticity=S.sum(axis=0) / n_keep,
        n_soils=s.shape[0], seed=seed, constant=constant,
    )


def sensitivity_with_figure(model: Surrogate, plot=None, n_soils: int = 2000,
                            seed: int = 0) -> Sensitivity:
    """:func:`sensitivity`, and its figure saved to ``plot`` when given (``clmfit sensitivity``
    and ``clmfit train --sensitivity`` both run this; they print the result).

    Parameters
    ----------
    model : Surrogate
        The networks.
    plot : str or os.PathLike, optional
        The figure's file (default: no figure).
    n_soils : int
        Random soils within the training range (default 2000).
    seed : int
        Their random seed (default 0).

    Returns
    -------
    Sensitivity
        The sensitivities.
    """
    res = sensitivity(model, n_soils, seed)
    if plot:
        from clmfit.surrogate.plots import plot_sensitivity

        plot_sensitivity(res, plot)
    return res

"""A homogeneous soil's CLM parameters from the trained networks: :func:`predict`.

The networks are the weights shipped with clmfit (:mod:`clmfit.surrogate.weights`) or a given
file or :class:`~clmfit.surrogate.predictor.Surrogate`; the soil is checked, and a prediction
the networks extrapolate or that breaks the constraints warns, as ``clmfit predict`` does.
"""

from __future__ import annotations

from clmfit.soil.properties import INPUT_NAMES
from clmfit.surrogate.predictor import Surrogate, violates_constraints
from clmfit.surrogate.weights import load_weights

#: How :func:`predict` names each soil property in its messages (its keyword arguments).
PREDICT_NAMES = {"E_pa": "E", "rho_kgm3": "rho", "nu": "nu", "beta_s": "beta"}


def predict(E: float, rho: float, nu: float, beta: float, weights=None):
    """The CLM parameters of a homogeneous soil from the trained networks.

    The soil is checked as ``clmfit predict`` checks it (:func:`clmfit.soil.properties.
    check_soil`): a non-physical value is refused, one outside the typical range of soils
    warns, and so does a soil outside the networks' training range (they extrapolate there)
    or a prediction that breaks :data:`clmfit.model.CONSTRAINTS`.

    Parameters
    ----------
    E : float
        Young's modulus [Pa].
    rho : float
        Density [kg/m³].
    nu : float
        Poisson's ratio [-].
    beta : float
        Stiffness-proportional damping β [s].
    weights : str or os.PathLike or Surrogate, optional
        A weights JSON or a loaded :class:`Surrogate`; the weights shipped with clmfit by default.

    Returns
    -------
    CLMParameters
        m_f [kg], k_f [N/m], d_f [N s/m], k_c [N/m], d_c [N s/m].

    Examples
    --------
    >>> import clmfit
    >>> p = clmfit.predict(E=160e6, rho=1600, nu=0.3, beta=4e-4)
    >>> round(p.k_f / 1e6)  # MN/m
    39
    """
    import warnings

    from clmfit.errors import ClmfitWarning
    from clmfit.model import CLMParameters
    from clmfit.soil.properties import check_soil
    from clmfit.surrogate.fit_quality import poor_fit_line

    values = {"E_pa": E, "rho_kgm3": rho, "nu": nu, "beta_s": beta}
    soil = list(check_soil(values, "predict", names=PREDICT_NAMES).values())
    model = weights if isinstance(weights, Surrogate) else load_weights(weights)
    out = model.predict([soil])
    if violates_constraints(out).any():
        warnings.warn("predict: the prediction breaks the stability or passivity constraints "
                      "(k_f + 4 k_c >= 0, d_f + 4 d_c >= 0, ...)", ClmfitWarning, stacklevel=2)
    outside = model.outside_range([soil])[0]
    if outside.any():
        names = ", ".join(PREDICT_NAMES[INPUT_NAMES[k]] for k in range(4) if outside[k])
        warnings.warn(f"predict: the soil lies outside the training range in {names}; the "
                      "networks extrapolate there", ClmfitWarning, stacklevel=2)
    poor = poor_fit_line(model, [soil])
    if poor:
        warnings.warn(f"predict: {poor}", ClmfitWarning, stacklevel=2)
    return CLMParameters.from_array(out[0])

"""Neural-network calibration (the paper's section 3.4): soil (E, ρ, ν, β) → CLM parameters.

- :mod:`~clmfit.surrogate.dataset`: the sweep of soils through the soil solver and the fit;
- :mod:`~clmfit.surrogate.mlp`: one 4 → H → 1 sigmoid network, its gradients and training;
- :mod:`~clmfit.surrogate.training`: the five networks trained on a dataset;
- :mod:`~clmfit.surrogate.predictor`: the five-network predictor;
- :mod:`~clmfit.surrogate.weights`: the JSON weights file (and the weights shipped with clmfit);
- :mod:`~clmfit.surrogate.prediction`: :func:`clmfit.predict`, a soil's parameters from them;
- :mod:`~clmfit.surrogate.sensitivity`, :mod:`~clmfit.surrogate.compare`,
  :mod:`~clmfit.surrogate.export`, :mod:`~clmfit.surrogate.plots`: what a reader checks.
"""

from clmfit.surrogate.predictor import INPUT_NAMES, Surrogate, validate_soils
from clmfit.surrogate.weights import load_weights, save_weights

__all__ = ["INPUT_NAMES", "Surrogate", "load_weights", "save_weights", "validate_soils"]

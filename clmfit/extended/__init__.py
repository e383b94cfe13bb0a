"""The extended CLM (issue 14): P(θ, ω) = P_0(ω) + Σ_k 2(1 − cos kθ) P_k(ω) with rational P_k.

:mod:`~clmfit.extended.model` (the chain), :mod:`~clmfit.extended.fit` (its calibration,
judged on a track by :mod:`clmfit.track.extended_fit`),
:mod:`~clmfit.extended.realisation` (its masses, springs and dashpots),
:mod:`~clmfit.extended.result` (the result object and the calibration JSON); see
docs/extended.md.
"""

#: The ``InputError.field`` names this package raises (each maps to an option in
#: :mod:`clmfit.cli._fields`).
FIELDS = ("neighbours", "order", "tolerance", "fit_fmin_hz", "fit_fmax_hz")

"""Layered viscoelastic half-space: soil profile, wavenumber-domain kernel, foundation spectra.

``foundation_spectra(profile, geometry, freq_hz)`` is the toolkit's own soil "FE run": the
receptances X_j(ω) of a row of surface foundations, ready for :func:`clmfit.fit.fit_clm`.
"""

from clmfit.soil.foundations import FoundationRow
from clmfit.soil.geometry import FoundationGeometry
from clmfit.soil.profile import Layer, SoilProfile
from clmfit.soil.solver import DEFAULT_FREQ_HZ, foundation_spectra
from clmfit.soil.wavenumber import QuadratureSettings

__all__ = [
    "DEFAULT_FREQ_HZ",
    "FoundationGeometry",
    "FoundationRow",
    "Layer",
    "QuadratureSettings",
    "SoilProfile",
    "foundation_spectra",
    "read_profile",
]


def __getattr__(name):
    # The layers.csv reader lives with the other formats in clmfit.io, which imports this
    # package: the registry names it, so that this package imports no format.
    if name == "read_profile":
        from clmfit.files.formats import get_format

        return get_format("soil-profile").reader_function
    if name == "Foundations":  # the old name of FoundationRow, for one release
        from clmfit.soil import foundations

        return foundations.__getattr__(name)
    raise AttributeError(f"module 'clmfit.soil' has no attribute {name!r}")

"""Number formatting shared by the report sections: the tables' own
(:func:`clmfit.tables.significant`, :func:`clmfit.tables.decimals`), an em dash when not finite.
"""

from __future__ import annotations

from clmfit.tables import decimals as fixed
from clmfit.tables import significant as fmt

__all__ = ["fixed", "fmt"]

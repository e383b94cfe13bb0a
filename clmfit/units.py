"""The five CLM parameters by name, and the units of the paper's Table 1 they are shown in.

Every parameter is held in SI; what a person reads is in the engineering units of Table 1:
m_f [kg], k_f [MN/m], d_f [kNs/m], k_c [MN/m], d_c [kNs/m]. The model
(:mod:`clmfit.model`), its tables (:mod:`clmfit.tables`) and the provenance records
(:mod:`clmfit.provenance`) all take the names and the units from here.
"""

from __future__ import annotations

#: The CLM parameters, in the order of every array and table of them.
PARAMETER_NAMES = ("m_f", "k_f", "d_f", "k_c", "d_c")

#: Factor from SI to the engineering units of the paper's Table 1, and the unit's label.
TABLE1_UNITS = {
    "m_f": (1.0, "kg"),
    "k_f": (1e-6, "MN/m"),
    "d_f": (1e-3, "kNs/m"),
    "k_c": (1e-6, "MN/m"),
    "d_c": (1e-3, "kNs/m"),
}


def values_line(values: dict) -> str:
    """Parameters given as a dict (SI) in one line, Table 1 units, 4 significant digits."""
    return ", ".join(f"{k} = {float(v) * TABLE1_UNITS[k][0]:.4g} {TABLE1_UNITS[k][1]}"
                     for k, v in values.items() if k in TABLE1_UNITS
                     and isinstance(v, int | float) and not isinstance(v, bool))

"""The one table from the library's parameter names (an InputError's ``field``) to options.

The library names a parameter as its functions and files do (``E_pa``, ``n_theta``, ``dt``);
a command names it as the user typed it (``--E``, ``--n-theta``, ``--dt``). Every command that
puts an option name into a message, or hands option names to a library check (``names=`` of
:func:`clmfit.soil.properties.check_soil`), takes them from here.

Parameters read from a file (the track and vehicle JSON) are named by their key there, which
is the field itself: :data:`FILE_KEYS`.
"""

from __future__ import annotations

from clmfit.run.vehicle import FIELDS as VEHICLE_FIELDS
from clmfit.track.parameters import FIELDS as TRACK_FIELDS

#: Library field → option.
OPTIONS = {
    # soil properties (clmfit.soil.properties.FIELDS): clmfit soil, clmfit predict
    "E_pa": "--E",
    "rho_kgm3": "--rho",
    "nu": "--nu",
    "beta_s": "--beta",
    "xi": "--xi",
    # foundation geometry (clmfit.soil.FoundationGeometry): clmfit soil
    "spacing_m": "--spacing",
    "n": "--n",
    "patch_x_m": "--patch-x",
    "patch_y_m": "--patch-y",
    # time step of a vehicle run (clmfit.run.time_step.FIELDS): clmfit simulate
    "dt": "--dt",
    "dt_fmax_hz": "--dt-fmax",
    # the soil forces of a vehicle run (clmfit.run.runs, clmfit.run.soil_forces)
    "forces_dt": "--forces-dt",
    "forces_length_m": "--forces-length",
    "forces_taper_m": "--forces-taper",
    # the vehicle run (clmfit.simulate): clmfit simulate, clmfit report
    "speed_kmh": "--speed",
    "n_sleepers": "--sleepers",
    "elements_per_bay": "--elements-per-bay",
    "clearance_m": "--clearance",
    "c_h": "--hertz",
    # track receptance (clmfit.track.receptance_size.FIELDS): clmfit receptance
    "freq_hz": "--fmin/--fmax/--df",
    "n_theta": "--n-theta",
    "n_transfer": "--transfer-n",
    # extended CLM (clmfit.extended.FIELDS): clmfit calibrate --extended
    "neighbours": "--neighbours",
    "order": "--order",
    "tolerance": "--tolerance",
    "fit_fmin_hz": "--fit-fmin",
}

#: Fields named by their key in a file (``--track``, ``--vehicle``), not by an option.
FILE_KEYS = frozenset(TRACK_FIELDS) | frozenset(VEHICLE_FIELDS)

#: The soil properties and the foundation geometry of ``clmfit soil``, in the table's order.
SOIL_FIELDS = ("E_pa", "rho_kgm3", "nu", "beta_s", "xi")
GEOMETRY_FIELDS = ("spacing_m", "n", "patch_x_m", "patch_y_m")


def option_names(fields) -> dict:
    """``{field: option}`` for ``fields``, as the ``names=`` of a library check takes it."""
    return {f: OPTIONS[f] for f in fields}


def option_of(error) -> str | None:
    """The option that sets the parameter an :class:`~clmfit.errors.InputError` names, if any."""
    return OPTIONS.get(getattr(error, "field", None))


def as_option(error):
    """``error`` with the library's parameter name that starts its message (``speed_kmh = -3:
    ...``) replaced by the option the user typed (``--speed = -3: ...``); else ``error``.
    """
    option, text = option_of(error), str(error)
    if option is None or not text.startswith(f"{error.field} "):
        return error
    return type(error)(option + text[len(error.field):], field=error.field)

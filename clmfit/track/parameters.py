"""Parameters of the ballasted track of Figure 2 of [1]_, for one rail (SI units).

A 2D model of one rail carries half of everything across the track: half the sleeper mass, the
pad and ballast of one rail seat, and (in a vehicle run) half the axle load. The defaults are a
ballasted high-speed track with UIC60 rails on concrete monoblock sleepers at 0.6 m, with typical
pad and ballast values: [1]_ gives no track values, and takes its two-layer track model from
[2]_.

References
----------
.. [1] G. Kouroussis et al., "A coupled lumped mass system for soil representation in
   railway dynamics and vibration modelling" (see README.md, References).
.. [2] G. Kouroussis, J. Florentin and O. Verlinden, "Ground vibrations induced by
   intercity/interregion trains: a numerical prediction based on the multibody/finite element
   modeling approach", Journal of Vibration and Control, vol. 22, no. 20, pp. 4192-4210, 2016.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace

from clmfit.checks import SPACING_LIMITS_M, check_object
from clmfit.errors import InputError
from clmfit.files.json_params import check_physical, numeric_fields, read_json_object

#: The rail models: the paper's Euler–Bernoulli rail (the default) and a Timoshenko rail.
RAIL_MODELS = ("euler-bernoulli", "timoshenko")


@dataclass(frozen=True)
class TrackParameters:
    """One rail on discrete pads, sleepers and ballast.

    Parameters
    ----------
    E_r : float
        Young's modulus of the rail [Pa]. Steel, 210 GPa.
    I_r : float
        Second moment of area of the rail about its horizontal axis [m^4]. UIC60: 3055 cm^4.
    A_r : float
        Cross-section of the rail [m^2]. UIC60: 76.70 cm^2 (60.2 kg/m).
    rho_r : float
        Density of the rail [kg/m^3]. Steel, 7850.
    k_p : float
        Rail pad stiffness [N/m]. 150 MN/m, a medium-stiff studded pad.
    d_p : float
        Rail pad damping [N s/m]. 15 kNs/m.
    m_s : float
        Sleeper mass carried by one rail [kg]. Half of a 290 kg monoblock.
    k_b : float
        Ballast stiffness under one rail seat [N/m]. 60 MN/m, so that the Table 1 soil of [1]_
        (k_f ≈ 36 MN/m) gives k_b/k_f ≈ 1.6, its "soft soil" case.
    d_b : float
        Ballast damping under one rail seat [N s/m]. 30 kNs/m.
    spacing : float
        Sleeper pitch [m]. 0.6.
    G_r : float
        Shear modulus of the rail [Pa]. Steel, E/(2(1 + 0.3)) = 80.77 GPa.
    kappa_r : float
        Shear coefficient of the rail section in vertical bending [-]. 0.4, the value usual
        for a UIC60 rail (it puts the pinned–pinned frequency of a 0.6 m bay near 1070 Hz).
    rail_model : str
        ``euler-bernoulli`` (the default, the paper's rail: G_r and kappa_r unused) or
        ``timoshenko`` (shear deformation and rotary inertia, :mod:`clmfit.track.timoshenko`).
    """

    E_r: float = 210e9
    I_r: float = 3.055e-5
    A_r: float = 7.670e-3
    rho_r: float = 7850.0
    k_p: float = 150e6
    d_p: float = 15e3
    m_s: float = 145.0
    k_b: float = 60e6
    d_b: float = 30e3
    spacing: float = 0.6
    G_r: float = 210e9 / 2.6
    kappa_r: float = 0.4
    rail_model: str = "euler-bernoulli"

    def __post_init__(self):
        self.validate(type(self).__name__)

    @property
    def EI(self) -> float:
        """Bending stiffness of the rail [N m^2]."""
        return self.E_r * self.I_r

    @property
    def mass_per_length(self) -> float:
        """Rail mass per metre [kg/m]."""
        return self.rho_r * self.A_r

    @property
    def shear_stiffness(self) -> float:
        """Shear stiffness κGA of the rail [N]."""
        return self.kappa_r * self.G_r * self.A_r

    @property
    def rotary_inertia(self) -> float:
        """Rotary inertia ρI of the rail per metre [kg m]."""
        return self.rho_r * self.I_r

    def as_dict(self) -> dict:
        """The parameters as a plain dict (SI).

        Returns
        -------
        dict
            The fields.
        """
        return asdict(self)

    def validate(self, source: str = "track") -> TrackParameters:
        """Raise :class:`InputError` for non-physical values; return self.

        Construction calls it (``source`` the class's name); every field must be a finite
        number, positive but for the dampings (>= 0).

        Parameters
        ----------
        source : str
            What the message calls the track (a file name, default ``"track"``).

        Returns
        -------
        TrackParameters
            ``self``.
        """
        _check_values(self.as_dict(), source)
        return self


def _check_values(values: dict, source: str) -> None:
    """The check of :meth:`TrackParameters.validate`, on ``{field: value}`` (of a file)."""
    model = values.get("rail_model", RAIL_MODELS[0])
    if not isinstance(model, str) or model not in RAIL_MODELS:
        raise InputError(f"{source}: rail_model {model!r}: expected one of "
                         f"{', '.join(RAIL_MODELS)}", field="rail_model")
    check_physical(values, source, may_be_zero=("d_p", "d_b"), text=("rail_model",))


#: The track parameters, by the names of :class:`TrackParameters` (the keys of a track JSON),
#: as :func:`check_plausible` names them in an :class:`InputError`'s ``field``.
FIELDS = tuple(f.name for f in fields(TrackParameters))

#: Plausible range of each track parameter in SI units [lower, upper], and its unit. A value
#: outside it is almost always a unit mistake (GPa for Pa, cm^4 for m^4, kN/m for N/m, ...).
PLAUSIBLE_RANGES = {
    "E_r": (1e10, 1e12, "Pa"),
    "I_r": (1e-7, 1e-3, "m^4"),
    "A_r": (1e-4, 1e-1, "m^2"),
    "rho_r": (1e3, 2e4, "kg/m^3"),
    "k_p": (1e5, 1e11, "N/m"),
    "d_p": (0.0, 1e7, "N s/m"),
    "m_s": (1.0, 5e3, "kg"),
    "k_b": (1e5, 1e11, "N/m"),
    "d_b": (0.0, 1e7, "N s/m"),
    "spacing": (*SPACING_LIMITS_M, "m"),
    "G_r": (1e9, 1e12, "Pa"),
    "kappa_r": (0.05, 1.0, "-"),
}


def check_plausible(track, source: str = "track", ranges: dict | None = None):
    """Raise :class:`InputError` for a value outside its plausible range; return ``track``.

    Parameters
    ----------
    track : dataclass instance
        Track parameters (or any parameter set with the fields of ``ranges``).
    source : str
        The file, for the message.
    ranges : dict, optional
        Field → (lower, upper, unit); :data:`PLAUSIBLE_RANGES` by default.

    Returns
    -------
    TrackParameters
        ``track``.

    Raises
    ------
    InputError
        Its ``field`` is the parameter's name (a key of the track JSON).
    """
    for name, (lo, hi, unit) in (PLAUSIBLE_RANGES if ranges is None else ranges).items():
        v = getattr(track, name)
        if not lo <= v <= hi:
            raise InputError(
                f"{source}: {name} = {v:g} is outside the plausible range {lo:g}..{hi:g} {unit}; "
                "expected SI units", field=name
            )
    return track


def track_arg(value, name: str = "track", default: bool = False) -> TrackParameters:
    """``value`` if it is a :class:`TrackParameters`, the track of the JSON if it is a path
    (the default track for None when ``default``); :class:`InputError` naming ``name``.

    Parameters
    ----------
    value : TrackParameters, str, os.PathLike or None
        The track, or the path of a track JSON.
    name : str
        The parameter's name, for the message (default ``"track"``).
    default : bool
        Take None for the default :class:`TrackParameters` (default False: None is refused).

    Returns
    -------
    TrackParameters
        The track.
    """
    if value is None and default:
        return TrackParameters()
    return check_object(value, name, TrackParameters, load=load_track)


def load_track(path=None, overrides: dict | None = None) -> TrackParameters:
    """Default track parameters, overridden by a JSON file and then by ``overrides``.

    Parameters
    ----------
    path : str or os.PathLike, optional
        JSON object with any of the keys of :class:`TrackParameters`, in SI units
        (``rail_model`` a string).
    overrides : dict, optional
        Further values, applied last.

    Returns
    -------
    TrackParameters
        The track.

    Raises
    ------
    InputError
        Unknown keys, non-numbers, non-physical values, values outside
        :data:`PLAUSIBLE_RANGES` (wrong units).
    """
    values: dict = {}
    source = "track"
    if path is not None:
        source = str(path)
        values = read_json_object(path, "track parameters")
    values.update(overrides or {})
    model = values.pop("rail_model", TrackParameters.rail_model)
    if not isinstance(model, str):
        raise InputError(f"{source}: rail_model = {model!r}, expected one of "
                         f"{', '.join(RAIL_MODELS)}", field="rail_model")
    clean = numeric_fields(values, TrackParameters, source)
    _check_values({**clean, "rail_model": model}, source)  # named by the file, not the class
    return check_plausible(replace(TrackParameters(), rail_model=model, **clean), source)

"""The single-axle half-bogie of Figure 10 of [1]_ and its one-rail share.

Three rigid bodies move vertically: the car body (m_c), the bogie frame (m_b) and the
wheelset (m_w). The primary suspension (k_1, d_1) joins wheelset and bogie frame, the secondary
suspension (k_2, d_2) joins bogie frame and car body. The values of [1]_ (its section 4) are
those of one axle: a quarter of a car body, half a bogie frame and one wheelset, 17 t in all.

One rail carries half of the axle. The 2D one-rail model therefore uses half of every mass,
stiffness and damping: the vehicle's natural frequencies and damping ratios are those of the
axle, and the static wheel load is g (m_c + m_b + m_w) / 2. Vertical displacements are positive
downwards, measured from the unloaded geometry (gravity acts).

References
----------
.. [1] G. Kouroussis et al., "A coupled lumped mass system for soil representation in
   railway dynamics and vibration modelling" (see README.md, References).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from clmfit.errors import InputError
from clmfit.files.json_params import check_physical, numeric_fields, read_json_object

#: Standard gravity [m/s^2].
GRAVITY = 9.81

#: Share of the axle carried by the one rail of a 2D model.
RAIL_SHARE = 0.5

#: Plausible range of each vehicle parameter (per axle, SI) [lower, upper], and its unit: from a
#: light tram axle to a heavy freight axle; outside it a value is almost always a unit mistake.
PLAUSIBLE_RANGES = {
    "m_c": (100.0, 1e5, "kg"),
    "m_b": (10.0, 2e4, "kg"),
    "m_w": (10.0, 1e4, "kg"),
    "k_1": (1e3, 1e10, "N/m"),
    "d_1": (0.0, 1e7, "N s/m"),
    "k_2": (1e3, 1e10, "N/m"),
    "d_2": (0.0, 1e7, "N s/m"),
    "wheel_radius": (0.1, 1.5, "m"),
    "rail_radius": (0.02, 2.0, "m"),
}
#: Plausible static load of one axle on both rails [N], g (m_c + m_b + m_w): from a light
#: axle (2 t: a track trolley, a light tram or an empty wagon weigh 2 to 5 t per axle) to
#: the heaviest heavy-haul axles in service (about 40 t, 392 kN; UIC 700's heaviest line
#: class, E5, is 25 t). Outside it a load is a unit mistake (kg or N for kN, t for kN).
AXLE_LOAD_RANGE_N = (20e3, 400e3)
#: The vehicle parameters (the keys of a vehicle JSON), as the range check
#: (:func:`clmfit.track.parameters.check_plausible`) names them in an InputError's ``field``.
FIELDS = tuple(PLAUSIBLE_RANGES)

#: The fields that may be 0 (the dampings); every other one must be positive.
MAY_BE_ZERO = ("d_1", "d_2")

#: Keys a vehicle file must give; the contact radii are optional.
REQUIRED_KEYS = ("m_c", "m_b", "m_w", "k_1", "d_1", "k_2", "d_2")


@dataclass(frozen=True)
class VehicleParameters:
    """One axle of the vehicle of Figure 10 (SI units).

    Parameters
    ----------
    m_c : float
        Car body mass carried by the axle [kg]. 13.4 t.
    m_b : float
        Bogie frame mass carried by the axle [kg]. 1.6 t.
    m_w : float
        Wheelset mass [kg]. 2 t.
    k_1 : float
        Primary suspension stiffness, wheelset–bogie frame [N/m]. 0.61 MN/m.
    d_1 : float
        Primary suspension damping [N s/m]. 20 kNs/m.
    k_2 : float
        Secondary suspension stiffness, bogie frame–car body [N/m]. 1.05 MN/m.
    d_2 : float
        Secondary suspension damping [N s/m]. 5 kNs/m.
    wheel_radius : float
        Wheel rolling radius [m]. 0.46.
    rail_radius : float
        Rail crown radius [m]. 0.30.
    """

    m_c: float = 13.4e3
    m_b: float = 1.6e3
    m_w: float = 2.0e3
    k_1: float = 0.61e6
    d_1: float = 20e3
    k_2: float = 1.05e6
    d_2: float = 5e3
    wheel_radius: float = 0.46
    rail_radius: float = 0.30

    def __post_init__(self):
        self.validate(type(self).__name__)

    def validate(self, source: str = "vehicle") -> VehicleParameters:
        """Raise :class:`InputError` for non-physical values; return self.

        Construction calls it (``source`` the class's name); every field must be a finite
        number, positive but for the dampings (>= 0).

        Parameters
        ----------
        source : str
            What the message calls the vehicle (a file name, default ``"vehicle"``).

        Returns
        -------
        VehicleParameters
            ``self``.
        """
        check_physical(self, source, may_be_zero=MAY_BE_ZERO)
        return self

    def as_dict(self) -> dict:
        """The parameters as a plain dict (SI).

        Returns
        -------
        dict
            The fields.
        """
        return asdict(self)

    @property
    def static_wheel_load(self) -> float:
        """Static load of one wheel on its rail, g (m_c + m_b + m_w)/2 [N]."""
        return RAIL_SHARE * GRAVITY * (self.m_c + self.m_b + self.m_w)

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mass, damping and stiffness matrices of the one-rail vehicle.

        Returns
        -------
        (M, C, K) : three (3, 3) arrays
            Degrees of freedom (z_c, z_b, z_w), positive down [m]; units kg, N s/m, N/m. The
            wheelset has no support here: the contact force adds it.
        """
        s = RAIL_SHARE
        m = s * np.diag([self.m_c, self.m_b, self.m_w])

        def chain(k1, k2):
            return s * np.array([[k2, -k2, 0.0], [-k2, k2 + k1, -k1], [0.0, -k1, k1]])

        return m, chain(self.d_1, self.d_2), chain(self.k_1, self.k_2)

    def static_offsets(self) -> np.ndarray:
        """Static (z_c, z_b, z_w) relative to the wheelset, z_w = 0 [m], positive down.

        The secondary suspension carries the car body, the primary carries body and frame.

        Returns
        -------
        numpy.ndarray, shape (3,)
            The offsets [m].
        """
        dz_cb = GRAVITY * self.m_c / self.k_2
        dz_bw = GRAVITY * (self.m_c + self.m_b) / self.k_1
        return np.array([dz_cb + dz_bw, dz_bw, 0.0])


def load_vehicle(path=None) -> VehicleParameters:
    """The vehicle of the CLM paper (section 4), or the one of a JSON file.

    Parameters
    ----------
    path : str or os.PathLike, optional
        JSON object with every key of :data:`REQUIRED_KEYS` (per axle, SI) and optionally
        ``wheel_radius`` and ``rail_radius`` [m].

    Returns
    -------
    VehicleParameters
        The vehicle.

    Raises
    ------
    InputError
        Missing or unknown keys, non-numbers, non-physical values, values outside
        :data:`PLAUSIBLE_RANGES` (wrong units).
    """
    if path is None:
        return VehicleParameters()
    source = str(path)
    values = read_json_object(path, "vehicle parameters")
    from clmfit.track.parameters import check_plausible

    clean = numeric_fields(values, VehicleParameters, source, required=REQUIRED_KEYS)
    check_physical(clean, source, may_be_zero=MAY_BE_ZERO)  # named by the file, not the class
    vehicle = check_plausible(VehicleParameters(**clean), source, PLAUSIBLE_RANGES)
    check_axle_load(GRAVITY * (vehicle.m_c + vehicle.m_b + vehicle.m_w),
                    f"{source}: g (m_c + m_b + m_w)", "the masses of one axle in kg")
    return vehicle


def check_axle_load(load_n: float, where: str,
                    expected: str = "the load of one axle on both rails in kN") -> None:
    """Raise :class:`InputError` for a static axle load outside :data:`AXLE_LOAD_RANGE_N`.

    Parameters
    ----------
    load_n : float
        Static load of one axle on both rails [N].
    where : str
        The file and key, for the message.
    expected : str
        What the file should give, for the message.
    """
    lo, hi = AXLE_LOAD_RANGE_N
    if not lo <= load_n <= hi:
        raise InputError(
            f"{where}: axle load {load_n / 1e3:.6g} kN ({load_n / GRAVITY / 1e3:.4g} t) is "
            f"outside the plausible range {lo / 1e3:g} to {hi / 1e3:g} kN per axle (2 t, a "
            f"light axle, to 40 t, the heaviest heavy-haul axles); expected {expected}")

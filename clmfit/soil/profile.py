"""Soil profiles: horizontally layered isotropic viscoelastic layers over a half-space.

A :class:`Layer` holds the elastic properties and damping of one layer (``thickness_m = inf``
for the half-space); a :class:`SoilProfile` is the stack, top down, and the damping model:

- ``"stiffness"`` (the paper's): E* = E (1 + iωβ), β [s], so the loss factor grows with frequency;
- ``"hysteretic"``: E* = E (1 + 2iξ), ξ the frequency-independent damping ratio.

Both Lamé constants are scaled by the same complex factor (ν stays real).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from clmfit.errors import ClmfitWarning, InputError
from clmfit.soil.properties import LENGTH_SLIPS, check_property, slip_hint

DAMPING_MODELS = ("stiffness", "hysteretic")

#: The damping field each damping model uses.
DAMPING_FIELDS = {"stiffness": "beta_s", "hysteretic": "xi"}

#: Most layers above the half-space: each layer adds about 0.3 µs per quadrature node, and
#: deeper layers are hidden by the upper ones; 50 layers is ten times the benchmark's profile.
MAX_LAYERS = 50

#: Thickest layer taken without a warning [m]: a thicker one is more likely a thickness in cm
#: or mm (the column is in m) than a layer of a track's soil.
THICK_LAYER_M = 100.0
#: Thicknesses a unit slip is corrected to, for the warning's "did you mean" [m].
_THICKNESS_GUESSES_M = (0.05, THICK_LAYER_M)


@dataclass(frozen=True)
class Layer:
    """One isotropic viscoelastic layer.

    Parameters
    ----------
    thickness_m : float
        Thickness [m]; ``math.inf`` for the half-space at the bottom.
    E_pa : float
        Young's modulus [Pa].
    rho_kgm3 : float
        Density [kg/m^3].
    nu : float
        Poisson's ratio [-], in [0, 0.495].
    beta_s : float
        Stiffness-proportional damping coefficient β [s] (damping model ``"stiffness"``).
    xi : float
        Hysteretic damping ratio ξ [-] (damping model ``"hysteretic"``).
    """

    thickness_m: float
    E_pa: float
    rho_kgm3: float
    nu: float
    beta_s: float = 0.0
    xi: float = 0.0

    @property
    def is_halfspace(self) -> bool:
        """True for the semi-infinite bottom layer."""
        return math.isinf(self.thickness_m)

    @property
    def mu_pa(self) -> float:
        """Shear modulus G = E / (2(1 + ν)) [Pa]."""
        return self.E_pa / (2.0 * (1.0 + self.nu))

    @property
    def cs_ms(self) -> float:
        """Shear-wave speed √(G/ρ) of the undamped material [m/s]."""
        return math.sqrt(self.mu_pa / self.rho_kgm3)

    @property
    def cp_ms(self) -> float:
        """Compressional-wave speed √((λ + 2G)/ρ) of the undamped material [m/s]."""
        return self.cs_ms * math.sqrt(2.0 * (1.0 - self.nu) / (1.0 - 2.0 * self.nu))

    def validate(self, where: str = "layer", damping: str = "stiffness", names: dict | None = None,
                 warn: bool = True) -> Layer:
        """Check the layer with :mod:`clmfit.soil.properties`; return self.

        Parameters
        ----------
        where : str
            Where the layer comes from (``"layers.csv: line 3"``), put before each message.
        damping : {"stiffness", "hysteretic"}
            The profile's damping model: only the damping it uses (``beta_s`` or ``xi``) is
            checked.
        names : dict, optional
            How the user wrote each field (``{"E_pa": "--E"}``); the property's symbol by
            default.
        warn : bool
            Warn (ClmfitWarning) for values outside the typical range of soils, and for a
            layer thicker than :data:`THICK_LAYER_M` (a thickness in cm or mm, most likely).

        Returns
        -------
        Layer
            ``self``.

        Raises
        ------
        InputError
            A non-physical value, or a thickness that is not > 0 (or inf for the half-space).
        """
        names = names or {}
        for field in ("E_pa", "rho_kgm3", "nu", DAMPING_FIELDS.get(damping, "beta_s")):
            check_property(field, getattr(self, field), where, names.get(field), warn)
        t = self.thickness_m
        name = names.get("thickness_m", "thickness_m")
        prefix = f"{where}: " if where else ""
        if isinstance(t, bool) or not (isinstance(t, int | float) and t > 0 and not math.isnan(t)):
            raise InputError(f"{prefix}{name} = {t!r}, expected a thickness > 0 [m] "
                             "(or inf for the half-space)")
        if warn and THICK_LAYER_M < t < math.inf:
            hint = slip_hint(t, LENGTH_SLIPS, *_THICKNESS_GUESSES_M, "m")
            warnings.warn(f"{prefix}{name} = {t:g} m is thicker than the {THICK_LAYER_M:g} m a "
                          f"layer of a track's soil usually is; check its unit (m){hint}",
                          ClmfitWarning, stacklevel=2)
        return self


@dataclass(frozen=True)
class SoilProfile:
    """A stack of layers, top down, ending with a half-space.

    Parameters
    ----------
    layers : tuple of Layer
        Top down; the last one has ``thickness_m = inf`` (the half-space), no other has.
    damping : {"stiffness", "hysteretic"}
        Which damping of each layer is used: ``beta_s`` (E* = E(1 + iωβ)) or ``xi``
        (E* = E(1 + 2iξ)).
    """

    layers: tuple
    damping: str = "stiffness"

    def __post_init__(self):
        object.__setattr__(self, "layers", tuple(self.layers))

    @classmethod
    def homogeneous(cls, E: float, rho: float, nu: float, beta: float) -> SoilProfile:
        """A homogeneous half-space: E [Pa], ρ [kg/m³], ν [-], stiffness-proportional damping
        β [s] (E* = E(1 + iωβ)).

        Parameters
        ----------
        E : float
            Young's modulus [Pa].
        rho : float
            Density [kg/m³].
        nu : float
            Poisson's ratio [-].
        beta : float
            Stiffness-proportional damping coefficient [s].

        Returns
        -------
        SoilProfile
            One layer of infinite thickness, ``"stiffness"`` damping.
        """
        return cls((Layer(math.inf, E, rho, nu, beta),), "stiffness")

    @property
    def is_homogeneous(self) -> bool:
        """True when the profile is a single half-space."""
        return len(self.layers) == 1

    @property
    def halfspace(self) -> Layer:
        """The bottom layer."""
        return self.layers[-1]

    def validate(self, source: str = "profile", warn: bool = True) -> SoilProfile:
        """Raise :class:`InputError` for a non-physical or incomplete profile; return self.

        Parameters
        ----------
        source : str
            Where the profile comes from, put before each message.
        warn : bool
            Warn for properties outside the typical range of soils (see
            :func:`clmfit.soil.properties.check_property`).

        Returns
        -------
        SoilProfile
            ``self``.
        """
        if self.damping not in DAMPING_MODELS:
            raise InputError(f"{source}: damping model {self.damping!r}, expected one of "
                             f"{', '.join(DAMPING_MODELS)}")
        if not self.layers:
            raise InputError(f"{source}: no layers; expected at least the half-space")
        if len(self.layers) > MAX_LAYERS + 1:
            raise InputError(f"{source}: {len(self.layers) - 1} layers over the half-space; "
                             f"at most {MAX_LAYERS} are accepted (each costs about as much as "
                             "the whole homogeneous solve)")
        for i, layer in enumerate(self.layers):
            if not isinstance(layer, Layer):
                raise InputError(f"{source}: layer {i + 1} is {type(layer).__name__}, "
                                 "expected a Layer")
            layer.validate(f"{source}: layer {i + 1}", self.damping, warn=warn)
        if not self.layers[-1].is_halfspace:
            raise InputError(f"{source}: the last layer has a thickness of "
                             f"{self.layers[-1].thickness_m:g} m; expected a half-space "
                             "(an empty thickness, or inf) at the bottom")
        for i, layer in enumerate(self.layers[:-1]):
            if layer.is_halfspace:
                raise InputError(f"{source}: layer {i + 1} is a half-space but is not the last; "
                                 "only the bottom layer may have an infinite thickness")
        return self

    def loss_factors(self, omega) -> np.ndarray:
        """The complex modulus factors E*/E of every layer, shape (n_layers, nf) [-].

        Parameters
        ----------
        omega : array_like, shape (nf,)
            Circular frequencies [rad/s].

        Returns
        -------
        numpy.ndarray of complex, shape (n_layers, nf)
            E*/E [-].
        """
        w = np.asarray(omega, dtype=float)
        if self.damping == "stiffness":
            return np.array([1.0 + 1j * w * layer.beta_s for layer in self.layers])
        return np.array([np.full(w.shape, 1.0 + 2j * layer.xi) for layer in self.layers])

    def metadata(self) -> dict:
        """The profile as header strings of the spectra CSV.

        Returns
        -------
        dict of str to str
            The header keys and values.
        """
        damp = "beta_s" if self.damping == "stiffness" else "xi"
        rows = []
        for layer in self.layers:
            t = "inf" if layer.is_halfspace else f"{layer.thickness_m:g}"
            d = layer.beta_s if self.damping == "stiffness" else layer.xi
            rows.append(f"h={t} E={layer.E_pa:g} rho={layer.rho_kgm3:g} nu={layer.nu:g} "
                        f"{damp}={d:g}")
        meta = {
            "soil_layers": str(len(self.layers) - 1),
            "soil_profile": "; ".join(rows) + " (top down, SI; h=inf is the half-space)",
            "damping_model": (
                "stiffness-proportional, E* = E(1 + i omega beta_s)" if self.damping == "stiffness"
                else "hysteretic, E* = E(1 + 2 i xi)"
            ),
        }
        if self.is_homogeneous:
            h = self.halfspace
            meta.update({"E_pa": f"{h.E_pa:g}", "rho_kgm3": f"{h.rho_kgm3:g}", "nu": f"{h.nu:g}"})
            meta[damp] = f"{h.beta_s if self.damping == 'stiffness' else h.xi:g}"
        return meta


def parse_profile(text: str) -> list[dict] | None:
    """The layers of a header's ``soil_profile`` (``h=2 E=5e+07 …; h=inf …``), top down [SI].

    None when the text is not such a profile. The last layer has ``h = inf`` (the half-space).

    Parameters
    ----------
    text : str
        The header's ``soil_profile``.

    Returns
    -------
    list of dict or None
        Per layer ``h`` [m], ``E`` [Pa], ``rho`` [kg/m³], ``nu`` [-] and ``beta_s`` [s].
    """
    layers = []
    body = str(text).split(" (", 1)[0]
    for part in body.split(";"):
        layer = {}
        for item in part.split():
            key, sep, value = item.partition("=")
            v = _finite(value) if key != "h" or value != "inf" else math.inf
            if not sep or v is None:
                return None
            layer[key] = v
        if not {"h", "E", "rho", "nu", "beta_s"} <= layer.keys():
            return None
        layers.append(layer)
    return layers or None


def _finite(value) -> float | None:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None

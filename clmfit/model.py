"""The CLM (Coupled Lumped Mass) foundation model: its parameters and dynamic stiffness.

A chain of foundation masses ``m_f``, each on a spring ``k_f`` and dashpot ``d_f`` to rigid
ground, and each coupled to its two neighbours by a spring ``k_c`` and a dashpot ``d_c``.
Time dependence is e^{iωt}.

For a chain mode with phase θ between neighbours the dynamic stiffness per foundation is

    P(θ, ω) = k_f + 2 k_c (1 − cos θ) − ω² m_f + iω [d_f + 2 d_c (1 − cos θ)],

so P(0) = P1 and P(π) = P2 of the paper's Eqs. (2)–(3).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from clmfit.checks import check_fields
from clmfit.errors import InputError
from clmfit.units import PARAMETER_NAMES, values_line

#: The chain's stability and passivity constraints, written once: name and coefficient row
#: over :data:`PARAMETER_NAMES`, each meaning row · (m_f, k_f, d_f, k_c, d_c) ≥ 0. The extremes
#: of P(θ) are at θ = 0 and θ = π, so these five make the chain stable (m_f, k_f, k_f + 4 k_c)
#: and passive (d_f, d_f + 4 d_c) for every θ. The fit imposes them, :meth:`CLMParameters.
#: check_stable` and the networks' check test them.
CONSTRAINTS = (
    ("m_f >= 0", (1, 0, 0, 0, 0)),
    ("k_f >= 0", (0, 1, 0, 0, 0)),
    ("d_f >= 0", (0, 0, 1, 0, 0)),
    ("k_f + 4 k_c >= 0", (0, 1, 0, 4, 0)),
    ("d_f + 4 d_c >= 0", (0, 0, 1, 0, 4)),
)


def constraint_violations(values) -> np.ndarray:
    """Which of :data:`CONSTRAINTS` each parameter set breaks.

    Parameters
    ----------
    values : array_like, shape (n, 5) or (5,)
        Parameter sets ordered as :data:`PARAMETER_NAMES` [SI].

    Returns
    -------
    numpy.ndarray of bool, shape (n, len(CONSTRAINTS))
    """
    v = np.atleast_2d(np.asarray(values, dtype=float))
    G = np.array([row for _, row in CONSTRAINTS], dtype=float)
    return v @ G.T < 0


@dataclass(frozen=True)
class CLMParameters:
    """The five frequency-independent parameters of the CLM foundation, in SI units.

    Parameters
    ----------
    m_f : float
        Foundation mass [kg].
    k_f : float
        Foundation stiffness to ground [N/m].
    d_f : float
        Foundation damping to ground [N s/m].
    k_c : float
        Coupling stiffness between neighbouring foundations [N/m].
    d_c : float
        Coupling damping between neighbouring foundations [N s/m]; may be negative.
    """

    m_f: float
    k_f: float
    d_f: float
    k_c: float = 0.0
    d_c: float = 0.0

    def __post_init__(self):
        # any sign: the fit and a user may look at an unstable set (check_stable tells)
        check_fields(self, type(self).__name__, signed=PARAMETER_NAMES)

    @classmethod
    def from_array(cls, values) -> CLMParameters:
        """Build from an array ordered as :data:`PARAMETER_NAMES`.

        Parameters
        ----------
        values : array_like, shape (5,)
            m_f [kg], k_f [N/m], d_f [N s/m], k_c [N/m], d_c [N s/m].

        Returns
        -------
        CLMParameters
            The parameters.
        """
        v = np.asarray(values, dtype=float).ravel()
        if v.size != 5:
            raise InputError(f"expected 5 values ({', '.join(PARAMETER_NAMES)}), got {v.size}")
        return cls(*(float(x) for x in v))

    @classmethod
    def from_dict(cls, d: dict, source: str = "parameters") -> CLMParameters:
        """Build from a mapping with the keys of :data:`PARAMETER_NAMES` (SI).

        Parameters
        ----------
        d : dict
            Values [SI] keyed by :data:`PARAMETER_NAMES`; m_f, k_f, d_f required, k_c, d_c default
            0.
        source : str
            What the messages call the mapping (a file name, default ``"parameters"``).

        Returns
        -------
        CLMParameters
            The parameters.
        """
        unknown = set(d) - set(PARAMETER_NAMES)
        if unknown:
            raise InputError(
                f"{source}: unknown parameter key(s) {sorted(unknown)}; "
                f"expected {', '.join(PARAMETER_NAMES)}"
            )
        missing = [k for k in ("m_f", "k_f", "d_f") if k not in d]
        if missing:
            raise InputError(f"{source}: missing parameter key(s) {missing}")
        values = {}
        for k in PARAMETER_NAMES:
            raw = d.get(k, 0.0)
            try:
                val = float(raw)
            except (TypeError, ValueError):
                raise InputError(f"{source}: parameter {k} must be a number, got {raw!r}") from None
            if not np.isfinite(val):
                raise InputError(f"{source}: parameter {k} must be finite, got {raw!r}")
            values[k] = val
        return cls(**values)

    def table(self, label: str = "", caption: str = ""):
        """The parameters as a one-row :class:`clmfit.tables.ParameterTable` (Table 1 units).

        Parameters
        ----------
        label : str
            The row's label (default none).
        caption : str
            The table's caption (default none).

        Returns
        -------
        clmfit.tables.ParameterTable
            One row, Table 1 units.
        """
        from clmfit.tables import parameter_table

        return parameter_table(self, label=label, caption=caption)

    def __str__(self) -> str:
        """The parameters in the units of the paper's Table 1, as an aligned table."""
        return "CLM parameters\n" + self.table().text(indent="  ")

    def _repr_html_(self) -> str:
        """The parameters as an HTML table in Table 1 units (for a notebook)."""
        return self.table(caption="CLM parameters (units of the paper's Table 1)").html()

    def one_line(self) -> str:
        """``m_f = 7.029 kg, k_f = 6.821 MN/m, …`` in the units of the paper's Table 1.

        Returns
        -------
        str
            The line.
        """
        return values_line(self.as_dict())

    def as_array(self) -> np.ndarray:
        """The parameters as an array ordered as :data:`PARAMETER_NAMES`.

        Returns
        -------
        numpy.ndarray, shape (5,)
            The values [SI], ordered as :data:`PARAMETER_NAMES`.
        """
        return np.array([getattr(self, k) for k in PARAMETER_NAMES])

    def as_dict(self) -> dict:
        """The parameters as a plain dict (SI).

        Returns
        -------
        dict of str to float
            The values [SI].
        """
        return asdict(self)

    def check_stable(self, source: str = "CLM parameters") -> None:
        """Raise :class:`InputError` unless the chain is stable and passive for every θ.

        The constraints are :data:`CONSTRAINTS`: stability needs m_f ≥ 0, k_f ≥ 0 and
        k_f + 4 k_c ≥ 0; passivity d_f ≥ 0 and d_f + 4 d_c ≥ 0.

        Parameters
        ----------
        source : str
            What the message calls the parameters (a file name, default ``"CLM parameters"``).
        """
        broken = constraint_violations(self.as_array())[0]
        failed = [name for (name, _), bad in zip(CONSTRAINTS, broken, strict=True) if bad]
        if failed:
            raise InputError(
                f"{source}: the foundation would be unstable or active: {', '.join(failed)} "
                "does not hold"
            )


def chain_stiffness(params: CLMParameters, omega, theta) -> np.ndarray:
    """Dynamic stiffness per foundation of a chain mode.

    Parameters
    ----------
    params : CLMParameters
        The chain.
    omega : array_like
        Circular frequency [rad/s].
    theta : array_like
        Phase between neighbouring foundations [rad]; broadcast against ``omega``.

    Returns
    -------
    numpy.ndarray
        P(θ, ω) [N/m], complex.
    """
    w = np.asarray(omega, dtype=float)
    c = 2.0 * (1.0 - np.cos(np.asarray(theta, dtype=float)))
    return (
        params.k_f + c * params.k_c - w**2 * params.m_f + 1j * w * (params.d_f + c * params.d_c)
    )


def p1(params: CLMParameters, omega) -> np.ndarray:
    """In-phase impedance P1(ω) = k_f − ω² m_f + iω d_f [N/m]; ω in [rad/s].

    Parameters
    ----------
    params : CLMParameters
        The CLM parameters [SI].
    omega : float or array_like
        Angular frequencies [rad/s].

    Returns
    -------
    numpy.ndarray of complex
        P1(ω) [N/m], shaped like ``omega``.
    """
    return chain_stiffness(params, omega, 0.0)


def p2(params: CLMParameters, omega) -> np.ndarray:
    """Alternating impedance P2(ω) = k_f + 4k_c − ω² m_f + iω(d_f + 4d_c) [N/m]; ω in [rad/s].

    Parameters
    ----------
    params : CLMParameters
        The CLM parameters [SI].
    omega : float or array_like
        Angular frequencies [rad/s].

    Returns
    -------
    numpy.ndarray of complex
        P2(ω) [N/m], shaped like ``omega``.
    """
    return chain_stiffness(params, omega, np.pi)


def infinite_chain_compliance(params: CLMParameters, omega, j) -> np.ndarray:
    """Displacement of foundation j of an infinite chain under a unit force on foundation 0.

    Closed form of X_j = (1/2π) ∫ e^{ijθ} / P(θ) dθ over θ ∈ (−π, π]: with
    P(θ) = a − b cos θ, X_j = r^{|j|} / sqrt(a² − b²), where r is the root of
    b r² − 2 a r + b = 0 inside the unit circle.

    Parameters
    ----------
    params : CLMParameters
        The chain; it must be stable (see :meth:`CLMParameters.check_stable`).
    omega : array_like, shape (nf,)
        Circular frequency [rad/s], positive.
    j : array_like of int, shape (nr,)
        Foundation indices.

    Returns
    -------
    numpy.ndarray, shape (nf, nr)
        X_j(ω) [m/N], complex.
    """
    w = np.asarray(omega, dtype=float)[:, None]
    jj = np.abs(np.asarray(j, dtype=int))[None, :]
    a = params.k_f + 2 * params.k_c - w**2 * params.m_f + 1j * w * (params.d_f + 2 * params.d_c)
    b = 2 * params.k_c + 2j * w * params.d_c
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.sqrt((a - b) * (a + b))
        # choose the branch of s that puts r = (a - s)/b inside the unit circle
        r = np.where(b != 0, (a - s) / b, 0.0)
        flip = np.abs(r) > 1
        s = np.where(flip, -s, s)
        r = np.where(b != 0, (a - s) / b, 0.0)
        s = np.where(b != 0, s, a)  # uncoupled chain: X_0 = 1/P
    return np.where(jj == 0, 1.0 / s, r**jj / s)

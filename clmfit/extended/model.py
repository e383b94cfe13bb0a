"""The extended CLM: a foundation chain coupled to K neighbours by frequency-dependent elements.

Every foundation j of the chain is tied to rigid ground by an impedance P_0(ω) and to the
foundations j ± k (k = 1…K) by impedances P_k(ω). For a chain mode with phase θ between
neighbours the dynamic stiffness per foundation is

    P(θ, ω) = P_0(ω) + Σ_{k=1..K} 2 (1 − cos kθ) P_k(ω),

with time dependence e^{iωt} and s = iω. Each P_k is a real rational function of s, a sum of
element terms on poles shared by every k (:class:`ExtendedCLM`):

    P_k(s) = k_k + d_k s [+ m_f s² for k = 0] + Σ_n c_{k,n} B_n(s),

- a real pole s = −p gives the Maxwell term B(s) = s/(s + p) (a spring in series with a
  dashpot, one massless internal dof);
- a stable complex pair s = −α ± iβ, ω_0² = α² + β², D = s² + 2αs + ω_0², gives two terms
  B'(s) = (s² + 2αs)/D and B''(s) = s²(ω_0² + 2αs)/(ω_0² D), each a mass on one internal dof
  (:mod:`clmfit.extended.realisation`).

Every B is dimensionless and vanishes at s = 0, so each amplitude is a stiffness [N/m] and the
static stiffness is P(θ, 0) = Σ_k g_k(θ) k_k.

With K = 1 and no poles this is exactly today's CLM (:func:`clmfit.model.chain_stiffness`):
P_0 = k_f + iωd_f − ω²m_f, P_1 = k_c + iωd_c (:meth:`ExtendedCLM.from_clm`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clmfit.errors import InputError
from clmfit.files.json_params import check_keys, json_number
from clmfit.model import CLMParameters


def term_names(poles) -> list[str]:
    """Names of the coefficients of one P_k after k_k, d_k, in the order of :func:`pole_basis`.

    Parameters
    ----------
    poles : array_like of complex
        The poles a [rad/s].

    Returns
    -------
    list of str
        ``maxwell[n]`` for a real pole, ``pair[n]'`` and ``pair[n]''`` for a pair.
    """
    names = []
    for n, a in enumerate(np.asarray(poles, dtype=complex)):
        names += [f"maxwell[{n}]"] if a.imag == 0 else [f"pair[{n}]'", f"pair[{n}]''"]
    return names


def pole_basis(s, poles) -> np.ndarray:
    """The element terms B_n(s) of :mod:`this module <clmfit.extended.model>` on fixed poles.

    Parameters
    ----------
    s : array_like of complex, shape (nf,)
        Laplace variable s = iω [rad/s].
    poles : array_like of complex, shape (npole,)
        Stable poles [rad/s]: real ones (−p, p > 0) and one of each complex pair (Im > 0).

    Returns
    -------
    numpy.ndarray, shape (nf, nterm), complex
        One column per real pole, two per complex pair, dimensionless.
    """
    s = np.asarray(s, dtype=complex)
    cols = []
    for a in np.asarray(poles, dtype=complex):
        if a.imag == 0:
            p = -a.real
            cols.append(s / (s + p))
        else:
            alpha, w02 = -a.real, abs(a) ** 2
            D = s**2 + 2 * alpha * s + w02
            cols += [(s**2 + 2 * alpha * s) / D, s**2 * (w02 + 2 * alpha * s) / (w02 * D)]
    return np.stack(cols, axis=1) if cols else np.zeros((s.size, 0), dtype=complex)


def term_basis(s, poles, mass: bool) -> np.ndarray:
    """Columns 1, s, [s² when ``mass``], B_n(s) of one P_k, shape (nf, nterm), complex.

    Parameters
    ----------
    s : array_like of complex
        Laplace variable s = iω [rad/s].
    poles : array_like of complex
        The poles a [rad/s].
    mass : bool
        Include the column s².

    Returns
    -------
    numpy.ndarray of complex, shape (nf, nterm)
        The columns.
    """
    s = np.asarray(s, dtype=complex)
    head = [np.ones_like(s), s] + ([s**2] if mass else [])
    return np.column_stack([*head, pole_basis(s, poles)])


def theta_factors(theta, K: int) -> np.ndarray:
    """g_0 = 1 and g_k = 2 (1 − cos kθ), k = 1…K, shape (nt, K+1); θ in [rad].

    Parameters
    ----------
    theta : array_like, shape (nt,)
        Phases [rad].
    K : int
        Neighbours coupled.

    Returns
    -------
    numpy.ndarray, shape (nt, K+1)
        g_k(θ) [-].
    """
    t = np.asarray(theta, dtype=float)
    return np.column_stack([np.ones_like(t)] + [2 * (1 - np.cos(k * t)) for k in range(1, K + 1)])


#: Accepted pole magnitudes |a| [rad/s]: a chain fitted on 0.001 Hz to 100 kHz (the soil
#: solver's band) has its poles within a factor 1000 of it; beyond, |a|² under- or overflows
#: in the element terms (a pole of 1e-300 rad/s divided by zero).
POLE_LIMITS_RAD_S = (1e-6, 1e9)


def check_poles(poles) -> np.ndarray:
    """The poles as a complex array, refused unless stable (Re < 0) with Im ≥ 0 and
    |a| within :data:`POLE_LIMITS_RAD_S`.

    Parameters
    ----------
    poles : array_like of complex
        The poles a [rad/s].

    Returns
    -------
    numpy.ndarray of complex
        The poles, flattened.
    """
    a = np.asarray(poles, dtype=complex).ravel()
    if np.any(~np.isfinite(a)) or np.any(a.real >= 0) or np.any(a.imag < 0):
        raise InputError("extended CLM poles: expected finite poles with Re < 0 (stable) and "
                         "Im >= 0 (one of each complex pair) [rad/s]")
    check_pole_range(a, "extended CLM poles")
    return a


def check_pole_range(poles, source: str) -> None:
    """Raise :class:`InputError`, naming ``source`` and the pole, unless every |a| lies in
    :data:`POLE_LIMITS_RAD_S` [rad/s].

    Parameters
    ----------
    poles : array_like of complex
        The poles a [rad/s].
    source : str
        The chain's file or name, for the message.
    """
    lo, hi = POLE_LIMITS_RAD_S
    a = np.asarray(poles, dtype=complex).ravel()
    size = np.abs(a)
    bad = np.flatnonzero((size < lo) | (size > hi))
    if bad.size:
        n = int(bad[0])
        raise InputError(f"{source}: poles[{n}] = {complex(a[n]):.4g} rad/s, |a| = "
                         f"{size[n]:.4g} rad/s; expected |a| from {lo:g} to {hi:g} rad/s (a "
                         "chain fitted on 0.001 Hz to 100 kHz has its poles there; check the "
                         "units, rad/s)")


#: The keys of an extended CLM's ``parameters`` object (:meth:`ExtendedCLM.as_dict`).
PARAMETER_KEYS = ("m_f", "poles", "terms")


def _entries(obj: dict, keys, where: str) -> list[float]:
    """The numbers of ``obj`` under ``keys``, each required, no other key, JSON numbers only."""
    check_keys(obj, keys, where)
    missing = [k for k in keys if k not in obj]
    if missing:
        raise InputError(f"{where}: missing key(s) {', '.join(missing)}")
    return [json_number(obj[k], f"{where}.{k}") for k in keys]


@dataclass(frozen=True)
class ExtendedCLM:
    """An extended CLM chain: foundation mass, K coupling orders, element terms on shared poles.

    Attributes
    ----------
    m_f : float
        Foundation mass [kg].
    poles : numpy.ndarray of complex, shape (npole,)
        Stable poles shared by every P_k [rad/s] (:func:`pole_basis`).
    coefficients : numpy.ndarray of float, shape (K+1, 2 + nterm)
        Row k: k_k [N/m], d_k [N s/m], then the amplitude [N/m] of each element term
        (:func:`term_names`). Row 0 ties each foundation to ground, row k ≥ 1 to j ± k.
    """

    m_f: float
    poles: np.ndarray
    coefficients: np.ndarray

    def __post_init__(self):
        a = check_poles(self.poles)
        c = np.atleast_2d(np.asarray(self.coefficients, dtype=float))
        nterm = pole_basis(np.ones(1), a).shape[1]
        if c.shape[1] != 2 + nterm or c.shape[0] < 1:
            raise InputError(f"extended CLM coefficients: shape {c.shape}, expected "
                             f"(K+1, {2 + nterm}) for {a.size} poles")
        if not (np.all(np.isfinite(c)) and np.isfinite(self.m_f)):
            raise InputError("extended CLM coefficients: expected finite numbers")
        for name, val in (("poles", a), ("coefficients", c)):
            val.setflags(write=False)
            object.__setattr__(self, name, val)
        object.__setattr__(self, "m_f", float(self.m_f))

    @property
    def K(self) -> int:
        """Number of coupling orders (neighbours on each side)."""
        return self.coefficients.shape[0] - 1

    @property
    def order(self) -> int:
        """Number of poles, a complex pair counting two."""
        return int(sum(1 if a.imag == 0 else 2 for a in self.poles))

    @classmethod
    def from_clm(cls, params: CLMParameters) -> ExtendedCLM:
        """Today's five-parameter CLM as an extended chain with K = 1 and no poles.

        Parameters
        ----------
        params : CLMParameters
            The five parameters [SI].

        Returns
        -------
        ExtendedCLM
            The chain with P_0 = k_f + iω d_f − ω² m_f and P_1 = k_c + iω d_c.
        """
        return cls(params.m_f, np.zeros(0, dtype=complex),
                   np.array([[params.k_f, params.d_f], [params.k_c, params.d_c]]))

    def terms(self, omega) -> np.ndarray:
        """P_k(ω) [N/m] for k = 0…K, shape (nf, K+1), complex; ω in [rad/s].

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s] (flattened).

        Returns
        -------
        numpy.ndarray of complex, shape (nf, K+1)
            P_k(ω) [N/m].
        """
        s = 1j * np.asarray(omega, dtype=float).ravel()
        B = term_basis(s, self.poles, mass=False)
        out = B @ self.coefficients.T
        out[:, 0] += self.m_f * s**2
        return out

    def stiffness(self, omega, theta) -> np.ndarray:
        """P(θ, ω) [N/m], shape (nf, nt), complex; ω in [rad/s], θ in [rad].

        Parameters
        ----------
        omega : array_like, shape (nf,)
            Angular frequencies [rad/s].
        theta : array_like, shape (nt,)
            Phases [rad].

        Returns
        -------
        numpy.ndarray of complex, shape (nf, nt)
            P(θ, ω) [N/m].
        """
        return self.terms(omega) @ theta_factors(theta, self.K).T

    def stiffness_at(self, omega, theta) -> np.ndarray:
        """P(θ_i, ω_i) [N/m] at points of equal-length arrays ω [rad/s], θ [rad], complex.

        Parameters
        ----------
        omega : array_like, shape (m,)
            Angular frequency of each point [rad/s].
        theta : array_like, shape (m,)
            Phase of each point [rad].

        Returns
        -------
        numpy.ndarray of complex, shape (m,)
            P(θ_i, ω_i) [N/m].
        """
        return np.sum(self.terms(omega) * theta_factors(np.ravel(theta), self.K), axis=1)

    def as_dict(self) -> dict:
        """Coefficients in SI, keyed by name, and the poles as {re, im} [rad/s].

        Returns
        -------
        dict
            ``m_f``, ``poles`` and ``terms``.
        """
        names = ["k", "d", *term_names(self.poles)]
        return {
            "m_f": self.m_f,
            "poles": [{"re": float(a.real), "im": float(a.imag)} for a in self.poles],
            "terms": [dict(zip(names, map(float, row), strict=True))
                      for row in self.coefficients],
        }

    @classmethod
    def from_dict(cls, d: dict, source: str = "extended CLM") -> ExtendedCLM:
        """Inverse of :meth:`as_dict`, read as strictly as a train file: unknown or missing
        keys, and values that are not JSON numbers (``"1e6"``, ``true``), are an
        :class:`InputError` naming the key.

        Parameters
        ----------
        d : dict
            ``m_f``, ``poles`` and ``terms`` as :meth:`as_dict` writes them.
        source : str
            What the messages call the mapping (default ``"extended CLM"``).

        Returns
        -------
        ExtendedCLM
            The chain.
        """
        shape = "expected m_f, poles [{re, im}], terms [{k, d, ...}]"
        if not isinstance(d, dict):
            raise InputError(f"{source}: expected an object; {shape}")
        check_keys(d, PARAMETER_KEYS, source)
        missing = [k for k in PARAMETER_KEYS if k not in d]
        if missing:
            raise InputError(f"{source}: missing key(s) {', '.join(missing)}; {shape}")
        for key in ("poles", "terms"):
            if not (isinstance(d[key], list) and all(isinstance(x, dict) for x in d[key])):
                raise InputError(f"{source}: {key}: expected a list of objects; {shape}")
        try:
            poles = np.array([complex(*_entries(p, ("re", "im"), f"{source}: poles[{i}]"))
                              for i, p in enumerate(d["poles"])], dtype=complex)
            names = ["k", "d", *term_names(check_poles(poles))]
            rows = [_entries(t, names, f"{source}: terms[{i}]") for i, t in enumerate(d["terms"])]
            return cls(json_number(d["m_f"], f"{source}: m_f", "a mass [kg]"), poles,
                       np.array(rows, dtype=float).reshape(len(rows), len(names)))
        except InputError as exc:
            text = str(exc)
            raise InputError(text if text.startswith(source) else f"{source}: {text}") from None

    def __repr__(self) -> str:
        return (f"<ExtendedCLM K={self.K}, order {self.order}, m_f={self.m_f:.4g} kg, "
                f"{self.coefficients.size} coefficients>")

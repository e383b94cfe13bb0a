"""Whole vehicles: car bodies and bogie frames that bounce and pitch, on wheelsets.

A train is car bodies (mass m_c, pitch inertia J_c) resting through the secondary suspension
(k_2, d_2) on bogie frames (m_b, J_b), which rest through the primary suspension (k_1, d_1,
one per wheelset) on the wheelsets (unsprung mass m_w), which touch the rail. Motion is
vertical, with pitch: a body's or a frame's displacement at a point s [m] behind the train's
front is z + (s − s_0) θ, s_0 its centre of mass (positive down, θ positive rear down).

- A car body rests on two bogies, at their centres (the pivots); its centre of mass lies
  between them (given, or midway).
- An articulated train's Jacobs bogie carries the ends of two bodies: its secondary
  suspension is shared, each body end on half of k_2 and d_2. The joint between the two
  bodies adds no stiffness of its own (a simplification: the real ring couples them).
- The bodies that share bogies form one *group*: the dofs of a group couple (they are
  stepped as one block), groups do not (they meet only through the track).

One-rail model: one rail carries half of each vehicle, so every mass, inertia, stiffness and
damping here is halved (:data:`~clmfit.run.vehicle.RAIL_SHARE`): the eigenfrequencies are those
of the whole vehicle and each wheel load is half its axle's load.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from clmfit.errors import InputError
from clmfit.run.vehicle import GRAVITY, RAIL_SHARE


@dataclass(frozen=True)
class Bogie:
    """A bogie frame on its wheelsets (both rails, SI).

    Parameters
    ----------
    x_m : float
        Position of its centre behind the train's front [m].
    m_b : float
        Frame mass [kg].
    j_b : float
        Frame pitch inertia [kg m^2].
    axles_m : tuple of float
        Wheelset positions relative to the centre [m] (e.g. (−1.5, 1.5)).
    m_w : float
        Mass of one wheelset [kg].
    k_1, d_1 : float
        Primary suspension of one wheelset, stiffness [N/m] and damping [N s/m].
    k_2, d_2 : float
        Secondary suspension of the bogie (shared by the body ends it carries) [N/m], [N s/m].
    """

    x_m: float
    m_b: float
    j_b: float
    axles_m: tuple
    m_w: float
    k_1: float
    d_1: float
    k_2: float
    d_2: float


@dataclass(frozen=True)
class CarBody:
    """A car body on two bogies (both rails, SI).

    Parameters
    ----------
    name : str
        The vehicle's name.
    m_c : float
        Body mass [kg].
    j_c : float
        Body pitch inertia about its centre of mass [kg m^2].
    x_m : float
        Position of its centre of mass behind the train's front [m].
    bogies : tuple of int
        Indices (into the train's bogies) of the two bogies it rests on.
    """

    name: str
    m_c: float
    j_c: float
    x_m: float
    bogies: tuple


def damped_eigen(m, c, k) -> tuple[np.ndarray, np.ndarray]:
    """The eigenvalues and mode shapes of m x'' + c x' + k x = 0 (first-order form).

    Parameters
    ----------
    m, c, k : numpy.ndarray, shape (n, n)
        Mass [kg], damping [N s/m] and stiffness [N/m] (or their rotational counterparts).

    Returns
    -------
    lam : numpy.ndarray, shape (2 n,)
        Eigenvalues λ [1/s]: a mode of natural frequency |λ| [rad/s] and damping ratio
        −Re λ / |λ| (a complex pair each, two real ones when it is overdamped).
    shapes : numpy.ndarray, shape (n, 2 n)
        The displacement part of each eigenvector [m].
    """
    n = m.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    lam, vec = np.linalg.eig(a)
    return lam, vec[:n]


def _couple(mat, value, pairs):
    """mat += value b bᵀ for the relative displacement b = Σ coefficient · dof."""
    b = np.zeros(mat.shape[0])
    for dof, coef in pairs:
        b[dof] += coef
    mat += value * np.outer(b, b)


def _dominant(shape, mass, names):
    """The name whose dofs carry most of a mode's kinetic energy |x|² m."""
    share = {}
    for e, name in zip(np.abs(shape) ** 2 * np.diag(mass), names, strict=True):
        share[name] = share.get(name, 0.0) + e
    return max(share, key=share.get)


@dataclass(frozen=True, repr=False)
class VehicleModel:
    """The car bodies, bogies and wheelsets of a train, as matrices for the time stepping.

    Parameters
    ----------
    bodies : tuple of CarBody
        In train order.
    bogies : tuple of Bogie
        In train order (a Jacobs bogie once).

    Attributes
    ----------
    axle_x_m : numpy.ndarray
        Every wheelset's position behind the train's front [m], in train order.
    """

    bodies: tuple
    bogies: tuple

    def __post_init__(self):
        for k, g in enumerate(self.bogies):
            if len(g.axles_m) < 2 or len(set(g.axles_m)) != len(g.axles_m):
                raise InputError(f"bogies[{k}]: wheelsets at {list(g.axles_m)} m; expected at "
                                 "least two at distinct positions (a frame on one wheelset "
                                 "would pitch freely)", field="bogies")
        for k, b in enumerate(self.bodies):
            if (len(b.bogies) != 2 or b.bogies[0] == b.bogies[1]
                    or not all(0 <= i < len(self.bogies) for i in b.bogies)):
                raise InputError(f"bodies[{k}] ({b.name}): rests on bogies {b.bogies}; expected "
                                 f"two different bogies, 0 to {len(self.bogies) - 1}",
                                 field="bodies")
        idle = set(range(len(self.bogies))) - {i for b in self.bodies for i in b.bogies}
        if idle:
            raise InputError(f"bogies {sorted(idle)} carry no body; expected every bogie to "
                             "carry one or two of the bodies", field="bogies")

    # ---- layout ------------------------------------------------------------------------
    @property
    def axle_x_m(self) -> np.ndarray:
        """Every wheelset's position behind the train's front [m] (train order)."""
        return np.array([g.x_m + a for g in self.bogies for a in g.axles_m])

    @property
    def n_axles(self) -> int:
        """Number of wheelsets."""
        return sum(len(g.axles_m) for g in self.bogies)

    @property
    def articulated(self) -> bool:
        """Whether some bogie carries two bodies (a Jacobs bogie)."""
        return any(n > 1 for n in self._bodies_on())

    def _bodies_on(self) -> list[int]:
        count = [0] * len(self.bogies)
        for b in self.bodies:
            for i in b.bogies:
                count[i] += 1
        return count

    def groups(self) -> list[tuple[list[int], list[int]]]:
        """The sets of bodies that share bogies: (bodies, bogies) of each, in train order."""
        parent = list(range(len(self.bodies)))

        def root(i):
            while parent[i] != i:
                i = parent[i]
            return i

        owner = {}
        for k, b in enumerate(self.bodies):
            for i in b.bogies:
                if i in owner:
                    parent[root(k)] = root(owner[i])
                else:
                    owner[i] = k
        out = {}
        for k in range(len(self.bodies)):
            out.setdefault(root(k), ([], set()))
            out[root(k)][0].append(k)
            out[root(k)][1].update(self.bodies[k].bogies)
        return [(bodies, sorted(bogies)) for bodies, bogies in out.values()]

    def layout(self) -> tuple:
        """The vehicle dofs: (group sizes, body dofs, bogie dofs, wheel dofs).

        Returns
        -------
        sizes : list of int
            Dofs of each group, in order (the dofs of a group are contiguous: bodies (z, θ),
            bogies (z, θ), wheelsets (z)).
        body, bogie : dict
            Index → its z dof (θ is the next one).
        wheel : numpy.ndarray of int
            The z dof of every wheelset, in train order (:attr:`axle_x_m`).
        """
        sizes, body, bogie, wheel_of = [], {}, {}, {}
        start = 0
        axle_index, k = {}, 0
        for i, g in enumerate(self.bogies):
            for j in range(len(g.axles_m)):
                axle_index[i, j] = k
                k += 1
        for bodies, bogies in self.groups():
            d = start
            for b in bodies:
                body[b] = d
                d += 2
            for i in bogies:
                bogie[i] = d
                d += 2
            for i in bogies:
                for j in range(len(self.bogies[i].axles_m)):
                    wheel_of[axle_index[i, j]] = d
                    d += 1
            sizes.append(d - start)
            start = d
        return sizes, body, bogie, np.array([wheel_of[a] for a in range(k)], dtype=np.int64)

    # ---- matrices ----------------------------------------------------------------------
    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mass, damping and stiffness of the one-rail vehicles (half of each vehicle).

        Returns
        -------
        (M, C, K) : three (n, n) arrays
            Dofs as :meth:`layout` numbers them [m, rad]; units kg (kg m^2), N s/m, N/m
            (N m/rad). The wheelsets have no support here: the contact force adds it.
        """
        sizes, body, bogie, wheel = self.layout()
        n = sum(sizes)
        m, c, k = (np.zeros((n, n)) for _ in range(3))
        shared = self._bodies_on()
        for i, b in enumerate(self.bodies):
            z = body[i]
            m[z, z], m[z + 1, z + 1] = b.m_c, b.j_c
            for g_i in b.bogies:
                g = self.bogies[g_i]
                pairs = [(z, 1.0), (z + 1, g.x_m - b.x_m), (bogie[g_i], -1.0)]
                _couple(k, g.k_2 / shared[g_i], pairs)
                _couple(c, g.d_2 / shared[g_i], pairs)
        a = 0
        for i, g in enumerate(self.bogies):
            z = bogie[i]
            m[z, z], m[z + 1, z + 1] = g.m_b, g.j_b
            for x in g.axles_m:
                w = wheel[a]
                m[w, w] = g.m_w
                pairs = [(z, 1.0), (z + 1, x), (w, -1.0)]
                _couple(k, g.k_1, pairs)
                _couple(c, g.d_1, pairs)
                a += 1
        return tuple(RAIL_SHARE * v for v in (m, c, k))

    def gravity(self) -> np.ndarray:
        """The one-rail weights on the dofs, g × (mass at each z dof) [N] (no moment: every
        centre of mass is its body's reference point).

        Returns
        -------
        numpy.ndarray
            The load vector [N].
        """
        m = self.matrices()[0]
        _, body, bogie, wheel = self.layout()
        f = np.zeros(len(m))
        for z in (*body.values(), *bogie.values(), *wheel):
            f[z] = GRAVITY * m[z, z]
        return f

    def _free(self) -> tuple[np.ndarray, np.ndarray]:
        wheel = self.layout()[3]
        free = np.setdiff1d(np.arange(sum(self.layout()[0])), wheel)
        return free, wheel

    def static_wheel_loads(self) -> np.ndarray:
        """The static load of every wheel on its rail [N], train order: the reactions of the
        one-rail vehicle on rigid supports at its wheels (statically determinate: each body
        on two bogies, each frame on its wheelsets).

        Returns
        -------
        numpy.ndarray
            One load per wheelset, half its axle load [N].
        """
        _, _, k = self.matrices()
        f = self.gravity()
        free, wheel = self._free()
        u = np.zeros(len(f))
        u[free] = np.linalg.solve(k[np.ix_(free, free)], f[free])
        return f[wheel] - k[wheel] @ u

    def static_state(self, z_wheels) -> np.ndarray:
        """The vehicle at rest under gravity on its wheels at ``z_wheels`` [m] (positive down).

        Parameters
        ----------
        z_wheels : array_like
            Displacement of every wheelset, train order [m].

        Returns
        -------
        numpy.ndarray
            Every vehicle dof [m, rad].
        """
        _, _, k = self.matrices()
        f = self.gravity()
        free, wheel = self._free()
        u = np.zeros(len(f))
        u[wheel] = z_wheels
        rhs = f[free] - k[np.ix_(free, wheel)] @ u[wheel]
        u[free] = np.linalg.solve(k[np.ix_(free, free)], rhs)
        return u

    @property
    def weight_n(self) -> float:
        """The train's weight, g × every mass, both rails [N]."""
        masses = (sum(b.m_c for b in self.bodies)
                  + sum(g.m_b + g.m_w * len(g.axles_m) for g in self.bogies))
        return GRAVITY * masses

    def eigenfrequencies(self) -> list[tuple[str, float]]:
        """The vehicles' own modes on rigid wheels (wheelsets held), lowest first, each named
        by the motion that carries most of its kinetic energy.

        Returns
        -------
        list of (str, float)
            (``"body bounce"``, ``"body pitch"``, ``"bogie bounce"`` or ``"bogie pitch"``,
            frequency [Hz]).
        """
        m, _, k = self.matrices()
        free, _ = self._free()
        kinds = self._dof_kinds()
        mf, kf = m[np.ix_(free, free)], k[np.ix_(free, free)]
        w2, vecs = scipy.linalg.eigh(kf, mf)
        names = [kinds[d][0] for d in free]
        return [(_dominant(vecs[:, j], mf, names), float(np.sqrt(max(w2[j], 0.0)) / (2 * np.pi)))
                for j in range(len(w2))]

    def _dof_kinds(self) -> dict:
        """Each body and bogie dof → (kind of motion, the vehicles it belongs to)."""
        _, body, bogie, _ = self.layout()
        on = {}
        for i, b in enumerate(self.bodies):
            for g in b.bogies:
                on.setdefault(g, []).append(i)
        kinds = {}
        for i, z in body.items():
            who = f"vehicle {i + 1} ({self.bodies[i].name})"
            kinds[z], kinds[z + 1] = ("body bounce", who), ("body pitch", who)
        for g, z in bogie.items():
            who = (f"the bogie of vehicle {on[g][0] + 1} ({self.bodies[on[g][0]].name})"
                   if len(on[g]) == 1 else "the Jacobs bogie of vehicles "
                   + " and ".join(f"{i + 1} ({self.bodies[i].name})" for i in on[g]))
            kinds[z], kinds[z + 1] = ("bogie bounce", who), ("bogie pitch", who)
        return kinds

    def damped_modes(self) -> list[tuple[str, str, float, float]]:
        """The vehicles' own modes on rigid wheels with their damping, lowest first.

        From the eigenvalues λ of the damped bodies and bogies (wheelsets held, as
        :meth:`eigenfrequencies`): natural frequency |λ| / 2π and damping ratio ζ = −Re λ / |λ|.
        Overdamped modes (ζ ≥ 1, real eigenvalues) are left out.

        Returns
        -------
        list of (str, str, float, float)
            (kind as :meth:`eigenfrequencies` names it, the vehicle or bogie whose motion
            carries most of its kinetic energy, natural frequency [Hz], damping ratio ζ [-]).
        """
        m, c, k = self.matrices()
        free, _ = self._free()
        kinds = self._dof_kinds()
        lam, shapes = damped_eigen(*(v[np.ix_(free, free)] for v in (m, c, k)))
        names = [kinds[d] for d in free]
        out = []
        for j in np.flatnonzero(lam.imag > 1e-9 * np.abs(lam)):
            kind, who = _dominant(shapes[:, j], m[np.ix_(free, free)], names)
            rate = abs(lam[j])
            out.append((kind, who, float(rate / (2 * np.pi)), float(max(-lam[j].real, 0.0) / rate)))
        return sorted(out, key=lambda mode: mode[2])

    def mode_ranges(self) -> dict:
        """The lowest and highest eigenfrequency of each kind of mode [Hz].

        Returns
        -------
        dict
            Kind (``"body bounce"``, ...) → (lowest, highest) [Hz].
        """
        out = {}
        for kind, hz in self.eigenfrequencies():
            lo, hi = out.get(kind, (hz, hz))
            out[kind] = (min(lo, hz), max(hi, hz))
        return out

    def as_dict(self) -> dict:
        """What a run's summary says of the vehicles (counts, articulation, mode ranges).

        Returns
        -------
        dict
            The description (SI, Hz).
        """
        return {"kind": "whole vehicles", "bodies": len(self.bodies),
                "bogies": len(self.bogies), "wheelsets": self.n_axles,
                "articulated": self.articulated,
                "eigenfrequencies_hz": {k: list(v) for k, v in self.mode_ranges().items()},
                "description": "car bodies and bogie frames in bounce and pitch, primary and "
                               "secondary suspensions; one rail carries half of each vehicle"}

    def to_dataframe(self):
        """The vehicles' own modes as a table: one row per mode, ``kind`` and ``frequency_hz``.

        Returns
        -------
        pandas.DataFrame
            The modes, lowest first [Hz].
        """
        import pandas as pd

        modes = self.eigenfrequencies()
        return pd.DataFrame({"kind": [k for k, _ in modes],
                             "frequency_hz": [f for _, f in modes]})

    def _repr_html_(self) -> str:
        from html import escape

        rows = "".join(f"<tr><td>{escape(k)}</td><td>{lo:.3g}</td><td>{hi:.3g}</td></tr>"
                       for k, (lo, hi) in self.mode_ranges().items())
        caption = escape(str(self).splitlines()[0])
        return (f"<table><caption>{caption}</caption><tr><th>mode</th><th>lowest [Hz]</th>"
                f"<th>highest [Hz]</th></tr>{rows}</table>")

    def __str__(self) -> str:
        art = ", articulated (Jacobs bogies)" if self.articulated else ""
        def count(n, one, many):
            return f"{n} {one if n == 1 else many}"

        lines = [f"whole vehicles: {count(len(self.bodies), 'car body', 'car bodies')}, "
                 f"{count(len(self.bogies), 'bogie', 'bogies')}, "
                 f"{count(self.n_axles, 'wheelset', 'wheelsets')}{art}; bounce and pitch of "
                 "bodies and bogie frames, primary and secondary suspensions; one rail carries "
                 "half of each vehicle"]
        ranges = self.mode_ranges()
        for kind in ("body bounce", "body pitch", "bogie bounce", "bogie pitch"):
            if kind in ranges:
                lo, hi = ranges[kind]
                lines.append(f"  {kind}: {lo:.3g} Hz" if round(lo, 2) == round(hi, 2)
                             else f"  {kind}: {lo:.3g} to {hi:.3g} Hz")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return (f"VehicleModel({len(self.bodies)} bodies, {len(self.bogies)} bogies, "
                f"{self.n_axles} wheelsets)")

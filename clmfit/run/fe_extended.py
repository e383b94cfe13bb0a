"""The extended CLM under the finite track, in one of two equivalent forms.

Each sleeper j of a ``clm-extended`` track (:func:`clmfit.run.fe.assemble_track`) carries its
foundation dof and, right after it, the internal dofs of its cell, in the order of
:func:`internal_names`. The numbering runs along the track, so the matrices stay banded
(bandwidth about K sleepers' dofs). Both forms give the chain's P(θ, ω) exactly, and the same
time steps of the Newmark scheme (its trapezoidal rule maps every realisation of one rational
function to one discrete transfer function); ``tests/test_extended_time.py`` checks both.

**States (the default).** One internal dof per pole and sleeper. Every element term acts on
each foundation's own motion u_j through the pole's filter, and the chain couples the filtered
motions: the force on the foundations is Σ_n T_n B_n(s) u, with T_n = Σ_k c_{k,n} L_k the
banded Toeplitz matrix of the term's amplitudes (L_0 = I, L_k the Laplacian of the pairs
(j, j + k) on the track: free ends, like today's CLM chain). A real pole −p has the state q,
q̇ + p q = p u_j, and B u = u − q; a pair −α ± iβ (ω₀² = α² + β²) has the state z,
z̈ + 2αż + ω₀²z = ω₀²u_j, with B′u = u − z and
B″u = (1 − 4α²/ω₀²)(u − z) + (2α/ω₀²) u̇ − (2α/ω₀²)(2 − 4α²/ω₀²) ż. Each state's row, its
filter equation times k_0 (a force balance [N]), is driven by u but does not act back on it
through itself: the matrices are not symmetric. Eliminated from the Newmark matrix, the states
leave a symmetric matrix on the track's own dofs (each adds a multiple of T_n), which is what
the compiled stepping factorises (:func:`clmfit.run.condense.condense`).

**Network.** The element network of :func:`clmfit.extended.realisation.elements` (springs into
K, dashpots into C, masses and inerters into M; every element adds its value times [1 −1; −1 1]
on the two dofs it joins, the ground dropping out), joining foundation j, its internal dofs,
the ground and foundation j + k: one internal dof per pole, term and k, symmetric matrices and
a mechanical energy ½u̇ᵀMu̇ + ½uᵀKu, which the energy test in time uses. At the track's ends a
cell whose neighbour j + k falls off the track loses every element of the terms P_k of that
neighbour (all the elements whose ``term`` is ``P_k.…``), and the internal dofs of those terms,
left joined to nothing, are held at zero (a unit stiffness k_b on the diagonal, no coupling),
so that every sleeper keeps the same number of dofs.
"""

from __future__ import annotations

import numpy as np

from clmfit.extended.model import ExtendedCLM
from clmfit.extended.realisation import elements

#: Which matrix each kind of element goes into.
MATRIX_OF = {"spring": "K", "dashpot": "C", "mass": "M", "inerter": "M"}
#: The forms of the extended chain under the track (see the module docstring).
REALISATIONS = ("states", "network")


def internal_names(model: ExtendedCLM, realisation: str = "states") -> list[str]:
    """Names of the internal dofs of one cell, in their order after the foundation dof.

    Parameters
    ----------
    model : ExtendedCLM
        The chain.
    realisation : {"states", "network"}
        How the chain is realised as dofs (default ``"states"``).

    Returns
    -------
    list of str
        One name per internal dof.
    """
    if realisation == "states":
        return [f"{'q' if a.imag == 0 else 'z'}{n} of foundation j (pole {a:.6g} rad/s)"
                for n, a in enumerate(model.poles)]
    return sorted({d for e in elements(model) for d in e["joins"] if d.startswith("q")})


def laplacian(k: int, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """L_k of a chain of ``n`` foundations as coo triplets (rows, cols, values) in foundation
    numbers: the identity for k = 0, else [1 −1; −1 1] on every pair (j, j + k) of the chain.

    Parameters
    ----------
    k : int
        The coupling order (0: the identity).
    n : int
        Foundations of the chain.

    Returns
    -------
    rows, cols, values : numpy.ndarray
        The coo triplets.
    """
    if k == 0:
        j = np.arange(n)
        return j, j, np.ones(n)
    a = np.arange(n - k)
    b = a + k
    return (np.concatenate([a, b, a, b]), np.concatenate([a, b, b, a]),
            np.concatenate([np.ones(2 * a.size), -np.ones(2 * a.size)]))


def state_links(model: ExtendedCLM, found: np.ndarray, internal: np.ndarray) -> dict:
    """Triplets of the states form (module docstring) of the chain under ``n`` sleepers.

    Parameters
    ----------
    model : ExtendedCLM
    found : numpy.ndarray of int, shape (n,)
        Foundation dof of each sleeper.
    internal : numpy.ndarray of int, shape (n, npole)
        The state dof of each pole at each sleeper.

    Returns
    -------
    dict
        ``"K"``, ``"C"``, ``"M"`` → (rows, cols, values) of the coo entries.
    """
    n = len(found)
    lap = [laplacian(k, n) for k in range(model.K + 1)]
    out = {key: ([], [], []) for key in ("K", "C", "M")}

    def add(key, rows, cols, vals):
        out[key][0].append(rows), out[key][1].append(cols), out[key][2].append(vals)

    def chain(key, amplitudes, cols, sign=1.0):
        """sign · Σ_k a_k L_k from the foundations' rows into the dofs ``cols``."""
        for (r, c, v), a in zip(lap, amplitudes, strict=True):
            if a != 0.0:
                add(key, found[r], cols[c], sign * a * v)

    c = model.coefficients
    chain("K", c[:, 0], found)
    chain("C", c[:, 1], found)
    add("M", found, found, np.full(n, model.m_f))
    scale = abs(float(c[0, 0])) or 1.0  # the state rows as force balances [N]
    col = 2
    for n_pole, a in enumerate(model.poles):
        q = internal[:, n_pole]
        if a.imag == 0:
            p = -a.real
            chain("K", c[:, col], found)
            chain("K", c[:, col], q, -1.0)
            add("C", q, q, np.full(n, scale))
            add("K", q, q, np.full(n, scale * p))
            add("K", q, found, np.full(n, -scale * p))
            col += 1
            continue
        alpha, w02 = -a.real, abs(a) ** 2
        c1, c2 = c[:, col], c[:, col + 1]
        shift = 1.0 - 4.0 * alpha**2 / w02
        rate = 2.0 * alpha / w02
        stiff = c1 + shift * c2
        chain("K", stiff, found)
        chain("K", stiff, q, -1.0)
        chain("C", rate * c2, found)
        chain("C", rate * (1.0 + shift) * c2, q, -1.0)
        add("M", q, q, np.full(n, scale / w02))
        add("C", q, q, np.full(n, scale * rate))
        add("K", q, q, np.full(n, scale))
        add("K", q, found, np.full(n, -scale))
        col += 2
    # (a chain without dashpots or poles has no C entries: empty triplets)
    return {key: tuple(np.concatenate([*v, np.zeros(0)]) for v in t) for key, t in out.items()}


def _term_order(term: str) -> int:
    """k of an element's term ``P_k.…`` (0 for ``m_f``)."""
    return int(term.split(".")[0][2:]) if term.startswith("P_") else 0


def _ends(name: str, found: np.ndarray, internal: np.ndarray, names: list[str]) -> np.ndarray:
    """The dof of one end of an element for every sleeper (−1: ground or off the track)."""
    n = len(found)
    if name == "ground":
        return np.full(n, -1)
    if name == "foundation j":
        return found
    if name.startswith("foundation j+"):
        k = int(name.split("+")[1])
        out = np.full(n, -1)
        out[: n - k] = found[k:]
        return out
    return internal[:, names.index(name)]


def extended_links(model: ExtendedCLM, found: np.ndarray, internal: np.ndarray,
                   pin: float) -> dict:
    """Triplets of the network form (module docstring) of every cell, by matrix.

    Parameters
    ----------
    model : ExtendedCLM
    found : numpy.ndarray of int, shape (n,)
        Foundation dof of each sleeper.
    internal : numpy.ndarray of int, shape (n, nq)
        Internal dofs of each sleeper, in the order of :func:`internal_names`.
    pin : float
        Stiffness holding an internal dof left joined to nothing at zero [N/m].

    Returns
    -------
    dict
        ``"K"``, ``"C"``, ``"M"`` → (rows, cols, values) of the coo entries.
    """
    names = internal_names(model, "network")
    n = len(found)
    j = np.arange(n)
    out = {key: ([], [], []) for key in ("K", "C", "M")}
    used = np.zeros(internal.shape, dtype=bool)
    for e in elements(model):
        keep = j + _term_order(e["term"]) < n  # the far neighbour is on the track
        a, b = (_ends(d, found, internal, names)[keep] for d in e["joins"])
        for d in e["joins"]:
            if d in names:
                used[keep, names.index(d)] = True
        rows, cols, vals = out[MATRIX_OF[e["element"]]]
        for p, q, s in ((a, a, 1.0), (b, b, 1.0), (a, b, -1.0), (b, a, -1.0)):
            ok = (p >= 0) & (q >= 0)
            rows.append(p[ok]), cols.append(q[ok])
            vals.append(np.full(int(ok.sum()), s * e["value"]))
    lone = internal[~used]
    rows, cols, vals = out["K"]
    rows.append(lone), cols.append(lone), vals.append(np.full(lone.size, float(pin)))
    return {key: tuple(np.concatenate(v) if v else np.zeros(0) for v in t)
            for key, t in out.items()}

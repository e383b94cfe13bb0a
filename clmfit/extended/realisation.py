"""The extended CLM as a network of masses, springs and dashpots: which dofs each joins.

One cell of the chain (foundation j) holds, for row k of :attr:`ExtendedCLM.coefficients`
(k = 0: to ground; k ≥ 1: to foundation j + k, the same element repeating along the chain, so
foundation j is also joined to j − k by the element of cell j − k):

- ``k_k``: a spring [N/m] and ``d_k`` a dashpot [N s/m] from foundation j to the other end;
- a Maxwell term c on the real pole −p: a spring c [N/m] from foundation j to a massless
  internal dof q, a dashpot c/p [N s/m] from q to the other end (force c·s/(s+p) per unit
  relative displacement);
- a B' term c on the pair −α ± iβ (ω_0² = α² + β²): a spring c [N/m] from foundation j to an
  internal dof q, a dashpot 2αc/ω_0² [N s/m] and a mass c/ω_0² [kg] from q to the other end;
- a B'' term c: a spring c [N/m] and a dashpot 2αc/ω_0² [N s/m] in parallel from foundation j
  to q, a mass c/ω_0² [kg] from q to the other end.

A mass "from q to ground" is an ordinary mass on q; from q to foundation j + k it is an inerter
(its force is the mass times the relative acceleration: in a mass matrix, +μ on q and on j + k,
−μ between them), so each coupling depends on relative motion only, as the factor
2(1 − cos kθ) requires. The foundation mass m_f sits on foundation j. A negative amplitude gives
elements of negative value: the chain as a whole is passive (the fit's constraints), as
today's CLM is with d_c < 0.
"""

from __future__ import annotations

import numpy as np

from clmfit.extended.model import ExtendedCLM, term_names


def _end(k: int) -> str:
    return "ground" if k == 0 else f"foundation j+{k}"


def elements(model: ExtendedCLM) -> list[dict]:
    """Every element of one cell: ``element``, ``value`` and ``unit`` (SI), ``joins`` (two dof
    names), ``term`` (the coefficient it realises).

    Parameters
    ----------
    model : ExtendedCLM
        The chain (SI).

    Returns
    -------
    list of dict
    """
    out = [{"element": "mass", "value": model.m_f, "unit": "kg",
            "joins": ["foundation j", "ground"], "term": "m_f"}]
    names = term_names(model.poles)
    for k, row in enumerate(model.coefficients):
        end = _end(k)
        out.append({"element": "spring", "value": float(row[0]), "unit": "N/m",
                    "joins": ["foundation j", end], "term": f"P_{k}.k"})
        out.append({"element": "dashpot", "value": float(row[1]), "unit": "N s/m",
                    "joins": ["foundation j", end], "term": f"P_{k}.d"})
        col = 2
        for n, a in enumerate(model.poles):
            if a.imag == 0:
                out += _maxwell(float(row[col]), -a.real, k, n, names[col - 2])
                col += 1
            else:
                out += _pair(float(row[col]), float(row[col + 1]), a, k, n, names[col - 2:col])
                col += 2
    return out


def _maxwell(c, p, k, n, name):
    q = f"q{k}.{n} of foundation j (massless)"
    term = f"P_{k}.{name}"
    return [
        {"element": "spring", "value": c, "unit": "N/m", "joins": ["foundation j", q],
         "term": term},
        {"element": "dashpot", "value": c / p, "unit": "N s/m", "joins": [q, _end(k)],
         "term": term},
    ]


def _pair(c1, c2, a, k, n, names):
    w02, alpha = abs(a) ** 2, -a.real
    mass = "mass" if k == 0 else "inerter"
    q1, q2 = f"q{k}.{n}' of foundation j", f"q{k}.{n}'' of foundation j"
    t1, t2 = f"P_{k}.{names[0]}", f"P_{k}.{names[1]}"
    return [
        {"element": "spring", "value": c1, "unit": "N/m", "joins": ["foundation j", q1],
         "term": t1},
        {"element": "dashpot", "value": 2 * alpha * c1 / w02, "unit": "N s/m",
         "joins": [q1, _end(k)], "term": t1},
        {"element": mass, "value": c1 / w02, "unit": "kg", "joins": [q1, _end(k)], "term": t1},
        {"element": "spring", "value": c2, "unit": "N/m", "joins": ["foundation j", q2],
         "term": t2},
        {"element": "dashpot", "value": 2 * alpha * c2 / w02, "unit": "N s/m",
         "joins": ["foundation j", q2], "term": t2},
        {"element": mass, "value": c2 / w02, "unit": "kg", "joins": [q2, _end(k)], "term": t2},
    ]


def network_stiffness(elements_list, omega, theta) -> np.ndarray:
    """P(θ, ω) [N/m] of a cell's element list, solved as a network (an independent check).

    The Floquet mode moves every dof of cell m by e^{imθ} times its value in cell 0, so an
    element of impedance z between ends a and b adds z·Tᴴ T to the cell's stiffness, T the row
    mapping the cell's dofs to x_a − x_b (the end "foundation j+k" is the foundation dof with
    phase e^{ikθ}). The internal dofs are then condensed out at each (ω, θ).

    Parameters
    ----------
    elements_list : list of dict
        As :func:`elements` returns.
    omega : array_like, shape (nf,)
        Circular frequencies [rad/s].
    theta : array_like, shape (nt,)
        Floquet phases [rad].

    Returns
    -------
    numpy.ndarray, shape (nf, nt), complex
    """
    s = 1j * np.asarray(omega, dtype=float)[:, None, None, None]
    t = np.asarray(theta, dtype=float)
    internal = {d for e in elements_list for d in e["joins"] if d.startswith("q")}
    dofs = ["foundation j", *sorted(internal)]
    K = np.zeros((s.shape[0], t.size, len(dofs), len(dofs)), dtype=complex)
    for e in elements_list:
        z = {"spring": 1.0 + 0 * s, "dashpot": s, "mass": s**2, "inerter": s**2}[e["element"]]
        T = np.zeros((t.size, len(dofs)), dtype=complex)
        for d, sign in zip(e["joins"], (1.0, -1.0), strict=True):
            if d.startswith("foundation j+"):
                T[:, 0] += sign * np.exp(1j * int(d.split("+")[1]) * t)
            elif d != "ground":
                T[:, dofs.index(d)] += sign
        K += e["value"] * z * (np.conj(T)[:, :, None] * T[:, None, :])[None]
    if len(dofs) == 1:
        return K[..., 0, 0]
    Kfi, Kif, Kii = K[..., :1, 1:], K[..., 1:, :1], K[..., 1:, 1:]
    return (K[..., :1, :1] - Kfi @ np.linalg.solve(Kii, Kif))[..., 0, 0]

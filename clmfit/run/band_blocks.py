"""The block LDLᵀ elimination of a track whose sleeper bays couple up to K bays apart (the
extended CLM chain, :mod:`clmfit.run.fe_extended`), for the compiled stepping
(:func:`clmfit.run.kernels._band_sweeps`).

:func:`clmfit.run.blocks.block_factor` eliminates a block-tridiagonal matrix; taking K bays
per block would make a chain coupled to K neighbours block tridiagonal too, but each solve
would then multiply by dense inverses of K bays. Here the blocks stay one bay, and the few
rows that carry the couplings (the rail's end nodes and the foundation) make two short
recurrences. Plain numpy, run once per simulation.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from clmfit.run.blocks import BlockLayout, _close, _inverse, kept_inverse_pairs


def _dense_blocks_of(a, layout: BlockLayout, band: int) -> tuple:
    """The diagonal blocks (nb, m, m) and the upper ones up[d − 1, k] = a[block k, block k + d]
    (band, nb, m, m) of a symmetric sparse matrix, the padding rows on a unit diagonal.
    """
    a = sp.coo_matrix(a)
    m, nb = layout.m, layout.nb
    kr, kc = a.row // m, a.col // m
    d = kc - kr
    if np.any(np.abs(d) > band):
        raise ValueError(f"matrix is not block banded ({band}) with this block size")
    diag = np.zeros((nb, m, m))
    up = np.zeros((band, nb, m, m))
    same, above = d == 0, d > 0
    np.add.at(diag, (kr[same], a.row[same] % m, a.col[same] % m), a.data[same])
    np.add.at(up, (d[above] - 1, kr[above], a.row[above] % m, a.col[above] % m), a.data[above])
    extra = np.arange(layout.nt, nb * m)
    diag[extra // m, extra % m, extra % m] = 1.0
    return diag, up


def band_factor(a, m: int, band: int, definite: bool = True, keep=None,
                eliminated=None) -> tuple:
    """Block LDLᵀ elimination of a symmetric matrix whose blocks of ``m`` dofs (one sleeper
    bay) couple up to ``band`` blocks apart (the K neighbours of an extended CLM chain), for
    :func:`clmfit.run.kernels._block_solve`.

    With W_{k+d,k} the coupling of blocks k + d and k left by the elimination of the blocks
    before k (fill included) and S_k the Schur complement of block k,

    - S_k = A_kk − Σ_{e=1..K} W_{k,k−e} S_{k−e}⁻¹ W_{k,k−e}ᵀ,
    - W_{k+d,k} = A_{k+d,k} − Σ_i W_{k+d,i} S_i⁻¹ W_{k,i}ᵀ (i from k + d − K to k − 1),

    and a solve is z_k = S_k⁻¹ (b_k − Σ_d W_{k,k−d} z_{k−d}) forward, then
    x_k = z_k − S_k⁻¹ Σ_d W_{k+d,k}ᵀ x_{k+d} backward. Only a few rows P and columns R of a
    bay carry the W (rail end nodes and foundations, which is what makes this cheaper than
    eliminating K bays at a time): the products with S_k⁻¹ run along the track for all blocks
    at once (:func:`~clmfit.run.blocks._operator_pairs`) and the two recurrences on P and R
    (:func:`clmfit.run.kernels._band_sweeps`).

    Parameters
    ----------
    a : scipy.sparse matrix
        Symmetric, shape (nt, nt).
    m, band : int
    definite : bool
        As :func:`~clmfit.run.blocks.block_factor`.
    keep, eliminated :
        As :func:`~clmfit.run.blocks.block_factor` (the dofs of ``a`` outside ``keep`` sit
        on a unit diagonal with no coupling).

    Returns
    -------
    tuple
        As :func:`~clmfit.run.blocks.block_factor`, its sweeps left empty, and ``band`` as
        :func:`_band_sweep_data` makes it.

    Raises
    ------
    numpy.linalg.LinAlgError
        A Schur complement is not positive definite (``definite``) or is singular.
    ValueError
        More coupled rows than :data:`BAND_ROWS`.
    """
    layout = BlockLayout(a.shape[0], m)
    nb = layout.nb
    keep = np.arange(m) if keep is None else np.asarray(keep, dtype=np.int64)
    diag, up = _dense_blocks_of(a, layout, band)
    inv = np.empty((nb, m, m))
    w = np.zeros((band + 1, nb, m, m))  # w[d, k] = W_{k+d,k}
    k = 0
    while k < nb:
        s = diag[k].copy()
        for e in range(1, min(band, k) + 1):
            s -= w[e, k - e] @ inv[k - e] @ w[e, k - e].T
        inv[k] = _inverse(s, definite)
        for d in range(1, min(band, nb - 1 - k) + 1):
            c = up[d - 1, k].T.copy()
            for i in range(max(0, k + d - band), k):
                c -= w[k + d - i, i] @ inv[i] @ w[k - i, i].T
            w[d, k] = c
        end = k + 1
        if k > band and _close(inv[k], inv[k - 1]) and _close(w[:, k], w[:, k - 1]):
            # converged: the following blocks with the same entries share it
            while (end < nb and np.array_equal(diag[end], diag[k])
                   and np.array_equal(up[:, end], up[:, k])):
                end += 1
            inv[k + 1:end] = inv[k]
            w[:, k + 1:end] = w[:, k:k + 1]
        k = end
    dense, eliminated = kept_inverse_pairs(inv, keep, eliminated)
    empty = np.zeros((nb, m, 3))
    three = np.arange(3, dtype=np.int64)
    return (dense, empty, empty, three, three, np.zeros((0, 0, 0)), keep, eliminated,
            _band_sweep_data(w, inv, keep))


def _band_sweep_data(w: np.ndarray, inv: np.ndarray, keep: np.ndarray) -> tuple:
    """The ``band`` entry of :func:`band_factor`'s result from its W (w[d, k] = W_{k+d,k})
    and S⁻¹, in the shape :func:`clmfit.run.kernels._band_sweeps` takes.

    The W of the next block (d = 1) join the rows P of a block to its columns R; the farther
    ones (d ≥ 2) only one row of P, the foundation, to the columns P (the chain). R lists P
    first, then the rest, padded to :data:`BAND_ROWS` (zero coefficients).

    Returns
    -------
    tuple
        ``near`` (nb, 3, 5): W_{k,k−1}[P, R] (zero for k = 0); ``far`` (nb, K − 1, 3): row f
        of W_{k,k−d}[P, P] for d = 2…K; S⁻¹[R, P] (nb, 5, 3) and S⁻¹[P, R] (nb, 3, 5); their
        products with ``near``, (nb, 5, 5) and (nb, 3, 3); S⁻¹[rest_f, P] and S⁻¹[rest_b, R]
        with the block index last, (3, len(rest_f), nb) and (5, len(rest_b), nb); P; R;
        rest_f (the kept rows not in R) and rest_b (not in P); work arrays (3, nb) and (5, nb)
        for t and u; [f] (the position in P of the foundation row the farther W hold).

    Raises
    ------
    ValueError
        W not of that shape (a matrix not numbered like a track on a chain).
    """
    band, nb, m = w.shape[0] - 1, w.shape[1], w.shape[2]
    used = w[1:] != 0.0
    prow = np.nonzero(used.any(axis=(0, 1, 3)))[0]
    rest = np.setdiff1d(np.nonzero(used.any(axis=(0, 1, 2)))[0], prow)
    prow = _padded_to(prow, BAND_ROWS[0], m)
    rcol = _padded_to(np.concatenate([prow[_first(prow)], rest]), BAND_ROWS[1], m)
    far_rows = np.nonzero(used[1:].any(axis=(0, 1, 3)))[0]
    if len(far_rows) > 1 or np.any(used[1:][:, :, :, rest]):
        raise ValueError("couplings beyond the next block other than foundation to foundation")
    f = int(np.searchsorted(prow, far_rows[0])) if len(far_rows) else 0
    near = np.zeros((nb, 3, 5))
    near[1:] = w[1, :-1][:, prow][:, :, rcol]
    near[:, _repeats(prow), :] = 0.0  # the padding rows and columns count once
    near[:, :, _repeats(rcol)] = 0.0
    far = np.zeros((nb, max(band - 1, 1), 3))
    for d in range(2, min(band, nb - 1) + 1):  # (a coupling farther than the track: none)
        far[d:, d - 2] = w[d, : nb - d][:, prow[f]][:, prow]
    far[:, :, _repeats(prow)] = 0.0
    gp_r = inv[:, rcol][:, :, prow]  # S⁻¹[R, P], S⁻¹[P, R]: the recurrences' own rows
    gp_r[:, _repeats(rcol), :] = 0.0
    gp_r[:, :, _repeats(prow)] = 0.0
    sr_p = inv[:, prow][:, :, rcol]
    sr_p[:, _repeats(prow), :] = 0.0
    sr_p[:, :, _repeats(rcol)] = 0.0
    rest_f = np.setdiff1d(keep, rcol)  # the other kept rows, k contiguous
    rest_b = np.setdiff1d(keep, prow)
    gpv = inv[:, rest_f][:, :, prow].transpose(2, 1, 0).copy()
    gpv[_repeats(prow)] = 0.0
    srv = inv[:, rest_b][:, :, rcol].transpose(2, 1, 0).copy()
    srv[_repeats(rcol)] = 0.0
    m_r = gp_r @ near  # the recurrences' products, block to block
    n_p = sr_p @ near[np.minimum(np.arange(nb) + 1, nb - 1)].transpose(0, 2, 1)
    return (near, far, np.ascontiguousarray(gp_r), np.ascontiguousarray(sr_p), m_r, n_p, gpv,
            srv, prow, rcol, rest_f.astype(np.int64), rest_b.astype(np.int64), np.zeros((3, nb)),
            np.zeros((5, nb)), np.array([f], dtype=np.int64))


#: Rows P and columns R of the couplings W of a :func:`band_factor`, as its kernel holds them:
#: the rail's node and the foundation of a bay (3), and those and the rail's last node before
#: the next bay (5).
BAND_ROWS = (3, 5)


def _padded_to(idx: np.ndarray, size: int, m: int) -> np.ndarray:
    """Block positions ``idx`` padded to ``size`` by repeating the first.

    Raises
    ------
    ValueError
        More than ``size`` positions (a matrix not shaped like a track on a chain).
    """
    idx = np.asarray(idx, dtype=np.int64)
    if len(idx) > size:
        raise ValueError(f"{len(idx)} coupled rows in a block of {m}: expected at most {size}")
    first = idx[:1] if len(idx) else np.zeros(1, dtype=np.int64)
    return np.concatenate([idx, np.repeat(first, size - len(idx))])


def _first(idx: np.ndarray) -> np.ndarray:
    """Positions in ``idx`` of each entry's first occurrence, in order."""
    return np.sort(np.unique(idx, return_index=True)[1])


def _repeats(idx: np.ndarray) -> np.ndarray:
    """Positions in ``idx`` holding an entry already seen before them."""
    _, first = np.unique(idx, return_index=True)
    return np.setdiff1d(np.arange(len(idx)), first)

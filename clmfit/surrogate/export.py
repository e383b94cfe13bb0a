"""Export the weight matrices W1, W2 of each network as CSV and as a Markdown table.

With them a reader can evaluate the paper's Eqs. (5)–(9) by hand (the paper's Figure 8):
parameter = offset + scale · sigm([sigm([x, 1] · W1), 1] · W2), x = inputs / input scales, then
max(0, ·) for a network marked ``clip_at_zero`` (m_f trained on the released fit's m_f_unc).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from clmfit.errors import InputError
from clmfit.files.atomic import atomic_write
from clmfit.model import PARAMETER_NAMES
from clmfit.surrogate.predictor import INPUT_NAMES, Surrogate


def exported_names() -> list:
    """Names of the files :func:`export_matrices` writes in its folder.

    Returns
    -------
    list of str
        The file names.
    """
    return [f"W{i}_{p}.csv" for p in PARAMETER_NAMES for i in (1, 2)] + ["matrices.md"]


def export_matrices(model: Surrogate, folder) -> list:
    """Write ``W1_<p>.csv``, ``W2_<p>.csv`` for each parameter and ``matrices.md``.

    Parameters
    ----------
    model : Surrogate
        The networks.
    folder : str or os.PathLike
        The folder to write into (created when missing).

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    folder = Path(folder)
    try:
        folder.mkdir(exist_ok=True)
    except OSError as exc:
        raise InputError(f"--export-matrices {folder}: cannot create the folder "
                         f"({exc.strerror})") from None
    rows_in = [f"{n} / {s:g}" for n, s in zip(INPUT_NAMES, model.input_scales, strict=True)]
    rows_in.append("1 (bias)")
    written = []
    md = ["# Weight matrices of the five networks", "",
          "parameter = offset + scale * sigm([sigm([x, 1] . W1), 1] . W2), with "
          "x = [" + ", ".join(rows_in[:-1]) + "] (SI inputs) and sigm(a) = 1/(1 + exp(-a)); "
          "for a parameter marked 'then max(0, .)', the result is clipped at zero.",
          ""]
    for k, (name, net) in enumerate(zip(PARAMETER_NAMES, model.networks, strict=True)):
        H = net.hidden
        hcols = [f"h{i + 1}" for i in range(H)]
        p1 = folder / f"W1_{name}.csv"
        with atomic_write(p1) as fh:
            fh.write("input," + ",".join(hcols) + "\n")
            for label, row in zip(rows_in, net.W1, strict=True):
                fh.write(label + "," + ",".join(f"{v:.17g}" for v in row) + "\n")
        p2 = folder / f"W2_{name}.csv"
        with atomic_write(p2) as fh:
            fh.write("hidden,weight\n")
            for label, v in zip([*hcols, "1 (bias)"], net.W2, strict=True):
                fh.write(f"{label},{v:.17g}\n")
        written += [p1, p2]
        clip = (", then max(0, .): trained on the m_f of the fit without m_f >= 0, whose "
                "positive part is the constrained m_f" if model.clip_at_zero[k] else "")
        md += [f"## {name}: offset {model.output_offsets[k]:.10g}, "
               f"scale {model.output_scales[k]:.10g} (SI){clip}", "",
               "W1 (rows: inputs, then bias; columns: hidden units)", "",
               "| input | " + " | ".join(hcols) + " |", "|---" * (H + 1) + "|"]
        md += ["| " + label + " | " + " | ".join(f"{v:.4f}" for v in row) + " |"
               for label, row in zip(rows_in, net.W1, strict=True)]
        md += ["", "W2 (hidden units, then bias)", "",
               "| " + " | ".join([*hcols, "bias"]) + " |", "|---" * (H + 1) + "|",
               "| " + " | ".join(f"{v:.4f}" for v in np.asarray(net.W2)) + " |", ""]
    pm = folder / "matrices.md"
    with atomic_write(pm) as fh:
        fh.write("\n".join(md))
    return [*written, pm]

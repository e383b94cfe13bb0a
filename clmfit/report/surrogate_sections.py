"""Report sections of the networks: prediction against direct calibration, and sensitivity."""

from __future__ import annotations

import math
from functools import partial

from clmfit.model import PARAMETER_NAMES
from clmfit.report.document import Figure, Heading, KeyValues, Paragraph, Table
from clmfit.report.refs import cite, fig
from clmfit.report.text import fixed, fmt

_INPUTS = (("E", 1e-6, "MPa"), ("ρ", 1.0, "kg/m³"), ("ν", 1.0, ""), ("β", 1.0, "s"))
#: Size of the sensitivity figure in the report [in].
SENSITIVITY_SIZE_IN = (7.0, 4.4)


def _soil_text(soil) -> str:
    return ", ".join(f"{name} = {fmt(v * f)}{' ' + unit if unit else ''}"
                     for (name, f, unit), v in zip(_INPUTS, soil, strict=True))


def _range_text(training_range) -> str:
    return "; ".join(f"{name} {fmt(lo * f, 4)}–{fmt(hi * f, 4)}{' ' + unit if unit else ''}"
                     for (name, f, unit), (lo, hi) in zip(_INPUTS, training_range, strict=True))


def _settings_rows(settings: dict) -> list:
    rows = []
    geometry = settings.get("geometry") or {}
    if geometry:
        rows.append(("geometry of the soil model",
                     ", ".join(f"{k} = {fmt(v)}" for k, v in geometry.items())))
    freq = settings.get("freq_hz") or []
    if freq:
        rows.append(("frequencies of the spectra",
                     f"{fmt(min(freq))}–{fmt(max(freq))} Hz ({len(freq)} frequencies)"))
    if settings.get("fmax_hz") is not None:
        lo = settings.get("fmin_hz")
        rows.append(("calibration band", f"{'lowest' if lo is None else fmt(lo) + ' Hz'} to "
                                         f"{fmt(settings['fmax_hz'])} Hz, "
                                         f"{settings.get('weighting', '?')} weighting"))
    if settings.get("model"):
        rows.append(("spectra computed by", str(settings["model"])))
    return rows


def surrogate_blocks(study) -> list:
    """The networks' prediction next to the direct calibration, in the paper's Table 1 layout.

    Parameters
    ----------
    study : NetworkStudy
        The study the section reports.

    Returns
    -------
    list
        The section's blocks (:mod:`clmfit.report.document`).
    """
    from clmfit.surrogate.compare import comparison_rows
    from clmfit.tables import ParameterTable

    cmp = study.comparison
    table = ParameterTable(PARAMETER_NAMES, comparison_rows(
        cmp, "Direct calibration (this file's spectra + fit)", fixed))
    blocks = [
        Heading("Networks against direct calibration (the paper's Table 1)"),
        Paragraph(
            "Whether the neural networks of the CLM paper's method "
            f"{cite('clm-paper')} give the same five parameters as the direct calibration of "
            f"this soil ({_soil_text(cmp.soil)}, as the header of {study.source} states it). "
            "The networks predict the parameters from these four numbers alone; the direct "
            "calibration fits this file's spectra over the band the weights were trained on "
            f"(fit status {cmp.fit_status or '—'}). Where the direct value is 0 (held at its "
            "constraint) the difference is given in the parameter's unit."
        ),
    ]
    blocks += [Paragraph(f"Warning: {w}.") for w in study.warnings]
    blocks.append(Table(columns=table.columns, units=table.units, rows=table.cells,
                        caption="CLM parameters of the soil, units of the paper's Table 1"))
    rows = [("weights", study.weights), ("training range", _range_text(study.training_range))]
    rows += _settings_rows(study.settings)
    blocks.append(KeyValues(rows=tuple(rows), caption="What the networks were trained on"))
    return blocks


def sensitivity_blocks(study) -> list:
    """The networks' sensitivities: Figure 9 and the table of mean R and shares.

    Parameters
    ----------
    study : SensitivityStudy
        The study the section reports.

    Returns
    -------
    list
        The section's blocks (:mod:`clmfit.report.document`).
    """
    from clmfit.surrogate.plots import sensitivity_figure

    s = study.sensitivity
    symbols = [name for name, _, _ in _INPUTS]
    rows = tuple(
        (p, *(f"{s.over_range[i, k]:+.2f} [{100 * s.share[i, k]:.0f} %]" for k in range(4)))
        for i, p in enumerate(PARAMETER_NAMES)
    )
    return [
        Heading("Sensitivity of the CLM parameters to the soil (the paper's Figure 9)"),
        Paragraph(
            f"How strongly each soil property drives each CLM parameter ({fig('sensitivity')}, "
            f"the layout of the CLM paper's Figure 9 {cite('clm-paper')}), "
            "from the networks' analytic gradients on a Latin-hypercube sample of "
            f"{s.n_soils} soils (seed {s.seed}) of the training range "
            f"({_range_text(study.training_range)}): R = (∂p/∂s)·Δs/Δp, how far the soil "
            "property s alone, across its training range Δs, moves the parameter p across its "
            f"spread Δp over the sample. Weights: {study.weights}."
        ),
        Figure(partial(sensitivity_figure, s, title="", rows=2),
               "Mean normalised sensitivity R of each CLM parameter to each soil property.",
               *SENSITIVITY_SIZE_IN, min_height_in=3.6, key="sensitivity"),
        Table(columns=("", *symbols), rows=rows,
              caption="Mean R and, in brackets, each property's share of mean |R|"),
    ]


def surrogate_headline(study) -> str:
    """The largest relative difference between the networks and the direct calibration.

    Parameters
    ----------
    study : NetworkStudy
        The study the section reports.

    Returns
    -------
    str
        One line for the summary.
    """
    rel = {k: abs(v) for k, v in study.comparison.relative_difference.items()
           if math.isfinite(v)}
    if not rel:
        return "no parameter to compare with the direct calibration"
    k = max(rel, key=rel.get)
    return (f"within {fixed(100 * rel[k], 1)} % of the direct calibration (the largest "
            f"difference, on {k})")


def sensitivity_headline(study) -> str:
    """For each CLM parameter, the soil property with the largest share of mean |R|.

    Parameters
    ----------
    study : SensitivityStudy
        The study the section reports.

    Returns
    -------
    str
        One line for the summary.
    """
    s = study.sensitivity
    symbols = [name for name, _, _ in _INPUTS]
    top = {p: symbols[int(s.share[i].argmax())] for i, p in enumerate(PARAMETER_NAMES)
           if s.share[i].max() > 0}
    if not top:
        return "every parameter constant over the training range"
    if len(set(top.values())) == 1 and len(top) == len(PARAMETER_NAMES):
        return (f"{next(iter(top.values()))} moves every parameter most (largest share of "
                "mean |R|)")
    return ("largest share of mean |R|: "
            + ", ".join(f"{s_} on {p}" for p, s_ in top.items()))

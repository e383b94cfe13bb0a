"""The comparison table of docs/receptance.md: each foundation model against the half-space.

For each spectra file: calibrate CLM and Lysmer (1–100 Hz), compute the rail receptance of the
default track on the four foundations (1–300 Hz), and print the deviation of |α| from the
half-space (relative RMS and maximum per band, first peak) as a Markdown table, plus the
sensitivity of the half-space result to the number n of soil compliances kept.

Run from the repository root: ``python docs/receptance_comparison.py FILE.csv [FILE.csv ...]``
"""

import sys

import numpy as np

from clmfit.io import read_spectra
from clmfit.track import TrackParameters
from clmfit.track.deviation import deviation_summary
from clmfit.track.foundations import Foundation, foundations_from_spectra
from clmfit.track.receptance import track_receptance


def compare(path, track):
    """Print the fits, the deviation table and the sensitivity to n of one spectra file.

    Parameters
    ----------
    path : str
        The spectra CSV.
    track : TrackParameters
        The track the receptances are computed on.
    """
    spectra = read_spectra(path)
    foundations, fits = foundations_from_spectra(spectra)
    freq = np.arange(max(1.0, spectra.freq_hz[0]), min(300.0, spectra.freq_hz[-1]) + 1e-9)
    results = [track_receptance(track, fd, freq) for fd in foundations.values()]
    summary = deviation_summary(results, bands=((1.0, 100.0), (100.0, 300.0)))
    print(f"\n### {path}\n")
    c, ly = fits["clm"].parameters, fits["lysmer"].parameters
    print(f"CLM fit: m_f {c.m_f:.4g} kg, k_f {c.k_f / 1e6:.4g} MN/m, d_f {c.d_f / 1e3:.4g} kNs/m, "
          f"k_c {c.k_c / 1e6:.4g} MN/m, d_c {c.d_c / 1e3:.4g} kNs/m "
          f"(misfit P1 {100 * fits['clm'].rel_rms_p1:.2g} %, "
          f"P2 {100 * fits['clm'].rel_rms_p2:.2g} %)")
    print(f"Lysmer fit: m_f {ly.m_f:.4g} kg, k_f {ly.k_f / 1e6:.4g} MN/m, "
          f"d_f {ly.d_f / 1e3:.4g} kNs/m (misfit P0 {100 * fits['lysmer'].rel_rms_p1:.2g} %)")
    print(f"spectra: n = {spectra.n}, {spectra.freq_hz[0]:g}–{spectra.freq_hz[-1]:g} Hz\n")
    print("| foundation | position | RMS 1–100 Hz | max 1–100 Hz | RMS 100–300 Hz "
          "| max 100–300 Hz | first peak [Hz] (half-space) |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    rows = {}
    for r in summary.rows:
        rows.setdefault((r.foundation, r.position), []).append(r)
    for (name, pos), rs in rows.items():
        cells = []
        for band in ((1.0, 100.0), (100.0, 300.0)):
            hit = [r for r in rs if r.band_hz == band]
            cells += ([f"{100 * hit[0].rms_rel:.1f} %", f"{100 * hit[0].max_rel:.1f} %"]
                      if hit else ["–", "–"])
        print(f"| {name} | {pos} | " + " | ".join(cells)
              + f" | {rs[0].first_peak_hz:g} ({rs[0].reference_first_peak_hz:g}) |")
    ref = results[-1].point
    print("\nhalf-space sensitivity to n (X_j = 0 for |j| > n), max |Δα|/|α| over the band:")
    for n in sorted({spectra.n // 4, spectra.n // 2}):
        if n < 1:
            continue
        r = track_receptance(track, Foundation("halfspace", spectra=spectra.truncate(n)), freq)
        d = max(np.max(np.abs(r.point[p] / ref[p] - 1)) for p in ref)
        print(f"  n = {n:3d} instead of {spectra.n}: {100 * d:.2f} %")


def main(paths):
    """Print the comparison of every spectra file on the default track.

    Parameters
    ----------
    paths : sequence of str
        The spectra CSVs.
    """
    track = TrackParameters()
    for path in paths:
        compare(path, track)


if __name__ == "__main__":
    main(sys.argv[1:])

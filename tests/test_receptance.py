"""Track receptance on the four foundations: references, limits, convergence, CLI, bad input."""

import itertools
import json
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse
import scipy.sparse.linalg
from conftest import TABLE1, table_lines

from clmfit.cli import main
from clmfit.errors import InputError
from clmfit.io import write_spectra
from clmfit.model import CLMParameters, infinite_chain_compliance
from clmfit.spectra import Spectra
from clmfit.track import TrackParameters, load_track
from clmfit.track.beam import (
    continuous_beam_receptance,
    continuous_support_stiffness,
    span_stiffness,
)
from clmfit.track.deviation import deviation_summary, first_peak
from clmfit.track.foundations import Foundation
from clmfit.track.receptance import track_receptance

TRACK = TrackParameters()
FREQ = np.arange(1.0, 301.0)


def chain_spectra(params, freq_hz, n, spacing=0.6):
    """Exact X_j of an infinite CLM chain (closed form of the wavenumber integral)."""
    j = np.arange(-n, n + 1)
    X = infinite_chain_compliance(params, 2 * np.pi * np.asarray(freq_hz), j)
    return Spectra(np.asarray(freq_hz, float), j, X, spacing, source="chain")


def smeared(track):
    """Continuous beam on the two-layer support smeared per metre (docs/design.md, closed forms)."""
    w = 2 * np.pi * FREQ
    return continuous_beam_receptance(
        track.EI, track.mass_per_length, continuous_support_stiffness(track, w), w
    )


# --- the span element --------------------------------------------------------------------------


def test_span_stiffness_limits():
    """Reference: the static Hermite stiffness at ω = 0 (exact) and, as ω → 0, its ω² term is
    minus the consistent mass matrix m′l/420·[...] (the first term of the exact expansion)."""
    EI, m, ell = 6.4e6, 60.2, 0.45
    K0 = span_stiffness(EI, m, [0.0], ell)[0]
    Ks = EI / ell**3 * np.array([
        [12, 6 * ell, -12, 6 * ell], [6 * ell, 4 * ell**2, -6 * ell, 2 * ell**2],
        [-12, -6 * ell, 12, -6 * ell], [6 * ell, 2 * ell**2, -6 * ell, 4 * ell**2]])
    np.testing.assert_allclose(K0, Ks, rtol=1e-12, atol=1e-12 * np.abs(Ks).max())
    w = 1e-1
    M = (span_stiffness(EI, m, [w], ell)[0] - Ks) / (-(w**2))
    Mc = m * ell / 420 * np.array([
        [156, 22 * ell, 54, -13 * ell], [22 * ell, 4 * ell**2, 13 * ell, -3 * ell**2],
        [54, 13 * ell, 156, -22 * ell], [-13 * ell, -3 * ell**2, -22 * ell, 4 * ell**2]])
    np.testing.assert_allclose(M.real, Mc, rtol=0, atol=1e-6 * np.abs(Mc).max())


# --- winkler against the continuous beam -------------------------------------------------------


def test_winkler_matches_continuous_beam_on_two_layer_support():
    """Reference: the continuously supported Euler–Bernoulli beam with the discrete pads,
    sleepers and ballast smeared per metre. Above a sleeper |α| agrees within 3 % from 1 to
    300 Hz; the static limit (0.001 Hz) agrees within 1 % at both positions. (At mid-span the
    discreteness of the support makes |α| up to 5 % larger near 250 Hz: that is physics.)"""
    r = track_receptance(TRACK, Foundation("winkler"), FREQ)
    c = smeared(TRACK)
    assert np.max(np.abs(np.abs(r.point["sleeper"]) / np.abs(c) - 1)) < 0.03
    static = track_receptance(TRACK, Foundation("winkler"), [1e-3])
    w = 2 * np.pi * 1e-3
    s = continuous_support_stiffness(TRACK, w)
    beta = (s.real / (4 * TRACK.EI)) ** 0.25
    alpha_static = 1 / (8 * TRACK.EI * beta**3)  # docs/design.md: 1/(8 EI β³)
    for pos in ("sleeper", "midspan"):
        assert abs(static.point[pos][0].real / alpha_static - 1) < 0.01


def test_discrete_support_tends_to_continuous_one():
    """Reference: the smeared support is the limit of a dense discrete support. Halving the
    pitch (pads, sleepers and ballast halved with it, so the support per metre is unchanged)
    must shrink the largest complex error over 1–300 Hz by at least 8x each time (it is a
    discreteness error of high order), down to below 1e-3 at 0.15 m."""
    errors = []
    for scale in (1, 2, 4):
        t = replace(TRACK, spacing=TRACK.spacing / scale, k_p=TRACK.k_p / scale,
                    d_p=TRACK.d_p / scale, m_s=TRACK.m_s / scale, k_b=TRACK.k_b / scale,
                    d_b=TRACK.d_b / scale)
        r = track_receptance(t, Foundation("winkler"), FREQ, positions=("sleeper",))
        c = smeared(t)
        errors.append(np.max(np.abs(r.point["sleeper"] - c) / np.abs(c)))
    assert errors[1] < errors[0] / 8 and errors[2] < errors[1] / 8
    assert errors[2] < 1e-3


# --- the foundations against each other ---------------------------------------------------------


def test_clm_without_coupling_equals_lysmer():
    """Reference: with k_c = d_c = 0 the CLM chain is Lysmer's independent foundations; the two
    code paths (θ-dependent P(θ) and θ-independent P0) must agree to round-off."""
    p = CLMParameters(TABLE1.m_f, TABLE1.k_f, TABLE1.d_f)
    a = track_receptance(TRACK, Foundation("clm", p), FREQ, n_theta=128)
    b = track_receptance(TRACK, Foundation("lysmer", replace(p, k_c=5e6)), FREQ, n_theta=128)
    for pos in a.point:
        np.testing.assert_allclose(a.point[pos], b.point[pos], rtol=1e-12)
        np.testing.assert_allclose(a.ground[pos], b.ground[pos], rtol=0,
                                   atol=1e-12 * np.abs(a.ground[pos]).max())


def test_halfspace_fed_with_chain_spectra_gives_clm():
    """Reference: the spectra X_j of an infinite CLM chain (closed form), fed to the half-space
    foundation, describe the same foundation as the chain itself. Point and transfer
    receptances must agree to 1e-6 (|r|^40 of the chain is far below that). The Lysmer
    receptance (same m_f, k_f, d_f, no coupling) differs by more than 5 %, so the
    agreement is not an accident."""
    spectra = chain_spectra(TABLE1, FREQ, n=40)
    hs = track_receptance(TRACK, Foundation("halfspace", spectra=spectra), FREQ)
    clm = track_receptance(TRACK, Foundation("clm", TABLE1), FREQ)
    lys = track_receptance(TRACK, Foundation("lysmer", TABLE1), FREQ)
    for pos in ("sleeper", "midspan"):
        np.testing.assert_allclose(hs.point[pos], clm.point[pos], rtol=1e-6)
        for comp in ("rail", "sleeper", "ground"):
            a, b = getattr(hs, comp)[pos], getattr(clm, comp)[pos]
            assert np.max(np.abs(a - b)) < 1e-6 * np.abs(b).max()
        assert np.max(np.abs(lys.point[pos] / clm.point[pos] - 1)) > 0.05


def test_halfspace_truncation_error_falls_with_n():
    """Reference: the complete (n = 40) chain spectra. Keeping only |j| <= n and X_j = 0 beyond,
    the error must fall with n (geometrically for a chain) and be below 1e-3 by n = 8."""
    spectra = chain_spectra(TABLE1, FREQ, n=40)
    ref = track_receptance(TRACK, Foundation("halfspace", spectra=spectra), FREQ, n_theta=256)
    errs = []
    for n in (1, 2, 4, 8):
        r = track_receptance(TRACK, Foundation("halfspace", spectra=spectra.truncate(n)), FREQ,
                             positions=("sleeper",), n_theta=256)
        errs.append(np.max(np.abs(r.point["sleeper"] / ref.point["sleeper"] - 1)))
    assert all(b < a for a, b in itertools.pairwise(errs))
    assert errs[-1] < 1e-3


# --- the Floquet solution against a long finite track ------------------------------------------


class Triplets:
    """Sparse matrix assembly: entries summed where they repeat."""

    def __init__(self):
        self.rows, self.cols, self.vals = [], [], []

    def add(self, a, b, v):
        self.rows.append(a)
        self.cols.append(b)
        self.vals.append(v)

    def spring(self, a, b, k):
        """A spring (or dashpot, complex k) between degrees of freedom a and b."""
        for r, c, v in ((a, a, k), (b, b, k), (a, b, -k), (b, a, -k)):
            self.add(r, c, v)

    def matrix(self, n):
        return scipy.sparse.csc_matrix((self.vals, (self.rows, self.cols)), shape=(n, n))


def finite_track_receptance(track, params, freq_hz, cells, offset):
    """Independent reference: a finite track of 2·cells+1 sleepers, free ends, assembled node by
    node (rail spans from the exact span stiffness, an extra rail node at the load point of cell
    0; each sleeper node has the rail (w, w′), the sleeper and a CLM foundation mass, the
    foundations coupled to their neighbours by k_c, d_c). Returns the rail displacement at the
    load point per unit force [m/N]."""
    L = track.spacing
    xs = list(np.arange(-cells, cells + 1) * L)
    if offset > 0:
        xs.append(offset)
    xs = np.array(sorted(xs))
    nn = xs.size
    sleepers = [i for i, x in enumerate(xs) if abs(x / L - round(x / L)) < 1e-9]
    lengths = np.round(np.diff(xs), 12)
    out = []
    for f in freq_hz:
        w = 2 * np.pi * f
        nd = 2 * nn + 2 * len(sleepers)
        spans = {ell: span_stiffness(track.EI, track.mass_per_length, [w], ell)[0]
                 for ell in set(lengths)}
        t = Triplets()
        add, spring = t.add, t.spring
        for e in range(nn - 1):
            Ke = spans[lengths[e]]
            for r in range(4):
                for c in range(4):
                    add(2 * e + r, 2 * e + c, Ke[r, c])
        kp = track.k_p + 1j * w * track.d_p
        kb = track.k_b + 1j * w * track.d_b
        kf = params.k_f + 1j * w * params.d_f - w**2 * params.m_f
        kc = params.k_c + 1j * w * params.d_c
        found = []
        for s, node in enumerate(sleepers):
            sl, fo = 2 * nn + 2 * s, 2 * nn + 2 * s + 1
            spring(2 * node, sl, kp)
            spring(sl, fo, kb)
            add(sl, sl, -(w**2) * track.m_s)
            add(fo, fo, kf)
            found.append(fo)
        for a, b in itertools.pairwise(found):
            spring(a, b, kc)
        K = t.matrix(nd)
        load = 2 * int(np.argmin(np.abs(xs - offset)))
        rhs = np.zeros(nd, dtype=complex)
        rhs[load] = 1.0
        out.append(scipy.sparse.linalg.spsolve(K, rhs)[load])
    return np.array(out)


def test_floquet_equals_long_finite_track_and_length_does_not_matter():
    """Reference: a long finite track with free ends, built node by node. Its receptance
    converges with its length (the error falls by 10x or more from 21 to 81 sleepers and
    again to 161) to the Floquet result, within 1e-6 at 161 sleepers."""
    f = np.array([2.0, 45.0, 90.0, 160.0, 280.0])
    for pos, offset in (("sleeper", 0.0), ("midspan", TRACK.spacing / 2)):
        floq = track_receptance(TRACK, Foundation("clm", TABLE1), f, positions=(pos,))
        errs = []
        for cells in (10, 40, 80):
            fin = finite_track_receptance(TRACK, TABLE1, f, cells, offset)
            errs.append(np.max(np.abs(fin / floq.point[pos] - 1)))
        assert errs[1] < errs[0] / 10 or errs[1] < 1e-9
        assert errs[2] < errs[1] / 10 or errs[2] < 1e-9
        assert errs[2] < 1e-6


def finite_track_on_compliance(track, spectra, freq_hz, cells):
    """Independent reference for ``halfspace``: a finite track of 2·cells+1 sleepers whose
    foundations are coupled pairwise through the dense Toeplitz compliance u_i = Σ_k X_{i−k} F_k
    (X_j = 0 beyond the spectra's n). Ballast force F = k_b*(s − u) on the soil, so the sleepers
    see the ground stiffness matrix k_b*(I + k_b* X)^{-1}. Load above the central sleeper;
    returns the rail displacement there per unit force [m/N]."""
    L = track.spacing
    ns = 2 * cells + 1
    idx = np.arange(ns)
    lag = idx[:, None] - idx[None, :]
    out = []
    for f in freq_hz:
        w = 2 * np.pi * f
        X = spectra.X[int(np.argmin(np.abs(spectra.freq_hz - f)))]
        Xm = np.where(np.abs(lag) <= spectra.n, X[np.clip(lag + spectra.n, 0, 2 * spectra.n)], 0)
        kb = track.k_b + 1j * w * track.d_b
        G = kb * np.linalg.inv(np.eye(ns) + kb * Xm)
        nd = 3 * ns
        K = np.zeros((nd, nd), dtype=complex)
        Ke = span_stiffness(track.EI, track.mass_per_length, [w], L)[0]
        for e in range(ns - 1):
            d = np.arange(2 * e, 2 * e + 4)
            K[np.ix_(d, d)] += Ke
        kp = track.k_p + 1j * w * track.d_p
        sl = 2 * ns + idx
        K[2 * idx, 2 * idx] += kp
        K[sl, sl] += kp - w**2 * track.m_s
        K[2 * idx, sl] -= kp
        K[sl, 2 * idx] -= kp
        K[np.ix_(sl, sl)] += G
        rhs = np.zeros(nd, dtype=complex)
        rhs[2 * cells] = 1.0
        out.append(np.linalg.solve(K, rhs)[2 * cells])
    return np.array(out)


def test_halfspace_equals_finite_track_on_dense_soil_compliance():
    """Reference: the literal formulation of the half-space foundation, every pair of
    foundations coupled through X_{i−j} on a long finite track (161 sleepers). The soil here is
    not a CLM chain: X_j is the sum of the compliances of two different chains in series, so the
    Floquet compliance is not of the form 1/P(θ). Agreement within 1e-6."""
    f = np.array([3.0, 40.0, 85.0, 150.0, 270.0])
    softer = CLMParameters(m_f=230.0, k_f=12.0e6, d_f=35.0e3, k_c=3.0e6, d_c=-2.0e3)
    j = np.arange(-30, 31)
    X = (infinite_chain_compliance(TABLE1, 2 * np.pi * f, j)
         + infinite_chain_compliance(softer, 2 * np.pi * f, j))
    spectra = Spectra(f, j, X, TRACK.spacing, source="two chains")
    floq = track_receptance(TRACK, Foundation("halfspace", spectra=spectra), f,
                            positions=("sleeper",))
    fin = finite_track_on_compliance(TRACK, spectra, f, cells=80)
    np.testing.assert_allclose(fin, floq.point["sleeper"], rtol=1e-6)


def test_floquet_points_convergence():
    """Reference: the trapezoid rule with N phases is a ring of N cells, so its error is the
    response N sleepers away and falls geometrically. The N-point results must approach the
    512-point one at least 10x faster with each doubling from 32 to 128 phases (as long as the
    error is above round-off), and the adaptive default agrees with 512 phases to 1e-8."""
    for fd in (Foundation("winkler"), Foundation("clm", TABLE1)):
        ref = track_receptance(TRACK, fd, FREQ, n_theta=512)
        errs = []
        for n in (32, 64, 128):
            r = track_receptance(TRACK, fd, FREQ, n_theta=n)
            errs.append(max(np.max(np.abs(r.point[p] / ref.point[p] - 1)) for p in r.point))
        for a, b in itertools.pairwise(errs):
            assert b < a / 10 or b < 1e-12
        auto = track_receptance(TRACK, fd, FREQ)
        for p in auto.point:
            np.testing.assert_allclose(auto.point[p], ref.point[p], rtol=1e-8)


def test_transfer_receptances_symmetry_and_limits():
    """References: symmetry of the track about the load (a load above sleeper 0 moves sleepers j
    and −j alike; a load at mid-span moves sleepers 0 and 1 alike), the ground of the Winkler
    track does not move, and the rail transfer receptance at j = 0 of a load above sleeper 0 is
    the point receptance."""
    for fd in (Foundation("winkler"), Foundation("clm", TABLE1)):
        r = track_receptance(TRACK, fd, FREQ[::10], n_transfer=4)
        mid = r.j.size // 2
        for comp in ("rail", "sleeper", "ground"):
            H = getattr(r, comp)
            np.testing.assert_allclose(H["sleeper"], H["sleeper"][:, ::-1], rtol=1e-9,
                                       atol=1e-20)
            np.testing.assert_allclose(H["midspan"][:, mid], H["midspan"][:, mid + 1],
                                       rtol=1e-9, atol=1e-20)
        np.testing.assert_allclose(r.rail["sleeper"][:, mid], r.point["sleeper"], rtol=1e-12)
        if fd.kind == "winkler":
            assert np.all(r.ground["sleeper"] == 0)
        else:
            assert np.all(np.abs(r.ground["sleeper"]) > 0)


# --- deviation summary -------------------------------------------------------------------------


def test_deviation_summary_by_hand():
    """Reference: hand values on a made-up pair of curves: a constant 10 % error below 100 Hz and
    20 % above gives RMS = max = 0.1 and 0.2; the first peak is where the curve turns down."""
    from clmfit.track.receptance import TrackReceptance

    f = np.arange(1.0, 301.0)
    ref_mag = 1.0 / (1 + ((f - 50) / 10) ** 2)
    other = ref_mag * np.where(f <= 100, 1.1, 0.8)

    def res(name, a):
        return TrackReceptance(f, name, {"sleeper": a + 0j}, {}, {}, {}, np.arange(1), {}, 32,
                               TRACK)

    s = deviation_summary([res("halfspace", ref_mag), res("clm", other)])
    low, high = s.rows
    assert low.band_hz == (1.0, 100.0) and low.n_frequencies == 100
    assert high.n_frequencies == 200
    assert low.rms_rel == pytest.approx(0.1) and low.max_rel == pytest.approx(0.1)
    assert high.rms_rel == pytest.approx(0.2) and high.max_rel == pytest.approx(0.2)
    assert low.first_peak_hz == 50.0 and low.reference_first_peak_hz == 50.0
    assert np.isnan(first_peak(f, f))  # monotonic: no peak
    assert "clm" in s.table() and json.dumps(s.to_dict())


# --- command line ------------------------------------------------------------------------------


@pytest.fixture
def soil_file(tmp_path):
    path = tmp_path / "spectra.csv"
    write_spectra(path, chain_spectra(TABLE1, np.arange(1.0, 301.0), n=30))
    return path


def test_cli_all_four_foundations(tmp_path, soil_file, capsys):
    out, png, tr = tmp_path / "rec.csv", tmp_path / "rec.png", tmp_path / "tr.csv"
    code = main(["receptance", "--soil", str(soil_file), "-o", str(out), "--plot", str(png),
                 "--transfer", str(tr), "--transfer-n", "2", "--df", "2"])
    assert code == 0
    text = capsys.readouterr().out
    assert "deviation of |receptance| from halfspace" in text
    text_lines = out.read_text().splitlines()
    assert text_lines[0].startswith("# provenance: {")
    lines = table_lines(out.read_text())
    assert lines[0] == "freq_hz,foundation,position,re,im,mag,phase_deg"
    assert len(lines) == 1 + 150 * 4 * 2
    rows = [ln.split(",") for ln in lines[1:]]
    assert {r[1] for r in rows} == {"winkler", "lysmer", "clm", "halfspace"}
    assert {r[2] for r in rows} == {"sleeper", "midspan"}
    for r in rows[:5]:
        re_, im_, mag, ph = map(float, r[3:])
        assert mag == pytest.approx(np.hypot(re_, im_), rel=1e-8)
        assert ph == pytest.approx(np.degrees(np.arctan2(im_, re_)), abs=1e-5)
    summary = json.loads((tmp_path / "rec_summary.json").read_text())
    assert summary["reference"] == "halfspace"
    # calibrated on exact chain spectra, the CLM is the half-space to the fit's accuracy
    clm_rows = [r for r in summary["rows"] if r["foundation"] == "clm"]
    assert max(r["max_rel"] for r in clm_rows) < 1e-4
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert table_lines(tr.read_text())[0] == "freq_hz,foundation,position,component,j,x_m,re,im"


def test_cli_params_json_one_foundation(tmp_path, capsys):
    params = tmp_path / "params.json"
    params.write_text(json.dumps({"parameters": TABLE1.as_dict(), "fit": {"model": "clm"}}))
    out = tmp_path / "r.csv"
    code = main(["receptance", "--params", str(params), "--foundation", "clm", "--fmax", "300",
                 "-o", str(out)])
    assert code == 0
    rows = table_lines(out.read_text())[1:]
    assert len(rows) == 600 and all(r.split(",")[1] == "clm" for r in rows)
    # the CSV holds the library's numbers
    direct = track_receptance(TRACK, Foundation("clm", TABLE1), [300.0])
    last = next(r for r in rows if r.startswith("300,clm,midspan")).split(",")
    assert complex(float(last[3]), float(last[4])) == pytest.approx(direct.point["midspan"][0],
                                                                    rel=1e-8)


def test_cli_track_file_overrides(tmp_path):
    track = tmp_path / "track.json"
    track.write_text(json.dumps({"k_p": 300e6, "spacing": 0.65}))
    assert load_track(track).k_p == 300e6
    out = tmp_path / "r.csv"
    assert main(["receptance", "--track", str(track), "--fmax", "5", "-o", str(out)]) == 0
    direct = track_receptance(load_track(track), Foundation("winkler"), [1.0])
    first = table_lines(out.read_text())[1].split(",")
    assert float(first[5]) == pytest.approx(abs(direct.point["sleeper"][0]), rel=1e-8)


@pytest.mark.parametrize("case", [
    "pitch", "negative_stiffness", "unknown_key", "wrong_units", "unstable_clm",
    "halfspace_without_soil", "bad_foundation",
])
def test_cli_bad_input_one_line_exit_2(tmp_path, capsys, case):
    argv = ["receptance", "--fmax", "20"]
    if case == "pitch":
        path = tmp_path / "s.csv"
        write_spectra(path, chain_spectra(TABLE1, np.arange(1.0, 21.0), n=5, spacing=0.5))
        argv += ["--soil", str(path)]
        expect = "pitch"
    elif case in ("negative_stiffness", "unknown_key", "wrong_units"):
        content = {"negative_stiffness": {"k_b": -6e7}, "unknown_key": {"kb": 6e7},
                   "wrong_units": {"E_r": 210}}[case]
        path = tmp_path / "t.json"
        path.write_text(json.dumps(content))
        argv += ["--track", str(path)]
        expect = {"negative_stiffness": "k_b", "unknown_key": "unknown key",
                  "wrong_units": "SI units"}[case]
    elif case == "unstable_clm":
        path = tmp_path / "p.json"
        path.write_text(json.dumps({"parameters": {**TABLE1.as_dict(), "k_c": -20e6}}))
        argv += ["--params", str(path)]
        expect = "unstable"
    elif case == "halfspace_without_soil":
        argv += ["--foundation", "halfspace"]
        expect = "--soil"
    else:
        argv += ["--foundation", "rigid"]
        expect = "expected one or more"
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and expect in err


def test_library_rejects_unstable_foundation_and_bad_offset():
    with pytest.raises(InputError, match="unstable"):
        Foundation("clm", replace(TABLE1, k_f=-1.0))
    with pytest.raises(InputError, match="offset"):
        track_receptance(TRACK, Foundation("winkler"), [10.0], positions=(0.7,))


def test_halfspace_spectra_on_another_frequency_grid():
    """Reference: the chain spectra on the receptance grid itself. Spectra given every 0.5 Hz and
    interpolated linearly to quarter points must agree within 1e-4 (the interpolation error
    h²/8·|X″| of a smooth X_j over h = 0.5 Hz is about 2e-5 here) and say that they were
    interpolated; frequencies outside the spectra's range are an error."""
    f = np.arange(10.0, 60.0) + 0.25
    exact = track_receptance(TRACK, Foundation("halfspace", spectra=chain_spectra(TABLE1, f, 20)),
                             f)
    coarse = chain_spectra(TABLE1, np.arange(9.0, 62.0, 0.5), 20)
    interp = track_receptance(TRACK, Foundation("halfspace", spectra=coarse), f)
    assert any("interpolated" in n for n in interp.notes)
    assert not any("interpolated" in n for n in exact.notes)
    for p in exact.point:
        np.testing.assert_allclose(interp.point[p], exact.point[p], rtol=1e-4)
    with pytest.raises(InputError, match="cover"):
        track_receptance(TRACK, Foundation("halfspace", spectra=coarse), [5.0, 20.0])


def test_cli_params_from_calibrate_json_files(tmp_path, soil_file, capsys):
    """End to end: clmfit calibrate writes the CLM and Lysmer JSONs, clmfit receptance reads
    both; the receptances equal those of the library with the fitted parameters."""
    cj, lj = tmp_path / "clm.json", tmp_path / "lys.json"
    assert main(["calibrate", str(soil_file), "--json", str(cj), "--lysmer-json", str(lj)]) == 0
    out = tmp_path / "r.csv"
    assert main(["receptance", "--params", str(cj), "--params", str(lj), "--fmin", "50",
                 "--fmax", "50", "-o", str(out)]) == 0
    rows = {tuple(r.split(",")[1:3]): r.split(",") for r in table_lines(out.read_text())[1:]}
    assert {k[0] for k in rows} == {"winkler", "lysmer", "clm"}
    lys = CLMParameters.from_dict(json.loads(lj.read_text())["parameters"])
    direct = track_receptance(TRACK, Foundation("lysmer", lys), [50.0])
    got = rows[("lysmer", "sleeper")]
    assert complex(float(got[3]), float(got[4])) == pytest.approx(direct.point["sleeper"][0],
                                                                  rel=1e-8)


DATASETS = Path(__file__).resolve().parents[1] / "datasets"


@pytest.mark.parametrize("name", ["table1_soil.csv", "layered_soft_over_stiff.csv"])
def test_solver_soils_clm_closer_to_halfspace_than_lysmer_and_winkler(name):
    """Reference: the half-space receptance of the soil solver's spectra (docs/receptance.md).
    The ordering of the three models below 100 Hz (RMS relative error of |α| above a sleeper)
    is the claim under test: CLM < Lysmer < Winkler. It holds on both soils; on the layered
    one only by a small margin (12.5 % against 17.7 %), see the docs for why."""
    from clmfit.io import read_spectra
    from clmfit.track.foundations import foundations_from_spectra

    spectra = read_spectra(DATASETS / name)
    foundations, _ = foundations_from_spectra(spectra)
    f = np.arange(1.0, 101.0)
    results = [track_receptance(TRACK, fd, f, positions=("sleeper",))
               for fd in foundations.values()]
    rms = {r.foundation: r.rms_rel for r in deviation_summary(results).rows}
    assert rms["clm"] < rms["lysmer"] < rms["winkler"]


@pytest.mark.parametrize(("kwargs", "field", "words"), [
    ({"max_theta": 2**24}, "max_theta", "max_theta = 16777216: expected an integer from 2 to 8192"),
    ({"max_theta": 64.5}, "max_theta", "max_theta = 64.5"),
    ({"n_transfer": 10**6}, "n_transfer", "expected 0 to 1000"),
])
def test_the_api_checks_every_size_before_any_work(kwargs, field, words):
    """track_receptance(max_theta=2**24) once ran to phases of gigabytes; the API now makes
    the command line's checks (and ``max_theta`` its own) before any work."""
    with pytest.raises(InputError, match=re.escape(words)) as err:
        track_receptance(TRACK, Foundation("winkler"), FREQ, **kwargs)
    assert err.value.field == field


def test_the_api_refuses_a_run_estimated_beyond_the_limits():
    with pytest.raises(InputError, match="expected at most 1800 s") as err:
        track_receptance(TRACK, Foundation("winkler"), np.linspace(1, 100, 90_000),
                         n_theta=8192)
    assert err.value.field is None

"""The Timoshenko rail (:mod:`clmfit.track.timoshenko`), against Timoshenko beam theory.

References: the simply supported Timoshenko beam's frequency equation (Timoshenko 1921),
    EI k⁴ − ρA ω² − ρI (1 + E/(κG)) k² ω² + (ρI ρA/(κGA)) ω⁴ = 0,  k = π/L,
which gives the pinned–pinned frequency of a bay; the static cantilever deflection
PL³/(3EI) + PL/(κGA); and the Euler–Bernoulli limit κGA → ∞, ρI → 0.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import eigh

from clmfit.errors import InputError
from clmfit.run.fe import assemble_track
from clmfit.track import beam, timoshenko
from clmfit.track.foundations import Foundation
from clmfit.track.parameters import TrackParameters, load_track
from clmfit.track.receptance import track_receptance

RAIL = TrackParameters(rail_model="timoshenko")
EI, RHO_A, RHO_I, KGA = RAIL.EI, RAIL.mass_per_length, RAIL.rotary_inertia, RAIL.shear_stiffness


def pinned_pinned_hz(track: TrackParameters, span: float) -> float:
    """Lowest root of the simply supported Timoshenko frequency equation [Hz]."""
    k = np.pi / span
    a = track.rotary_inertia * track.mass_per_length / track.shear_stiffness
    b = -(track.mass_per_length + track.rotary_inertia * k**2
          * (1 + track.EI / (track.shear_stiffness * track.I_r / track.A_r)))
    c = track.EI * k**4
    return float(np.sqrt((-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)) / (2 * np.pi))


def test_pinned_pinned_reference_values():
    # UIC60, κ = 0.4: ~1070 Hz (issue 14); Euler–Bernoulli (κG → ∞, ρI → 0) 1424 Hz
    assert pinned_pinned_hz(RAIL, 0.6) == pytest.approx(1069.0, abs=1.0)
    eb = RAIL.EI * (np.pi / 0.6) ** 2 / np.sqrt(RAIL.EI * RAIL.mass_per_length) / (2 * np.pi)
    assert eb == pytest.approx(1424.3, abs=0.1)


def test_span_stiffness_tends_to_euler_bernoulli():
    w = 2 * np.pi * np.array([0.1, 1.0, 100.0, 1000.0, 3000.0])
    eb = beam.span_stiffness(EI, RHO_A, w, 0.6)
    stiff = timoshenko.span_stiffness(EI, RHO_A, 0.0, KGA * 1e10, w, 0.6)
    # the difference is the shear flexibility left, ~1e-10 of the stiffness (measured)
    for k in range(len(w)):
        assert np.abs(stiff[k] - eb[k]).max() <= 1e-8 * np.abs(eb[k]).max()


def test_static_cantilever_bends_and_shears():
    span, load = 0.6, 1e4
    for k in (timoshenko.span_stiffness(EI, RHO_A, RHO_I, KGA, [0.0], span)[0].real,
              timoshenko.element_matrices(EI, RHO_A, RHO_I,
                                          timoshenko.shear_parameter(EI, KGA, span), span)[0]):
        tip = np.linalg.solve(k[2:, 2:], [load, 0.0])  # clamped at x = 0, force at the tip
        assert tip[0] == pytest.approx(load * span**3 / (3 * EI) + load * span / KGA, rel=1e-10)


def test_span_pinned_pinned_frequency_is_timoshenkos():
    from scipy.optimize import brentq

    def det(f):  # both ends pinned: only the rotations are free
        k = timoshenko.span_stiffness(EI, RHO_A, RHO_I, KGA, [2 * np.pi * f], 0.6)[0]
        return np.linalg.det(k[np.ix_([1, 3], [1, 3])]).real

    assert brentq(det, 1000.0, 1150.0) == pytest.approx(pinned_pinned_hz(RAIL, 0.6), rel=1e-8)


def _pinned_span_hz(n_elements, phi_scale=1.0, rotary=RHO_I):
    """Lowest frequency of one 0.6 m span of ``n_elements`` library elements, ends pinned."""
    le = 0.6 / n_elements
    ke, me = timoshenko.element_matrices(EI, RHO_A, rotary,
                                         phi_scale * timoshenko.shear_parameter(EI, KGA, le), le)
    n = 2 * (n_elements + 1)
    K, M = np.zeros((n, n)), np.zeros((n, n))
    for e in range(n_elements):
        d = slice(2 * e, 2 * e + 4)
        K[d, d] += ke
        M[d, d] += me
    keep = [d for d in range(n) if d not in (0, n - 2)]  # w = 0 at both ends
    lam = eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True)[0]
    return float(np.sqrt(lam) / (2 * np.pi))


def test_fe_element_converges_to_the_pinned_pinned_frequency():
    ref = pinned_pinned_hz(RAIL, 0.6)
    errs = [abs(_pinned_span_hz(n) / ref - 1) for n in (2, 4, 8)]
    # second order in the element size (measured 4.1e-2, 1.0e-2, 2.5e-3)
    assert errs[2] < errs[1] / 3 and errs[1] < errs[0] / 3
    assert errs[2] < 3e-3
    # Φ = 0 and no rotary inertia: the Euler–Bernoulli element and its 1424 Hz
    assert _pinned_span_hz(8, 0.0, 0.0) == pytest.approx(1424.3, rel=1e-3)


@pytest.mark.parametrize("model, ref_hz", [("timoshenko", None), ("euler-bernoulli", 1424.3)])
def test_track_on_stiff_pads_peaks_at_the_pinned_pinned_frequency(model, ref_hz):
    track = replace(TrackParameters(), rail_model=model, k_p=1e11)
    ref = ref_hz or pinned_pinned_hz(track, track.spacing)
    f = np.arange(0.9, 1.1, 0.002) * ref
    alpha = np.abs(track_receptance(track, Foundation("winkler"), f,
                                    positions=("midspan",)).point["midspan"])
    assert f[np.argmax(alpha)] == pytest.approx(ref, rel=0.01)


def test_fe_track_receptance_converges_to_floquet_with_timoshenko_rail():
    from scipy.sparse.linalg import spsolve

    f = np.array([50.0, 400.0, 1000.0])
    floquet = track_receptance(RAIL, Foundation("winkler"), f, positions=("sleeper",)).point
    errs = []
    for per_bay in (8, 16):  # a 144 m track with free ends: their reflections are negligible
        fe = assemble_track(RAIL, "winkler", None, 241, per_bay)
        mid = fe.rail_w[per_bay * 120]
        rhs = np.zeros(fe.n_dof, dtype=complex)
        rhs[mid] = 1.0
        fe_alpha = [spsolve((fe.K - w**2 * fe.M + 1j * w * fe.C).tocsc(), rhs)[mid]
                    for w in 2 * np.pi * f]
        errs.append(np.abs(np.array(fe_alpha) / floquet["sleeper"] - 1))
    # second order in the element size (measured: 1.5e-3 → 3.9e-4 at 400 Hz, 9.8e-3 → 2.5e-3
    # at 1 kHz), the static end exact to 1e-6
    assert np.all(errs[1][1:] < errs[0][1:] / 3)
    assert errs[1].max() < 4e-3 and errs[1][0] < 1e-5


def test_rail_model_is_checked():
    assert load_track(overrides={"rail_model": "timoshenko"}).rail_model == "timoshenko"
    with pytest.raises(InputError, match="rail_model"):
        load_track(overrides={"rail_model": "rayleigh"})
    with pytest.raises(InputError, match="rail_model"):
        load_track(overrides={"rail_model": 3})


def test_vehicle_run_on_a_timoshenko_rail():
    from clmfit.run.integrate import integrate
    from clmfit.run.vehicle import VehicleParameters
    from clmfit.track.soil_scaling import TABLE1_MANUAL

    fe = assemble_track(RAIL, "clm", TABLE1_MANUAL, 31, 4)
    assert fe.phi == pytest.approx(timoshenko.shear_parameter(EI, KGA, 0.15))
    x_ref = fe.x_sleepers[15]
    # the FE track's statics against the Floquet receptance's (quasi-static: 0.01 Hz)
    static = fe.rail_deflection(fe.static_response(x_ref, 1.0), x_ref)
    floquet = track_receptance(RAIL, Foundation("clm", TABLE1_MANUAL), [0.01],
                               positions=("sleeper",)).point["sleeper"][0]
    assert static == pytest.approx(floquet.real, rel=1e-3)  # 18 m of track (measured 2e-5)
    methods = ("numpy", "compiled")
    runs = [integrate(fe, VehicleParameters(), 5 / 3.6, 1e-4, x_ref - 0.6, x_ref + 0.6, method=m)
            for m in methods]
    slow = runs[0]
    # at 5 km/h the run is the statics of the same track (the quasi-static check, 1 %)
    assert slow.max_rail_deflection == pytest.approx(slow.static_wheel_load * static, rel=0.01)
    for r in runs[1:]:
        assert np.abs(r.rail_ref - slow.rail_ref).max() <= 1e-10 * slow.rail_ref.max()


def test_cli_rail_option(tmp_path):
    import csv

    from conftest import table_lines

    from clmfit.cli import main

    out = tmp_path / "r.csv"
    assert main(["receptance", "--foundation", "winkler", "--rail", "timoshenko", "--fmin", "1000",
                 "--fmax", "1140", "-q", "-o", str(out)]) == 0
    with open(out) as fh:
        rows = csv.DictReader(table_lines(fh.read()))
        mid = [(float(r["freq_hz"]), float(r["mag"])) for r in rows
               if r["position"] == "midspan"]
    # the default track's pinned–pinned peak at mid-span: 1070 Hz (docs/receptance.md)
    assert max(mid, key=lambda p: p[1])[0] == pytest.approx(1070.0, abs=3.0)
    run = tmp_path / "run.json"
    assert main(["simulate", "--rail", "timoshenko", "--sleepers", "30", "-q", "--json",
                 str(run)]) == 0
    assert run.exists()


@pytest.mark.parametrize("command", ["receptance", "simulate", "report"])
def test_cli_bad_rail_is_one_line_and_exit_2(command, tmp_path, capsys):
    from clmfit.cli import main

    extra = ["--soil", "x.csv", "-o", str(tmp_path / "r")] if command == "report" else []
    assert main([command, "--rail", "rayleigh", *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--rail" in err and "timoshenko" in err

"""The damping of the vehicles' own modes, and the shipped trains' suspensions.

References: the damped 2-DOF bounce and pitch models of a symmetric car on held wheelsets
(the roots of det(M λ² + C λ + K), a quartic, computed here with numpy.roots) and the
one-mass oscillator of a bogie frame's pitch (ζ = c / (2 √(k J))); an undamped model, whose
modes are those of the real eigenproblem K φ = ω² M φ (scipy.linalg.eigh). The warning of a
lightly damped train: its printed ζ, frequency, 1/(ζω) and v/(ζω) against each other and
against the trailers' undamped eigenfrequencies.
"""

import json
import math
import re
import warnings

import numpy as np
import pytest
from numpy.polynomial import polynomial as P

from clmfit.cli import main
from clmfit.errors import ClmfitWarning
from clmfit.run.plausibility import LIGHT_DAMPING
from clmfit.run.train import load_train
from clmfit.run.train_files import SHIPPED, shipped_path
from clmfit.run.whole_vehicle import Bogie, CarBody, VehicleModel

# one symmetric car, whole-vehicle values (both rails)
M_C, J_C, M_B, J_B, M_W = 40e3, 1.6e6, 3e3, 2e3, 1.8e3
K1, D1, K2, D2 = 2.4e6, 20e3, 0.7e6, 40e3
L, A = 18.0, 1.5  # bogie distance, half wheelbase [m]


def _car(d1=D1, d2=D2):
    bogies = tuple(Bogie(4.0 + s, M_B, J_B, (-A, A), M_W, K1, d1, K2, d2) for s in (0.0, L))
    return VehicleModel((CarBody("car", M_C, J_C, 4.0 + L / 2, (0, 1)),), bogies)


def _quartic_modes(m, c, k):
    """(frequency [Hz], ζ) of the 2-DOF m λ² + c λ + k from its characteristic quartic."""
    def entry(i, j):
        return [k[i][j], c[i][j], m[i][j]]  # coefficients in λ, lowest first

    det = P.polysub(P.polymul(entry(0, 0), entry(1, 1)), P.polymul(entry(0, 1), entry(1, 0)))
    roots = np.roots(det[::-1])
    return [(abs(r) / (2 * math.pi), -r.real / abs(r)) for r in roots if r.imag > 0]


def test_damped_modes_of_a_car_against_the_two_mass_quartics():
    half = L / 2
    bounce = _quartic_modes([[M_C, 0], [0, 2 * M_B]],
                            [[2 * D2, -2 * D2], [-2 * D2, 2 * D2 + 4 * D1]],
                            [[2 * K2, -2 * K2], [-2 * K2, 2 * K2 + 4 * K1]])
    pitch = _quartic_modes([[J_C, 0], [0, 2 * M_B]],
                           [[2 * D2 * half**2, -2 * D2 * half], [-2 * D2 * half, 2 * D2 + 4 * D1]],
                           [[2 * K2 * half**2, -2 * K2 * half], [-2 * K2 * half, 2 * K2 + 4 * K1]])
    k_p, c_p = 2 * K1 * A**2, 2 * D1 * A**2  # a frame's own pitch on its two wheelsets
    frame = (math.sqrt(k_p / J_B) / (2 * math.pi), c_p / (2 * math.sqrt(k_p * J_B)))
    expected = sorted([*bounce, *pitch, frame, frame])
    modes = _car().damped_modes()
    assert len(modes) == 6
    np.testing.assert_allclose([(f, z) for _, _, f, z in modes], expected, rtol=1e-8)
    body = {kind: z for kind, _, _, z in modes[:2]}
    low = sorted([bounce[0] if bounce[0][0] < bounce[1][0] else bounce[1],
                  pitch[0] if pitch[0][0] < pitch[1][0] else pitch[1]])
    assert body == {"body bounce": pytest.approx(low[0][1], rel=1e-8),
                    "body pitch": pytest.approx(low[1][1], rel=1e-8)}
    assert {who for _, who, _, _ in modes} == {"vehicle 1 (car)", "the bogie of vehicle 1 (car)"}


def test_an_undamped_car_has_the_undamped_modes_and_no_damping():
    car = _car(d1=0.0, d2=0.0)
    modes = car.damped_modes()
    np.testing.assert_allclose([f for _, _, f, _ in modes],
                               sorted(f for _, f in car.eigenfrequencies()), rtol=1e-9)
    assert max(z for *_, z in modes) < 1e-9


def test_the_thalys_trailers_have_the_end_trailers_secondary_damping_per_body_end():
    t = load_train("thalys")
    bogies = {(g.k_2, g.d_2) for g in t.model.bogies}
    # every trailer body end 20 kNs/m (the source's EC1): 20 on an outer bogie, 40 on a Jacobs
    assert bogies == {(3.26e6, 90e3), (0.58e6, 20e3), (1.16e6, 40e3)}
    modes = t.model.damped_modes()
    trailers = [z for kind, who, _, z in modes if kind.startswith("body") and "trailer" in who]
    power = [z for kind, who, _, z in modes if kind.startswith("body") and "power" in who]
    assert len(trailers) == 16 and len(power) == 4
    # a secondary suspension's body modes: ζ about 0.1, as the power cars' (0.08 to 0.12)
    assert 0.05 < min(trailers) and max(trailers) < 0.25
    assert min(power) == pytest.approx(0.080, abs=0.001)


def _file(tmp_path, name, change, cars=None):
    doc = json.loads(shipped_path(name).read_text())
    for bogie, values in change.items():
        doc["bogies"][bogie].update(values)
    if cars is not None:
        doc["vehicles"] = doc["vehicles"][:cars]
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(doc))
    return path


WARNING = re.compile(r"(body|bogie) (bounce|pitch) at ([\d.]+) Hz has a damping ratio "
                     r"ζ = ([\d.e-]+), below ([\d.]+): once excited it rings for 1/\(ζω\) = "
                     r"([\d.e+]+) s, v/\(ζω\) = ([\d.e+]+) km at 100 km/h")


def test_a_train_without_secondary_dampers_warns_naming_its_file_vehicle_and_mode(tmp_path):
    path = _file(tmp_path, "thalys", {"trailer end": {"d_2": 0}, "jacobs": {"d_2": 0}})
    with pytest.warns(ClmfitWarning) as caught:
        t = load_train(str(path))
    assert len(caught) == 1
    text = str(caught[0].message)
    assert text.startswith(f"{path}: vehicle ") and "trailer" in text.split(":")[1]
    kind, _, hz, zeta, limit, seconds, km = WARNING.search(text).groups()
    hz, zeta, seconds, km = float(hz), float(zeta), float(seconds), float(km)
    assert kind == "body" and float(limit) == LIGHT_DAMPING and 0 < zeta < LIGHT_DAMPING
    # a trailer body's undamped frequency (the real eigenproblem): 0.75 to 1.8 Hz
    bodies = [f for k, f in t.model.eigenfrequencies() if k.startswith("body")]
    assert min(bodies) - 0.01 <= hz <= max(bodies) + 0.01
    # 1/(ζω) and v/(ζω) at 100 km/h from the printed ζ and f, to their 2 and 3 digits
    assert seconds == pytest.approx(1 / (zeta * 2 * math.pi * hz), rel=0.03)
    assert km == pytest.approx(seconds * 100 / 3.6 / 1e3, rel=0.01)
    assert "16 of the train's 46 body and bogie modes are below 0.01" in text


def test_an_undamped_car_warns_that_its_modes_never_decay(tmp_path):
    path = _file(tmp_path, "metro", {"metro": {"d_1": 0, "d_2": 0}}, cars=1)
    with pytest.warns(ClmfitWarning, match=r"ζ = 0, below 0.01: once excited it never decays"):
        load_train(str(path))


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_the_shipped_trains_read_without_a_damping_warning(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        t = load_train(name)
    assert min(z for *_, z in t.model.damped_modes()) >= LIGHT_DAMPING


def test_simulate_warns_in_one_line_and_runs(tmp_path, capsys):
    path = _file(tmp_path, "metro", {"metro": {"d_2": 0}}, cars=1)
    out = tmp_path / "run.json"
    code = main(["simulate", "--train", str(path), "--speed", "80", "--foundation", "winkler",
                 "--json", str(out)])  # main() records the warnings and prints them
    assert code == 0 and out.exists()
    lines = [line for line in capsys.readouterr().err.splitlines() if "warning" in line]
    assert len(lines) == 1 and f"{path}: vehicle 1 (metro car): body" in lines[0]

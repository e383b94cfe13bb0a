"""The orchestration layer (clmfit.studies) and the thin CLI on top of it."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import table_lines

from clmfit.cli import main

ROOT = Path(__file__).resolve().parents[1]
CLI = ROOT / "clmfit" / "cli"
#: A short, cheap run: 30 sleepers, two foundations on the paper's Table 1.
SHORT = ["--sleepers", "30", "--compare", "lysmer,clm"]
#: CLI-to-CLI imports still waiting for their move (train prints the sensitivities through
#: cli/sensitivity.report_sensitivity until that function leaves the CLI).
PENDING = {("train.py", "clmfit.cli.sensitivity")}


def _timeless(text: str) -> list[str]:
    """Printed lines without the wall-time line of each case (it differs from run to run)."""
    return [line for line in text.splitlines() if " simulated in " not in line]


def test_simulate_gives_the_numbers_and_the_lines_of_the_cli(tmp_path, capsys):
    from clmfit.studies import simulate

    js = tmp_path / "run.json"
    assert main(["simulate", *SHORT, "--json", str(js)]) == 0
    printed = capsys.readouterr().out
    run = simulate(foundations=("lysmer", "clm"), n_sleepers=30)
    data = json.loads(js.read_text())
    mine = run.summary()
    for key in ("dt_s", "static_wheel_load_n", "max_rail_deflection_down_m",
                "max_contact_force_n"):
        assert mine[key] == pytest.approx(data[key], rel=1e-12)
    assert mine["comparison"] == data["comparison"]  # the same code: to the last digit
    assert [c["soil_note"] for c in mine["cases"]] == [c["soil_note"] for c in data["cases"]]
    cli_lines = [line for line in printed.splitlines() if not line.startswith("clmfit ")]
    assert _timeless(str(run)) == _timeless("\n".join(cli_lines))
    assert len(repr(run)) < 200 and "array" not in repr(run)
    assert "<table>" in run._repr_html_()
    run.save_json(tmp_path / "again.json")
    assert json.loads((tmp_path / "again.json").read_text())["comparison"] == data["comparison"]


def test_vehicle_run_plots_and_saves(tmp_path):
    from matplotlib.figure import Figure

    from clmfit.io.simulation_files import CSV_COLUMNS
    from clmfit.studies import simulate

    run = simulate(n_sleepers=30, speed_kmh=400)
    assert isinstance(run.plot(), Figure)
    ax = Figure().subplots()
    assert run.plot(ax=ax) is ax.figure and ax.lines
    run.save(tmp_path / "run.csv")
    assert table_lines((tmp_path / "run.csv").read_text())[0].split(",") == list(CSV_COLUMNS)


def test_simulate_takes_a_calibration_result_and_refuses_an_unknown_foundation():
    from clmfit.errors import InputError
    from clmfit.io import read_spectra
    from clmfit.studies import calibration_study, simulate

    cal = calibration_study(read_spectra(ROOT / "datasets" / "table1_soil.csv"))
    assert cal.parameters["clm"] == cal.clm.parameters
    with pytest.raises(InputError, match="foundation 'rigid'"):
        simulate(cal.clm, foundations="rigid")


def test_report_study_returns_typed_results():
    from clmfit.fit import CalibrationResult
    from clmfit.io import read_spectra
    from clmfit.run.vehicle_run import VehicleRun
    from clmfit.studies import ReceptanceStudy, SimulationStudy
    from clmfit.studies.report import ReportInputs, report_study
    from clmfit.track.parameters import TrackParameters

    stages = []
    spectra = read_spectra(ROOT / "datasets" / "table1_soil.csv")
    out = report_study(TrackParameters(), spectra=spectra, freq_hz=np.arange(1.0, 40.0, 3.0),
                       n_sleepers=30, stage=stages.append)
    assert isinstance(out, ReportInputs)
    kinds = [type(r) for r in out.results]
    assert kinds == [CalibrationResult, CalibrationResult, ReceptanceStudy, SimulationStudy]
    assert isinstance(out.results[-1].run, VehicleRun)
    assert {"calibration", "receptance", "vehicle runs"} <= set(out.timings)
    assert stages[0].startswith("calibrating the CLM")
    rec = out.results[2]
    assert "deviation of |receptance| from halfspace" in str(rec)
    assert "array" not in repr(rec) and "array" not in repr(rec.results[0])
    text = str(rec.results[0])
    assert "winkler" in text and "m/N" in text and "<table>" in rec.results[0]._repr_html_()


def _run_functions():
    for path in sorted(CLI.glob("*.py")):
        tree = ast.parse(path.read_text())
        for node in tree.body:
            if isinstance(node, ast.FunctionDef) and node.name == "run":
                yield path.name, node


def test_no_cli_module_imports_another_command():
    found = set()
    for path in sorted(CLI.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            for name in names:
                parts = name.split(".")
                if parts[:2] == ["clmfit", "cli"] and len(parts) > 2 and \
                        not parts[2].startswith("_") and name.count(".") == 2:
                    if (CLI / f"{parts[2]}.py").exists():
                        found.add((path.name, name))
    assert found <= PENDING, found - PENDING


@pytest.mark.parametrize("name", ["simulate.py", "report.py", "receptance.py"])
def test_cli_run_functions_are_short(name):
    lengths = {n: f.end_lineno - f.lineno + 1 for n, f in _run_functions()}
    assert lengths[name] < 45

"""The orchestration layer (studies): each stage of the chain for one soil as a result object.

Each function runs one stage on plain inputs and returns a frozen dataclass holding the results
and what produced them (inputs, settings, notes), so :mod:`clmfit.report` can render it without
recomputing anything; the command line calls these and only parses, prints and writes.

- :func:`calibration_study`: the CLM and Lysmer's analogue fitted on one band of the spectra
  (:class:`CalibrationStudy`, :mod:`clmfit.studies.calibration`);
- :func:`receptance_study`: rail receptance on several foundations, with the deviation from the
  half-space when it is one of them (:class:`ReceptanceStudy`, :mod:`clmfit.studies.receptance`);
- :func:`simulate`: the library entry of ``clmfit simulate`` (a
  :class:`clmfit.run.vehicle_run.VehicleRun`), and :func:`simulation_study`, the report's
  runs on Lysmer and CLM foundations (:class:`SimulationStudy`, :mod:`clmfit.studies.simulation`);
- :func:`network_study`: the networks' prediction next to a direct calibration of the soil's own
  spectra, for a homogeneous soil (:class:`NetworkStudy`), and :func:`sensitivity_study`, the
  networks' normalised sensitivities (:class:`SensitivityStudy`, :mod:`clmfit.studies.networks`);
- :func:`report_study`: every stage of ``clmfit report`` in order, timed
  (:class:`ReportInputs`, :mod:`clmfit.studies.report`).

A calibration JSON is read as a result by :func:`clmfit.io.calibration_json.load_calibration`.
"""

from clmfit.studies.calibration import CalibrationStudy, calibration_study
from clmfit.studies.networks import (
    SOIL_KEYS,
    NetworkStudy,
    SensitivityStudy,
    geometry_differences,
    homogeneous_soil,
    network_study,
    sensitivity_study,
)
from clmfit.studies.receptance import ReceptanceStudy, receptance_study
from clmfit.studies.report import ReportInputs, report_study, simulation_cost_s
from clmfit.studies.simulation import (
    FOUNDATION_NAMES,
    SIM_CLEARANCE_M,
    SIM_ELEMENTS_PER_BAY,
    SIM_SLEEPERS,
    SIM_SPEED_KMH,
    SimulationStudy,
    simulate,
    simulation_study,
)

__all__ = [
    "FOUNDATION_NAMES", "SIM_CLEARANCE_M", "SIM_ELEMENTS_PER_BAY", "SIM_SLEEPERS",
    "SIM_SPEED_KMH", "SOIL_KEYS", "CalibrationStudy", "NetworkStudy", "ReceptanceStudy",
    "ReportInputs", "SensitivityStudy", "SimulationStudy", "calibration_study",
    "geometry_differences", "homogeneous_soil", "network_study", "receptance_study",
    "report_study", "sensitivity_study", "simulate", "simulation_cost_s", "simulation_study",
]

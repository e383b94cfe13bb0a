"""The paper's single-axle vehicle at 300 km/h over a short track on the CLM foundation.

The CLM set is the paper's Table 1 (the default of ``clmfit.simulate``; pass a
``CalibrationResult`` for another soil). 30 sleepers (17.4 m) leave the run 6 m clear of both
rail ends and the reference sleeper 3 m past its start; the run takes a tenth of a second. Usage:
``python docs/examples/vehicle_run.py [OUTPUT_FOLDER]``.
"""

from _output import output_folder

import clmfit

out = output_folder()

run = clmfit.simulate(speed_kmh=300, n_sleepers=30)
print(run)  # time step, track, peaks, cost

result = run.results[0]
print(f"max rail deflection = {result.max_rail_deflection:.8g} m")
print(f"static deflection = {result.static_deflection:.8g} m")
print(f"dynamic amplification = {result.amplification:.6g}")

run.save(out / "run.csv")  # time histories
run.save(out / "run.json")  # summary
run.plot().savefig(out / "run.png", dpi=80)
for name in ("run.csv", "run.json", "run.png"):
    print("wrote", out / name)

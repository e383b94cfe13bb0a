"""Whole vehicles: the shipped trains' own modes, and one ICE car run over the CLM track.

Each shipped train (``thalys``, ``ice``, ``freight``, ``metro``) is car bodies and bogie
frames that bounce and pitch on their suspensions; the Thalys is articulated. One car of the
ICE (its first body and its two bogies) runs at 200 km/h; one rail carries half of it. Usage:
``python docs/examples/whole_vehicles.py [OUTPUT_FOLDER]``.
"""

from _output import output_folder

import clmfit

out = output_folder()
for name in ("thalys", "ice", "freight", "metro"):
    print(clmfit.load_train(name).model)  # bodies, bogies, the modes' frequency ranges

ice = clmfit.load_train("ice").model
car = clmfit.VehicleModel(ice.bodies[:1], ice.bogies[:2])
train = clmfit.Train.of_vehicles(car, "the first ICE car", "datasets of clmfit: ice")
print(f"car weight = {train.total_load_n:.8g} N")
print(f"body bounce = {car.mode_ranges()['body bounce'][0]:.8g} Hz")
kind, who, hz, zeta = min(car.damped_modes(), key=lambda mode: mode[3])
print(f"least damped mode: {kind} of {who} at {hz:.4g} Hz, damping ratio {zeta:.3g}")

run = clmfit.simulate(train=train, speed_kmh=200)
print(run)
print(f"max contact force = {run.summary()['max_contact_force_all_axles_n']:.8g} N")
run.save(out / "car.json")
run.plot().savefig(out / "car.png", dpi=80)
for name in ("car.json", "car.png"):
    print("wrote", out / name)

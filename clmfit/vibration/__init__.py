"""Ground vibration in the free field: soil forces → transfer functions → velocities.

``ground_vibration(forces, transfer, receivers)`` superposes every foundation's force
(:class:`SoilForces`) through the transfer functions of :func:`clmfit.soil.transfer
.transfer_functions`, and measures the result (PPV, running RMS, one-third octaves).
"""

from clmfit.run.forces import SoilForces, load_forces
from clmfit.vibration.receivers import default_receivers
from clmfit.vibration.response import GroundVibration, ground_vibration

__all__ = ["GroundVibration", "SoilForces", "default_receivers", "ground_vibration",
           "load_forces"]

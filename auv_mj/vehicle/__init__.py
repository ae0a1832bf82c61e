"""The vehicle layer: parameters, frames, hydrodynamic forces, and the asset folder of a vehicle.

``auv_mj.vehicle.load(NAME | PATH)`` returns a :class:`Vehicle` (see :mod:`auv_mj.vehicle.loader`).
"""

from auv_mj.vehicle.loader import DEFAULT_VEHICLE, Vehicle, load, shipped_vehicles

__all__ = ["DEFAULT_VEHICLE", "Vehicle", "load", "shipped_vehicles"]

"""Vehicle dynamics: frames and quaternions, vehicle files, the Fossen model."""

from auv_dynamics.model import FossenModel, State, StateError, make_state
from auv_dynamics.vehicle import Thruster, Vehicle, VehicleFileError, load_vehicle, shipped_vehicles

__all__ = [
    "FossenModel",
    "State",
    "StateError",
    "Thruster",
    "Vehicle",
    "VehicleFileError",
    "load_vehicle",
    "make_state",
    "shipped_vehicles",
]

"""Thrusters: configuration matrix from geometry, saturation-aware allocation, thruster dynamics.

Math only (numpy/scipy); the ROS adapter is :mod:`auv_thrusters.allocator_node`.
"""

from auv_thrusters.allocation import DEFAULT_PRIORITY, Allocation, AllocationError, Allocator
from auv_thrusters.configuration import (
    AXES,
    UnknownThrusterError,
    axis_capacity,
    condition_number,
    configuration_matrix,
    thrust_bounds,
    thruster_indices,
)
from auv_thrusters.dynamics import ThrusterDynamics, ThrusterDynamicsError, ThrusterMapError

__all__ = [
    "AXES",
    "DEFAULT_PRIORITY",
    "Allocation",
    "AllocationError",
    "Allocator",
    "ThrusterDynamics",
    "ThrusterDynamicsError",
    "ThrusterMapError",
    "UnknownThrusterError",
    "axis_capacity",
    "condition_number",
    "configuration_matrix",
    "thrust_bounds",
    "thruster_indices",
]

"""Smoothed step in depth and heading (paper 001's regulation test)."""

from __future__ import annotations

import math

import numpy as np

from auv_control.trajectories.base import Pose, make_pose, pose_from_yaw
from auv_control.trajectories.goto import Goto, goto
from auv_dynamics.vehicle import Vehicle


def step(start: Pose, vehicle: Vehicle, *, x: float | None = None, y: float | None = None,
         depth: float = 5.0, yaw_deg: float = 45.0, duration: float | None = None) -> Goto:
    """Move from rest at ``start`` to ``(x, y, depth)`` with heading ``yaw_deg``.

    Paper 001 commands a step ``z_d = 5`` m, ``psi_d = 45`` deg (and, in its
    second case, ``y_d = 3`` m as well). A raw step asks the controller for an
    infinite acceleration, so the step is shaped as a minimum-jerk goto whose
    duration is the shortest that keeps the body velocity and acceleration
    within ``vehicle.limits`` (:func:`~auv_control.trajectories.goto.minimum_duration`).
    ``x``/``y`` default to the start's (the step is then in depth and heading only).
    """
    start = make_pose(*start, name="step start")
    target = np.array([start.position[0] if x is None else float(x),
                       start.position[1] if y is None else float(y), float(depth)])
    return goto(start, pose_from_yaw(target, math.radians(yaw_deg), name="step target"),
                vehicle, duration=duration)

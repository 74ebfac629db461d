"""Rest-to-rest moves between poses: ``goto`` and chained ``waypoints``."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from auv_control.reference import ReferenceSample, sample_from_world
from auv_control.trajectories.base import (
    Chain,
    Pose,
    TimedTrajectory,
    TrajectoryError,
    make_pose,
)
from auv_control.trajectories.profile import min_jerk, min_jerk_scaled
from auv_dynamics import quaternion as quat
from auv_dynamics.vehicle import Vehicle, VehicleLimits

#: Normalised times at which the unit-duration move is checked against the limits.
_CHECK_GRID = np.linspace(0.0, 1.0, 2001)
#: The minimum-jerk profile on that grid, columns s, s', s''.
_CHECK_PROFILE = np.array([min_jerk(float(tau)) for tau in _CHECK_GRID])
#: Relative allowance for the grid missing the exact peak between two samples.
_GRID_MARGIN = 1.0 + 1e-3


class Goto(TimedTrajectory):
    """Straight-line, minimum-jerk move from ``start`` to ``target`` in ``duration`` s.

    Position: ``p(t) = p0 + (p1 - p0) s(t/T)`` with the minimum-jerk quintic
    ``s`` (:mod:`auv_control.trajectories.profile`). Attitude: slerp along the
    shortest arc, ``q(t) = q0 (x) exp(s(t/T) phi)`` with the rotation vector
    ``phi = 2 ln(q0* (x) q1)`` taken with a non-negative scalar part (so a
    heading change of 350 deg turns -10 deg). Then the body angular velocity
    is ``omega = phi s'`` and its derivative ``phi s''`` (``phi`` is fixed in
    the body frame), and the linear terms follow from
    :func:`auv_control.reference.sample_from_world`.
    """

    def __init__(self, start: Pose, target: Pose, duration: float) -> None:
        self.start = make_pose(*start, name="goto start")
        self.target = make_pose(*target, name="goto target")
        if not (math.isfinite(duration) and duration >= 0.0):
            raise TrajectoryError(f"goto duration must be finite and >= 0, got {duration}")
        self.duration = float(duration)
        self.displacement = self.target.position - self.start.position
        q_rel = quat.multiply(quat.conjugate(self.start.quaternion), self.target.quaternion)
        if q_rel[0] < 0.0:
            q_rel = -q_rel
        self.rotation = quat.log(q_rel)
        if self.duration == 0.0 and (np.any(self.displacement) or np.any(self.rotation)):
            raise TrajectoryError("a goto between different poses needs a positive duration")

    def _shape(self, s: float, rate: float, acceleration: float) -> ReferenceSample:
        q = quat.multiply(self.start.quaternion, quat.exp(s * self.rotation))
        return sample_from_world(
            self.start.position + s * self.displacement,
            q,
            rate * self.displacement,
            acceleration * self.displacement,
            rate * self.rotation,
            acceleration * self.rotation,
        )

    def _sample(self, t: float) -> ReferenceSample:
        if self.duration == 0.0:
            return self._shape(1.0, 0.0, 0.0)
        return self._shape(*min_jerk_scaled(t, self.duration))


def minimum_duration(start: Pose, target: Pose, limits: VehicleLimits) -> float:
    """Shortest minimum-jerk duration that keeps every body axis within ``limits``.

    For a fixed path the body velocity of the move scales as ``1/T`` and the
    body acceleration (including the ``omega x v`` term) as ``1/T^2``. The
    peaks ``V_i``, ``A_i`` of the unit-duration move are found on a fine grid,
    then ``T = max_i(V_i / v_max_i, sqrt(A_i / a_max_i))``.
    """
    unit = Goto(start, target, 1.0)
    value, rate, accel = _CHECK_PROFILE[:, 0:1], _CHECK_PROFILE[:, 1:2], _CHECK_PROFILE[:, 2:3]
    # displacement in the start body frame, then in the desired frame R(s phi)^T (Rodrigues)
    d0 = quat.rotation_matrix(unit.start.quaternion).T @ unit.displacement
    angle = float(np.linalg.norm(unit.rotation))
    axis = unit.rotation / angle if angle > 0.0 else np.zeros(3)
    theta = value * angle
    d_body = (np.cos(theta) * d0 - np.sin(theta) * np.cross(axis, d0)
              + (1.0 - np.cos(theta)) * float(axis @ d0) * axis)
    v_lin = rate * d_body
    omega = rate * unit.rotation
    a_lin = accel * d_body - np.cross(omega, v_lin)
    vel = np.max(np.abs(np.hstack([v_lin, omega])), axis=0) * _GRID_MARGIN
    acc = np.max(np.abs(np.hstack([a_lin, accel * unit.rotation])), axis=0) * _GRID_MARGIN
    return float(max(np.max(vel / limits.max_velocity),
                     math.sqrt(float(np.max(acc / limits.max_acceleration)))))


def goto(start_pose: Pose | tuple[ArrayLike, ArrayLike], target_pose: Pose | tuple[ArrayLike,
         ArrayLike], vehicle: Vehicle, *, duration: float | None = None) -> Goto:
    """Minimum-jerk move from ``start_pose`` to ``target_pose`` within the vehicle's limits.

    Parameters
    ----------
    start_pose, target_pose
        ``(position NED [m], quaternion [w, x, y, z] body->NED)``.
    vehicle
        Its ``limits.max_velocity`` / ``max_acceleration`` (body axes) bound the move.
    duration
        Requested duration, s; if shorter than the limits allow, the limit-derived
        duration is used instead. ``None``: the shortest admissible duration.
    """
    start = make_pose(*start_pose, name="goto start")
    target = make_pose(*target_pose, name="goto target")
    shortest = minimum_duration(start, target, vehicle.limits)
    if duration is not None and not (math.isfinite(duration) and duration >= 0.0):
        raise TrajectoryError(f"goto duration must be finite and >= 0, got {duration}")
    return Goto(start, target, max(shortest, duration or 0.0))


def waypoints(poses: Sequence[Pose | tuple[ArrayLike, ArrayLike]], vehicle: Vehicle) -> Chain:
    """Chained rest-to-rest ``goto`` moves through ``poses`` (the first one is the start).

    Each leg stops at its waypoint (zero velocity), so the path is the polyline
    through the waypoints and every leg respects the vehicle's limits.
    """
    if len(poses) < 2:
        raise TrajectoryError(f"waypoints needs at least 2 poses (start + 1), got {len(poses)}")
    checked = [make_pose(*p, name=f"waypoint {k}") for k, p in enumerate(poses)]
    return Chain([goto(a, b, vehicle) for a, b in zip(checked[:-1], checked[1:], strict=True)])

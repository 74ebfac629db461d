"""Boustrophedon ("lawnmower") survey at constant depth with curvature-continuous turns."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auv_control.reference import ReferenceSample, sample_from_world
from auv_control.trajectories.base import (
    Chain,
    Pose,
    TimedTrajectory,
    TrajectoryError,
    limit_violations,
    make_pose,
    pose_from_yaw,
    yaw_quaternion,
)
from auv_control.trajectories.goto import goto
from auv_control.trajectories.profile import PEAK_RATE, ramped_duration, ramped_progress
from auv_dynamics import quaternion as quat
from auv_dynamics.vehicle import Vehicle

FloatArray = NDArray[np.float64]

SIDES = {"starboard": 1, "port": -1}


def _turn_derivatives(u: float, spacing: float, sx: float, sy: float) -> FloatArray:
    """Local turn curve and its u-derivatives up to order 3, shape (4, 2).

    ``x(u) = sx a sin(pi u)``, ``y(u) = sy d (u - sin(2 pi u) / (2 pi))`` with
    ``a = 2 d / pi``: it leaves heading ``sx`` along x, arrives at ``(0, sy d)``
    heading ``-sx``, and its curvature and acceleration vanish at both ends, so
    it joins the straight legs with continuous heading, yaw rate and acceleration.
    """
    d = spacing
    a = 2.0 * d / math.pi
    pi = math.pi
    c1, s1 = math.cos(pi * u), math.sin(pi * u)
    c2, s2 = math.cos(2 * pi * u), math.sin(2 * pi * u)
    return np.array([
        [sx * a * s1, sy * d * (u - s2 / (2 * pi))],
        [sx * a * pi * c1, sy * d * (1.0 - c2)],
        [-sx * a * pi**2 * s1, sy * d * 2 * pi * s2],
        [-sx * a * pi**3 * c1, sy * d * 4 * pi**2 * c2],
    ])


class LawnmowerSurvey(TimedTrajectory):
    """Survey of ``legs`` parallel legs ``leg_length`` m long, ``spacing`` m apart.

    Starts at rest at ``start`` (its heading is the direction of the first leg)
    and stays at the start depth. Legs alternate direction; the turns
    (:func:`_turn_derivatives`) shift by ``spacing`` to starboard or port. The
    path is parametrised by ``sigma`` (one unit per metre on the legs, ``2 d``
    per turn, where the speed varies between ``0.87`` and ``1`` times the leg
    speed); ``sigma(t)`` rises from rest with a minimum-jerk rate ramp of
    ``ramp_time = 15/8 speed / a_max_surge`` s, cruises at ``speed`` and
    ramps down to rest at the end. Heading is the path tangent:
    ``psi = atan2(y', x')``, ``psi' = (x'y'' - y'x'') / (x'^2 + y'^2)``.
    """

    def __init__(self, start: Pose, *, legs: int, spacing: float, speed: float,
                 leg_length: float, side: str, ramp_time: float) -> None:
        if int(legs) != legs or legs < 1:
            raise TrajectoryError(f"lawnmower legs must be a positive integer, got {legs}")
        for name, value in (("spacing", spacing), ("speed", speed), ("leg_length", leg_length)):
            if not (math.isfinite(value) and value > 0.0):
                raise TrajectoryError(f"lawnmower {name} must be finite and > 0, got {value}")
        if side not in SIDES:
            raise TrajectoryError(f"lawnmower side must be one of {sorted(SIDES)}, got {side!r}")
        self.start = make_pose(*start, name="lawnmower start")
        self.yaw0 = float(quat.to_euler(self.start.quaternion)[2])
        self.legs = int(legs)
        self.spacing = float(spacing)
        self.speed = float(speed)
        self.leg_length = float(leg_length)
        self.side = SIDES[side]
        self.turn_length = 2.0 * self.spacing
        self.length = self.legs * self.leg_length + (self.legs - 1) * self.turn_length
        self.ramp_time = float(ramp_time)
        if self.speed * self.ramp_time > self.length:
            raise TrajectoryError(
                f"lawnmower path ({self.length:.3g} m) is shorter than the speed-up and "
                f"slow-down distance ({self.speed * self.ramp_time:.3g} m): lower speed or "
                "lengthen legs")
        self.duration = ramped_duration(length=self.length, rate=self.speed,
                                        ramp_time=self.ramp_time)
        c, s = math.cos(self.yaw0), math.sin(self.yaw0)
        self._rotation = np.array([[c, -s], [s, c]])

    def progress(self, t: float) -> tuple[float, float, float]:
        """``(sigma, sigma', sigma'')``: path parameter and its time derivatives."""
        return tuple(ramped_progress(t, length=self.length, rate=self.speed,
                                     ramp_time=self.ramp_time))

    def local_path(self, sigma: float) -> FloatArray:
        """Local position and sigma-derivatives up to order 3, shape (4, 2)."""
        period = self.leg_length + self.turn_length
        k = min(int(sigma // period), self.legs - 1)
        within = sigma - k * period
        sx = 1.0 if k % 2 == 0 else -1.0
        x_start = 0.0 if k % 2 == 0 else self.leg_length
        y_leg = self.side * self.spacing * k
        if within <= self.leg_length or k == self.legs - 1:
            return np.array([[x_start + sx * within, y_leg], [sx, 0.0], [0.0, 0.0], [0.0, 0.0]])
        u = (within - self.leg_length) / self.turn_length
        turn = _turn_derivatives(u, self.spacing, sx, self.side)
        turn[0] += (x_start + sx * self.leg_length, y_leg)
        scale = np.array([1.0, 1.0 / self.turn_length, self.turn_length**-2,
                          self.turn_length**-3])
        return turn * scale[:, None]

    def _sample(self, t: float) -> ReferenceSample:
        sigma, rate, accel = self.progress(t)
        local = self.local_path(sigma)
        (x1, y1), (x2, y2), (x3, y3) = local[1], local[2], local[3]
        speed2 = x1 * x1 + y1 * y1
        curvature = (x1 * y2 - y1 * x2) / speed2  # d psi / d sigma
        num_rate = x1 * y3 - y1 * x3
        speed2_rate = 2.0 * (x1 * x2 + y1 * y2)
        curvature_rate = (num_rate * speed2 - (x1 * y2 - y1 * x2) * speed2_rate) / speed2**2
        psi = self.yaw0 + math.atan2(y1, x1)
        xy = self.start.position[:2] + self._rotation @ local[0]
        v_xy = self._rotation @ (local[1] * rate)
        a_xy = self._rotation @ (local[2] * rate * rate + local[1] * accel)
        yaw_rate = curvature * rate
        yaw_accel = curvature_rate * rate * rate + curvature * accel
        return sample_from_world(
            np.array([xy[0], xy[1], self.start.position[2]]), yaw_quaternion(psi),
            np.array([v_xy[0], v_xy[1], 0.0]), np.array([a_xy[0], a_xy[1], 0.0]),
            (0.0, 0.0, yaw_rate), (0.0, 0.0, yaw_accel))


def lawnmower(start: Pose, vehicle: Vehicle, *, legs: int = 4, spacing: float = 5.0,
              depth: float = 5.0, speed: float = 0.5, leg_length: float = 20.0,
              side: str = "starboard") -> TimedTrajectory:
    """Boustrophedon survey at ``depth`` m, first leg along the start heading.

    Parameters
    ----------
    start
        Start pose; if its depth differs from ``depth`` (or it is not level), a
        :func:`~auv_control.trajectories.goto.goto` to the survey start at
        ``depth`` (same x, y and heading) comes first.
    vehicle
        Its limits size the speed ramp and are checked over the whole survey.
    legs, spacing, speed, leg_length, side
        Number of legs, distance between legs (m), speed along the legs (m/s),
        leg length (m), and the side the survey advances to
        (``"starboard"`` or ``"port"``).

    Raises
    ------
    TrajectoryError
        For a bad parameter, a depth outside ``[0, max_depth]``, or a survey
        that exceeds the vehicle's body velocity or acceleration limits.
    """
    start = make_pose(*start, name="lawnmower start")
    if not (math.isfinite(depth) and 0.0 <= depth <= vehicle.limits.max_depth):
        raise TrajectoryError(
            f"lawnmower depth must be in [0, {vehicle.limits.max_depth:g}] m, got {depth}")
    if not (math.isfinite(speed) and 0.0 < speed):
        raise TrajectoryError(f"lawnmower speed must be finite and > 0, got {speed}")
    yaw0 = float(quat.to_euler(start.quaternion)[2])
    survey_start = pose_from_yaw([start.position[0], start.position[1], depth], yaw0)
    ramp_time = PEAK_RATE * speed / float(vehicle.limits.max_acceleration[0])
    survey = LawnmowerSurvey(survey_start, legs=legs, spacing=spacing, speed=speed,
                             leg_length=leg_length, side=side, ramp_time=ramp_time)
    problems = limit_violations(survey, vehicle.limits, step=0.1)
    if problems:
        raise TrajectoryError(f"lawnmower exceeds the limits of {vehicle.name}: "
                              + "; ".join(problems))
    lead_in = goto(start, survey_start, vehicle)
    if lead_in.duration == 0.0:
        return survey
    return Chain([lead_in, survey])

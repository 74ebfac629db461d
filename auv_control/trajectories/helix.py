"""Helical descent at constant speed (the UUV Simulator helix benchmark)."""

from __future__ import annotations

import math

import numpy as np

from auv_control.reference import ReferenceSample, sample_from_world
from auv_control.trajectories.base import Pose, TimedTrajectory, TrajectoryError, yaw_quaternion
from auv_control.trajectories.profile import ramped_progress
from auv_dynamics import quaternion as quat


class Helix(TimedTrajectory):
    """Helix of ``radius`` m, ``turns`` turns, ``descent`` m down in ``duration`` s.

    Starts at the start pose, heading along the tangent; ``direction = +1``
    turns to starboard (clockwise seen from above), ``-1`` to port. With
    ``psi(t) = psi0 + d w t`` (``w = 2 pi turns / T``)::

        p_xy(t) = c + (r/d) [sin psi, -cos psi],   c = p0 + d r [-sin psi0, cos psi0]
        p_z(t)  = z0 + descent t / T

    so the NED velocity is ``r w [cos psi, sin psi, 0] + [0, 0, descent / T]``:
    in the desired body frame the velocity is constant ``[r w, 0, descent/T]``
    and the body acceleration is zero (centripetal NED acceleration and the
    ``omega x v`` term cancel). With ``ramp_time = 0`` (default) the speed is
    constant from ``t = 0`` (the benchmark's constant-speed helix), so the
    reference starts moving at once. With ``ramp_time > 0`` the same path is
    travelled in the same ``duration`` but with time warped by
    :func:`~auv_control.trajectories.profile.ramped_progress`: ``tau(t)`` starts
    and ends at rest and cruises at ``T / (T - ramp_time)``; then
    ``v = p_tau tau'`` and ``a = p_tautau tau'^2 + p_tau tau''``.
    """

    def __init__(self, start: Pose, *, radius: float = 4.0, turns: float = 1.0,
                 descent: float = 4.0, duration: float = 60.0, direction: int = 1,
                 ramp_time: float = 0.0) -> None:
        for name, value in (("radius", radius), ("turns", turns), ("duration", duration)):
            if not (math.isfinite(value) and value > 0.0):
                raise TrajectoryError(f"helix {name} must be finite and > 0, got {value}")
        if not math.isfinite(descent):
            raise TrajectoryError(f"helix descent must be finite, got {descent}")
        if not (math.isfinite(ramp_time) and 0.0 <= ramp_time <= 0.5 * duration):
            raise TrajectoryError(f"helix ramp_time must be in [0, duration/2], got {ramp_time}")
        if direction not in (1, -1):
            raise TrajectoryError(f"helix direction must be +1 or -1, got {direction}")
        self.start_position = np.array(start[0], dtype=float).reshape(3)
        self.start_yaw = float(quat.to_euler(start[1])[2])
        self.radius = float(radius)
        self.direction = int(direction)
        self.duration = float(duration)
        self.ramp_time = float(ramp_time)
        self.rate = 2.0 * math.pi * float(turns) / self.duration
        self.descent_rate = float(descent) / self.duration
        psi0 = self.start_yaw
        self.centre = self.start_position[:2] + self.direction * self.radius * np.array(
            [-math.sin(psi0), math.cos(psi0)])

    def progress(self, t: float) -> tuple[float, float, float]:
        """Warped time ``(tau, tau', tau'')`` (``tau = t`` without a ramp)."""
        if self.ramp_time == 0.0:
            return t, 1.0, 0.0
        cruise = self.duration / (self.duration - self.ramp_time)
        return tuple(ramped_progress(t, length=self.duration, rate=cruise,
                                     ramp_time=self.ramp_time))

    def _sample(self, t: float) -> ReferenceSample:
        d, r, w = self.direction, self.radius, self.rate
        tau, tau_rate, tau_accel = self.progress(t)
        psi = self.start_yaw + d * w * tau
        c, s = math.cos(psi), math.sin(psi)
        xy = self.centre + (r / d) * np.array([s, -c])
        position = np.array([xy[0], xy[1], self.start_position[2] + self.descent_rate * tau])
        p_tau = np.array([r * w * c, r * w * s, self.descent_rate])
        p_tautau = d * r * w * w * np.array([-s, c, 0.0])
        return sample_from_world(position, yaw_quaternion(psi), p_tau * tau_rate,
                                 p_tautau * tau_rate**2 + p_tau * tau_accel,
                                 (0.0, 0.0, d * w * tau_rate), (0.0, 0.0, d * w * tau_accel))

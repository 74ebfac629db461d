"""Heading sweep through +-180 deg at a fixed position (the Euler-angle wrap test)."""

from __future__ import annotations

import math

import numpy as np

from auv_control.reference import ReferenceSample, sample_from_world
from auv_control.trajectories.base import TimedTrajectory, TrajectoryError, yaw_quaternion


class YawWrap(TimedTrajectory):
    """Heading ``psi(t) = c - A cos(2 pi t / P)`` at a fixed position, ``cycles`` periods.

    With the defaults (``c = 180``, ``A = 30`` deg, ``P = 40`` s) the heading
    goes smoothly from 150 deg to 210 deg (= -150 deg) and back, crossing
    +-180 deg twice per period, where an Euler-angle yaw reference jumps by
    360 deg while the quaternion reference is continuous (paper 000, sec. IV-B).
    The sweep starts and ends at rest (``psi' = 0``) at ``c - A``.
    """

    def __init__(self, position: np.ndarray, *, center_deg: float = 180.0,
                 amplitude_deg: float = 30.0, period: float = 40.0, cycles: float = 2.0) -> None:
        for name, value in (("period", period), ("cycles", cycles)):
            if not (math.isfinite(value) and value > 0.0):
                raise TrajectoryError(f"yaw_wrap {name} must be finite and > 0, got {value}")
        for name, value in (("center_deg", center_deg), ("amplitude_deg", amplitude_deg)):
            if not math.isfinite(value):
                raise TrajectoryError(f"yaw_wrap {name} must be finite, got {value}")
        self.position = np.array(position, dtype=float).reshape(3)
        self.center = math.radians(center_deg)
        self.amplitude = math.radians(amplitude_deg)
        self.omega = 2.0 * math.pi / float(period)
        self.duration = float(period) * float(cycles)

    def _sample(self, t: float) -> ReferenceSample:
        phase = self.omega * t
        psi = self.center - self.amplitude * math.cos(phase)
        rate = self.amplitude * self.omega * math.sin(phase)
        accel = self.amplitude * self.omega**2 * math.cos(phase)
        return sample_from_world(self.position, yaw_quaternion(psi), np.zeros(3), np.zeros(3),
                                 (0.0, 0.0, rate), (0.0, 0.0, accel))

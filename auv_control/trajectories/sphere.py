"""Sphere-contour trajectory of paper 000 (eq. 23)."""

from __future__ import annotations

import math

import numpy as np

from auv_control.reference import ReferenceSample, sample_from_world
from auv_control.trajectories.base import TimedTrajectory, TrajectoryError, yaw_quaternion


class Sphere(TimedTrajectory):
    """Path on the contour of a sphere, heading towards the sphere's vertical axis.

    Paper 000, eq. 23 (reading of the garbled OCR)::

        P_d = q_tr (x) F (x) q_tr* + F + 0.09 k,     F = [0, 0, 5]^T
        q_tr = cos(a/2) cos(b/2) - i sin(a/2) sin(b/2) + j cos(a/2) sin(b/2)
               + k sin(a/2) cos(b/2)                 (= q_z(a) (x) q_y(b))
        q_d  = cos(a/2) + k sin(a/2)                 (heading psi_d = a)

    The OCR lost the sign of the ``i`` term; ``-`` is the one that makes
    ``q_tr`` the product of a turn ``b`` about y and a turn ``a`` about z, so
    ``P_d = c + r [sin b cos a, sin b sin a, cos b]`` with centre
    ``c = F + 0.09 k = [0, 0, 5.09]`` m (NED) and radius ``r = |F| = 5`` m.
    The angles read ``P_2 = [1 + t/180]`` and ``P_4 = 4 t/63`` are taken as

        b(t) = pi (1 + t/180)   (elevation, rad),   a(t) = 4 t / 63   (azimuth, rad),

    the only reading that puts ``P_d(0)`` on the paper's initial condition
    ``P0 = [0, 0, 0.09]`` (the top of the sphere, b = pi) with ``q_d(0) = 1``
    (the paper's ``q0 = 1``). Over 120 s the vehicle spirals down the
    sphere (b from 180 to 300 deg, depth 0.09 -> 7.59 m) while turning
    1.2 times about the vertical axis; the heading passes +-180 deg at
    ``t = 63 pi / 4 = 49.5`` s. Speed stays below 0.33 m/s, the yaw rate is
    0.063 rad/s.

    Facing the centre: for ``pi < b < 2 pi`` (``sin b < 0``) the horizontal
    direction from the vehicle to the sphere's axis is ``[cos a, sin a]``,
    exactly the heading ``a`` of ``q_d``. ``q_d`` is level (no pitch), so
    the vehicle faces the centre in the horizontal plane; it does not pitch
    to point at it (the paper's ``q_d`` has only a ``k`` part).

    Derivatives (``a' = wa``, ``b' = wb`` constant)::

        P'  = r [wb cb ca - wa sb sa, wb cb sa + wa sb ca, -wb sb]
        P'' = r [-(wa^2 + wb^2) sb ca - 2 wa wb cb sa,
                 -(wa^2 + wb^2) sb sa + 2 wa wb cb ca, -wb^2 cb]

    and the body angular velocity is ``[0, 0, wa]`` (constant).
    """

    def __init__(self, *, radius: float = 5.0, offset: float = 0.09,
                 alpha_rate: float = 4.0 / 63.0, beta_rate: float = math.pi / 180.0,
                 duration: float = 120.0) -> None:
        for name, value in (("radius", radius), ("duration", duration)):
            if not (math.isfinite(value) and value > 0.0):
                raise TrajectoryError(f"sphere {name} must be finite and > 0, got {value}")
        for name, value in (("offset", offset), ("alpha_rate", alpha_rate),
                            ("beta_rate", beta_rate)):
            if not math.isfinite(value):
                raise TrajectoryError(f"sphere {name} must be finite, got {value}")
        self.radius = float(radius)
        self.centre = np.array([0.0, 0.0, self.radius + float(offset)])
        self.alpha_rate = float(alpha_rate)
        self.beta_rate = float(beta_rate)
        self.duration = float(duration)

    def angles(self, t: float) -> tuple[float, float]:
        """``(alpha, beta)`` at time ``t`` (rad)."""
        return self.alpha_rate * t, math.pi + self.beta_rate * t

    def _sample(self, t: float) -> ReferenceSample:
        a, b = self.angles(t)
        wa, wb, r = self.alpha_rate, self.beta_rate, self.radius
        ca, sa, cb, sb = math.cos(a), math.sin(a), math.cos(b), math.sin(b)
        position = self.centre + r * np.array([sb * ca, sb * sa, cb])
        velocity = r * np.array([wb * cb * ca - wa * sb * sa, wb * cb * sa + wa * sb * ca,
                                 -wb * sb])
        w2 = wa * wa + wb * wb
        acceleration = r * np.array([-w2 * sb * ca - 2 * wa * wb * cb * sa,
                                     -w2 * sb * sa + 2 * wa * wb * cb * ca,
                                     -wb * wb * cb])
        return sample_from_world(position, yaw_quaternion(a), velocity, acceleration,
                                 (0.0, 0.0, wa), (0.0, 0.0, 0.0))

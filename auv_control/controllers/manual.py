"""Manual (teleoperation) reference: a body-velocity command integrated into a moving pose.

In manual mode the controller tracks ``cmd_vel`` as a body velocity reference.
A pose-tracking controller needs a pose too, so the commanded velocity moves a
reference pose (a "carrot") that starts at the vehicle's pose::

    p_d <- p_d + R(q_d) v_cmd dt,      q_d <- q_d (x) exp(omega_cmd dt)

and the sample handed to the controller has velocity ``nu_cmd`` and zero
acceleration. When the command stops (zero or timed out) the carrot stops and
the vehicle holds the last reference pose.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_control.reference import ReferenceSample
from auv_dynamics import quaternion as quat

FloatArray = NDArray[np.float64]


class ManualReference:
    """Integrates body velocity commands into a reference pose."""

    def __init__(self, position: ArrayLike, quaternion: ArrayLike) -> None:
        self.position = np.array(position, dtype=float).reshape(3)
        self.quaternion = quat.normalize(quaternion)
        self.velocity = np.zeros(6)
        self._t: float | None = None

    def update(self, t: float, nu_cmd: ArrayLike) -> ReferenceSample:
        """Advance the reference pose to ``t`` (s) with the command held since the last call.

        ``nu_cmd`` is the body velocity ``[u v w p q r]`` (FRD) to track from now on.
        """
        if not math.isfinite(t):
            raise ValueError(f"manual reference time must be finite, got {t}")
        command = np.array(nu_cmd, dtype=float).reshape(6)
        if not np.all(np.isfinite(command)):
            raise ValueError("cmd_vel contains NaN or inf")
        dt = 0.0 if self._t is None else max(0.0, t - self._t)
        self._t = t
        if dt > 0.0:
            r = quat.rotation_matrix(self.quaternion)
            self.position = self.position + r @ self.velocity[:3] * dt
            self.quaternion = quat.normalize(
                quat.multiply(self.quaternion, quat.exp(self.velocity[3:] * dt)))
        self.velocity = command
        return ReferenceSample(position=self.position.copy(), quaternion=self.quaternion.copy(),
                               velocity=command.copy(), acceleration=np.zeros(6))

"""What a trajectory tells a controller at one instant, and the trajectory interface."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_dynamics import quaternion as quat

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ReferenceSample:
    """Desired motion at one time, in the math's frames.

    Attributes
    ----------
    position : (3,) NED position of the CG, m.
    quaternion : (4,) desired attitude ``[w, x, y, z]``, body FRD -> NED.
    velocity : (6,) desired body velocity ``[u v w p q r]`` in the *desired* body frame.
    acceleration : (6,) time derivative of ``velocity`` (desired body frame).
    """

    position: FloatArray
    quaternion: FloatArray
    velocity: FloatArray
    acceleration: FloatArray

    def state(self) -> FloatArray:
        """The desired state as a 13-vector ``[p, q, nu]`` (same layout as the plant's)."""
        return np.concatenate([self.position, self.quaternion, self.velocity])


@runtime_checkable
class Trajectory(Protocol):
    """A reference defined at any time ``t >= 0`` (seconds since the plan start)."""

    #: Length of the plan in seconds (``math.inf`` for an open-ended hold).
    duration: float

    def sample(self, t: float) -> ReferenceSample:
        """Desired motion at time ``t``; after ``duration`` it holds the final pose."""
        ...


def sample_from_world(
    position: ArrayLike,
    quaternion: ArrayLike,
    velocity_world: ArrayLike,
    acceleration_world: ArrayLike,
    angular_velocity_body: ArrayLike = (0.0, 0.0, 0.0),
    angular_acceleration_body: ArrayLike = (0.0, 0.0, 0.0),
) -> ReferenceSample:
    """Build a sample from NED position derivatives and body angular rates.

    With ``R = R(q_d)``: ``v_b = R^T v_n`` and, differentiating,
    ``v_b_dot = R^T a_n - omega x v_b`` (because ``R_dot = R S(omega)``).
    """
    q = quat.normalize(quaternion)
    r_t = quat.rotation_matrix(q).T
    omega = np.asarray(angular_velocity_body, dtype=float).reshape(3)
    v_b = r_t @ np.asarray(velocity_world, dtype=float).reshape(3)
    a_b = r_t @ np.asarray(acceleration_world, dtype=float).reshape(3) - np.cross(omega, v_b)
    return ReferenceSample(
        position=np.asarray(position, dtype=float).reshape(3).copy(),
        quaternion=q,
        velocity=np.concatenate([v_b, omega]),
        acceleration=np.concatenate(
            [a_b, np.asarray(angular_acceleration_body, dtype=float).reshape(3)]
        ),
    )


def hold_sample(position: ArrayLike, quaternion: ArrayLike) -> ReferenceSample:
    """A motionless sample at a pose (station keeping)."""
    return ReferenceSample(
        position=np.asarray(position, dtype=float).reshape(3).copy(),
        quaternion=quat.normalize(quaternion),
        velocity=np.zeros(6),
        acceleration=np.zeros(6),
    )


def is_finite_time(t: float) -> bool:
    """True for a finite, non-negative time."""
    return math.isfinite(t) and t >= 0.0

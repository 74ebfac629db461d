"""The one place where frames and quaternion orderings are converted.

Inside the math: world NED, body FRD (Fossen), quaternions scalar first
``[w, x, y, z]`` rotating body->world. On every ROS topic (REP-103/105): world
``map`` ENU, body ``base_link`` FLU, quaternions ``(x, y, z, w)``.

Both frame changes are proper rotations and their own inverse:

* NED <-> ENU: ``T = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]`` (swap x/y, negate z),
  a 180 deg turn about ``(1, 1, 0)/sqrt(2)``, quaternion ``[0, 1/sqrt2, 1/sqrt2, 0]``.
* FRD <-> FLU: ``F = diag(1, -1, -1)``, a 180 deg turn about x, quaternion ``[0, 1, 0, 0]``.

So ``R_enu_flu = T R_ned_frd F`` and ``q_enu_flu = q_T (x) q_ned_frd (x) q_F``.
Forces and torques (and linear and angular velocities) transform alike because
both changes are rotations, not reflections.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_dynamics import quaternion as quat

FloatArray = NDArray[np.float64]

NED_TO_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
FRD_TO_FLU = np.diag([1.0, -1.0, -1.0])

_HALF_SQRT2 = 1.0 / math.sqrt(2.0)


def _vector3(v: ArrayLike) -> FloatArray:
    arr = np.array(v, dtype=float).reshape(-1)
    if arr.shape != (3,):
        raise ValueError(f"expected a 3-vector, got shape {arr.shape}")
    return arr


def swap_world(x: float, y: float, z: float) -> tuple[float, float, float]:
    """World vector NED <-> ENU on scalars (the message converters' hot path)."""
    return y, x, -z


def swap_body(x: float, y: float, z: float) -> tuple[float, float, float]:
    """Body vector FRD <-> FLU on scalars (the message converters' hot path)."""
    return x, -y, -z


def ned_to_enu(v: ArrayLike) -> FloatArray:
    """World vector NED -> ENU (positions, velocities, forces)."""
    return np.array(swap_world(*_vector3(v)))


enu_to_ned = ned_to_enu  # the change is its own inverse
enu_to_ned.__doc__ = "World vector ENU -> NED (the same swap as :func:`ned_to_enu`)."


def frd_to_flu(v: ArrayLike) -> FloatArray:
    """Body vector FRD -> FLU (linear/angular velocity, force, torque)."""
    return np.array(swap_body(*_vector3(v)))


def flu_to_frd(v: ArrayLike) -> FloatArray:
    """Body vector FLU -> FRD (the same flip as :func:`frd_to_flu`)."""
    return frd_to_flu(v)


def wrench_frd_to_flu(wrench: ArrayLike) -> FloatArray:
    """Body wrench ``[X Y Z K M N]`` FRD -> FLU (twists too: ``[u v w p q r]``)."""
    w = np.array(wrench, dtype=float).reshape(-1)
    if w.shape != (6,):
        raise ValueError(f"expected a 6-vector wrench or twist, got shape {w.shape}")
    return np.array([*swap_body(*w[:3]), *swap_body(*w[3:])])


wrench_flu_to_frd = wrench_frd_to_flu
twist_frd_to_flu = wrench_frd_to_flu
twist_flu_to_frd = wrench_frd_to_flu


def swap_attitude(w: float, x: float, y: float, z: float) -> tuple[float, float, float, float]:
    """``q_T (x) q (x) q_F`` on scalars, scalar part made non-negative.

    Expanding the two Hamilton products with ``q_T = [0, s, s, 0]`` (``s =
    1/sqrt2``) and ``q_F = [0, 1, 0, 0]`` gives ``s [-(w+z), -(x+y), y-x,
    z-w]``. The map is its own inverse (up to sign), so it converts NED/FRD to
    ENU/FLU and back; the message converters call it on every odometry.
    """
    s = _HALF_SQRT2
    rw, rx, ry, rz = -s * (w + z), -s * (x + y), s * (y - x), s * (z - w)
    if rw < 0.0:
        return -rw, -rx, -ry, -rz
    return rw, rx, ry, rz


def quaternion_ned_frd_to_enu_flu(q_ned_frd: ArrayLike) -> FloatArray:
    """Attitude body FRD->NED (scalar first) -> body FLU->ENU (scalar first)."""
    return np.array(swap_attitude(*quat.as_quaternion(q_ned_frd)))


def quaternion_enu_flu_to_ned_frd(q_enu_flu: ArrayLike) -> FloatArray:
    """Attitude body FLU->ENU (scalar first) -> body FRD->NED (scalar first)."""
    return np.array(swap_attitude(*quat.as_quaternion(q_enu_flu)))


def ros_to_internal_quaternion(xyzw: ArrayLike) -> FloatArray:
    """ROS ``(x, y, z, w)`` -> internal ``[w, x, y, z]`` (no frame change)."""
    x, y, z, w = np.array(xyzw, dtype=float).reshape(4)
    return np.array([w, x, y, z])


def internal_to_ros_quaternion(wxyz: ArrayLike) -> FloatArray:
    """Internal ``[w, x, y, z]`` -> ROS ``(x, y, z, w)`` (no frame change)."""
    w, x, y, z = np.array(wxyz, dtype=float).reshape(4)
    return np.array([x, y, z, w])


def rotate_covariance(covariance: ArrayLike, rotation: ArrayLike) -> FloatArray:
    """``G P G^T`` with ``G = blockdiag(rotation, rotation, ...)`` over 3x3 blocks.

    For a 3x3 or 6x6 covariance of vectors changing frame by ``rotation``
    (e.g. :data:`NED_TO_ENU` for position/orientation, :data:`FRD_TO_FLU` for body twist).
    """
    p = np.asarray(covariance, dtype=float)
    r = np.asarray(rotation, dtype=float)
    if p.ndim != 2 or p.shape[0] != p.shape[1] or p.shape[0] % 3:
        raise ValueError(f"covariance must be square with a multiple of 3 rows, got {p.shape}")
    n = p.shape[0] // 3
    # each 3x3 block P_ab becomes R P_ab R^T (one broadcast product instead of a kron matrix)
    blocks = p.reshape(n, 3, n, 3).transpose(0, 2, 1, 3)
    return (r @ blocks @ r.T).transpose(0, 2, 1, 3).reshape(3 * n, 3 * n)

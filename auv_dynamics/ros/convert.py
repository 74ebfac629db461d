"""Every conversion between ROS messages and the math's arrays, in one module.

Topics are REP-103/105: world ``map`` ENU, body ``base_link`` FLU, quaternions
``(x, y, z, w)``. Arrays are NED / FRD, quaternions ``[w, x, y, z]`` body->NED.
Functions named ``*_to_msg`` build messages; ``*_from_msg`` read and validate
them, raising :class:`MessageError` with a reason a diagnostic can show. The
messages of the control chain also have ``*_to_cdr`` / ``*_from_cdr`` twins
that write and read the serialized bytes directly (:mod:`auv_dynamics.ros.cdr`),
for raw publishers and subscriptions; each twin shares its validation with the
message version, so both accept and refuse the same messages.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import (
    Point,
    Pose,
    PoseStamped,
    PoseWithCovarianceStamped,
    Quaternion,
    Twist,
    TwistWithCovarianceStamped,
    Vector3,
    Vector3Stamped,
    Wrench,
    WrenchStamped,
)
from nav_msgs.msg import Odometry
from numpy.typing import ArrayLike, NDArray
from sensor_msgs.msg import FluidPressure, Imu, JointState

from auv_dynamics import frames
from auv_dynamics.ros import cdr

FloatArray = NDArray[np.float64]

WORLD_FRAME = "map"
BODY_FRAME = "base_link"


class MessageError(ValueError):
    """A message cannot be used: NaN, wrong frame, non-unit quaternion, unknown name."""


# ------------------------------------------------------------------ time
def stamp_from_nanoseconds(nanoseconds: int) -> Time:
    """``builtin_interfaces/Time`` of an integer nanosecond count (exact)."""
    sec, nsec = divmod(int(nanoseconds), 1_000_000_000)
    return Time(sec=sec, nanosec=nsec)


def stamp_to_nanoseconds(stamp: Time) -> int:
    """Integer nanoseconds of a stamp (exact, usable as a dictionary key)."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def stamp_from_seconds(seconds: float) -> Time:
    """Stamp of a float time in seconds (rounded to the nanosecond)."""
    return stamp_from_nanoseconds(round(seconds * 1e9))


def stamp_to_seconds(stamp: Time) -> float:
    """Float seconds of a stamp."""
    return stamp_to_nanoseconds(stamp) * 1e-9


# ------------------------------------------------------------- primitives
def _finite(values: Sequence[float], what: str) -> FloatArray:
    return np.array(_finite_floats(values, what))


def _finite_floats(values: Sequence[float], what: str) -> list[float]:
    """The values as floats, refusing NaN/inf (plain loop: the per-message hot path)."""
    out = [float(v) for v in values]
    for v in out:
        if not math.isfinite(v):
            raise MessageError(f"{what} contains NaN or inf")
    return out


def _floats(a: ArrayLike, size: int) -> list[float]:
    values = a.tolist() if isinstance(a, np.ndarray) else [float(v) for v in a]
    if len(values) != size or (values and isinstance(values[0], list)):
        values = np.asarray(a, dtype=float).reshape(size).tolist()
    return values


def vector3_to_array(v: Vector3 | Point, what: str = "vector") -> FloatArray:
    """``[x, y, z]`` of a Vector3 or Point, refusing NaN/inf."""
    return _finite([v.x, v.y, v.z], what)


def array_to_vector3(a: ArrayLike) -> Vector3:
    """Vector3 of a 3-array."""
    x, y, z = _floats(a, 3)
    return Vector3(x=x, y=y, z=z)


def array_to_point(a: ArrayLike) -> Point:
    """Point of a 3-array."""
    x, y, z = _floats(a, 3)
    return Point(x=x, y=y, z=z)


def quaternion_msg_from_ned_frd(q_ned_frd: ArrayLike) -> Quaternion:
    """ROS Quaternion (ENU/FLU, x y z w) of an internal NED/FRD attitude."""
    w, x, y, z = frames.swap_attitude(*_floats(q_ned_frd, 4))
    return Quaternion(x=x, y=y, z=z, w=w)


def quaternion_msg_to_ned_frd(msg: Quaternion, *, tolerance: float = 1e-2,
                              what: str = "orientation") -> FloatArray:
    """Internal NED/FRD attitude of a ROS ENU/FLU quaternion.

    A quaternion within ``tolerance`` of unit norm is normalised; one further
    off (for example the all-zero default) raises :class:`MessageError`.
    """
    return np.array(_attitude_from_msg(msg, tolerance, what))


def _attitude_from_msg(msg: Quaternion, tolerance: float, what: str
                       ) -> tuple[float, float, float, float]:
    return _attitude_from_xyzw((msg.x, msg.y, msg.z, msg.w), tolerance, what)


def _attitude_from_xyzw(xyzw: Sequence[float], tolerance: float, what: str
                        ) -> tuple[float, float, float, float]:
    """NED/FRD ``(w, x, y, z)`` of ENU/FLU ``(x, y, z, w)``, normalised; refuses NaN and a
    norm further than ``tolerance`` from 1."""
    x, y, z, w = _finite_floats(xyzw, what)
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if abs(norm - 1.0) > tolerance:
        raise MessageError(f"{what} is not a unit quaternion (norm {norm:.6g})")
    return frames.swap_attitude(w / norm, x / norm, y / norm, z / norm)


def _vector3_from_msg(v: Vector3 | Point, what: str) -> list[float]:
    return _finite_floats((v.x, v.y, v.z), what)


def _check_frame(frame_id: str, expected: str | Sequence[str], what: str) -> None:
    allowed = (expected,) if isinstance(expected, str) else tuple(expected)
    if frame_id not in allowed:
        raise MessageError(f"{what} frame_id is '{frame_id}', expected {' or '.join(allowed)}")


# ------------------------------------------------------------ pose, twist
def pose_to_msg(p_ned: ArrayLike, q_ned_frd: ArrayLike) -> Pose:
    """Pose in ``map`` ENU / ``base_link`` FLU of an NED position and NED/FRD attitude."""
    x, y, z = frames.swap_world(*_floats(p_ned, 3))
    return Pose(position=Point(x=x, y=y, z=z), orientation=quaternion_msg_from_ned_frd(q_ned_frd))


def pose_from_msg(msg: Pose, what: str = "pose") -> tuple[FloatArray, FloatArray]:
    """``(p_ned, q_ned_frd)`` of a Pose in ``map`` ENU."""
    p, q = _pose_scalars(msg, what)
    return np.array(p), np.array(q)


def _pose_scalars(msg: Pose, what: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    p_ned = frames.swap_world(*_vector3_from_msg(msg.position, f"{what} position"))
    return p_ned, _attitude_from_msg(msg.orientation, 1e-2, f"{what} orientation")


def pose_stamped_from_msg(msg: PoseStamped, what: str = "setpoint"
                          ) -> tuple[int, FloatArray, FloatArray]:
    """``(stamp_ns, p_ned, q_ned_frd)`` of a PoseStamped, which must be in ``map``."""
    _check_frame(msg.header.frame_id, WORLD_FRAME, what)
    p, q = pose_from_msg(msg.pose, what)
    return stamp_to_nanoseconds(msg.header.stamp), p, q


def twist_to_msg(nu_frd: ArrayLike) -> Twist:
    """Twist (FLU) of a body velocity ``[u v w p q r]`` in FRD."""
    linear, angular = _body_pair_to_vectors(nu_frd)
    return Twist(linear=linear, angular=angular)


def twist_from_msg(msg: Twist, what: str = "twist") -> FloatArray:
    """Body velocity ``[u v w p q r]`` FRD of a Twist in FLU."""
    return np.array(_body_pair_from_msg(msg.linear, msg.angular, f"{what} linear",
                                        f"{what} angular"))


def _body_pair_to_vectors(a: ArrayLike) -> tuple[Vector3, Vector3]:
    """Two FLU Vector3 of a 6-vector FRD twist or wrench."""
    u, v, w, p, q, r = _floats(a, 6)
    x, y, z = frames.swap_body(u, v, w)
    ax, ay, az = frames.swap_body(p, q, r)
    return Vector3(x=x, y=y, z=z), Vector3(x=ax, y=ay, z=az)


def _body_pair_from_msg(first: Vector3, second: Vector3, what_first: str, what_second: str
                        ) -> tuple[float, ...]:
    """FRD 6-vector of two FLU Vector3 (twist or wrench), refusing NaN/inf."""
    return (*_body_vector((first.x, first.y, first.z), what_first),
            *_body_vector((second.x, second.y, second.z), what_second))


def _body_vector(flu: Sequence[float], what: str) -> tuple[float, float, float]:
    """FRD of an FLU 3-vector, refusing NaN/inf."""
    return frames.swap_body(*_finite_floats(flu, what))


# ----------------------------------------------------------------- wrench
def wrench_to_msg(tau_frd: ArrayLike) -> Wrench:
    """Wrench (FLU) of a body wrench ``[X Y Z K M N]`` FRD."""
    force, torque = _body_pair_to_vectors(tau_frd)
    return Wrench(force=force, torque=torque)


def wrench_stamped_to_msg(stamp: Time, tau_frd: ArrayLike, frame_id: str = BODY_FRAME
                          ) -> WrenchStamped:
    """WrenchStamped in ``base_link`` FLU."""
    msg = WrenchStamped(wrench=wrench_to_msg(tau_frd))
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    return msg


def wrench_from_msg(msg: Wrench, what: str = "wrench") -> FloatArray:
    """Body wrench FRD of a Wrench in FLU, refusing NaN/inf."""
    return np.array(_body_pair_from_msg(msg.force, msg.torque, f"{what} force",
                                        f"{what} torque"))


def wrench_stamped_from_msg(msg: WrenchStamped, what: str = "wrench/command"
                            ) -> tuple[int, FloatArray]:
    """``(stamp_ns, tau_frd)``; the frame must be ``base_link`` (empty is taken as base_link)."""
    _check_frame(msg.header.frame_id or BODY_FRAME, BODY_FRAME, what)
    return stamp_to_nanoseconds(msg.header.stamp), wrench_from_msg(msg.wrench, what)


def wrench_stamped_to_cdr(stamp_ns: int, tau_frd: ArrayLike, frame_id: str = BODY_FRAME
                          ) -> bytes:
    """Serialized :func:`wrench_stamped_to_msg` (for a raw publisher)."""
    fx, fy, fz, tx, ty, tz = _floats(tau_frd, 6)
    return cdr.write_wrench_stamped(stamp_ns, frame_id, (*frames.swap_body(fx, fy, fz),
                                                         *frames.swap_body(tx, ty, tz)))


def wrench_stamped_from_cdr(data: bytes, what: str = "wrench/command"
                            ) -> tuple[int, FloatArray]:
    """:func:`wrench_stamped_from_msg` of a serialized WrenchStamped (a raw subscription)."""
    stamp_ns, frame_id, d = _read(cdr.read_wrench_stamped, data, what)
    _check_frame(frame_id or BODY_FRAME, BODY_FRAME, what)
    return stamp_ns, np.array((*_body_vector(d[0:3], f"{what} force"),
                               *_body_vector(d[3:6], f"{what} torque")))


# --------------------------------------------------------------- odometry
def _state_to_message_frames(x: ArrayLike) -> tuple[float, ...]:
    """13 message-frame numbers of a state: position ENU, orientation xyzw, twist FLU."""
    values = _floats(x, 13)
    w, qx, qy, qz = frames.swap_attitude(*values[3:7])
    return (*frames.swap_world(*values[0:3]), qx, qy, qz, w,
            *frames.swap_body(*values[7:10]), *frames.swap_body(*values[10:13]))


def _state_from_message_frames(position: Sequence[float], orientation: Sequence[float],
                               linear: Sequence[float], angular: Sequence[float],
                               what: str) -> FloatArray:
    """State ``[p_ned, q_ned_frd, nu_frd]`` of an odometry's numbers, refusing NaN and
    a quaternion off unit norm."""
    p = frames.swap_world(*_finite_floats(position, f"{what} position"))
    q = _attitude_from_xyzw(orientation, 1e-2, f"{what} orientation")
    nu = (*_body_vector(linear, f"{what} linear"), *_body_vector(angular, f"{what} angular"))
    return np.array((*p, *q, *nu))


def _covariance_list(covariance: ArrayLike | None, rotation: FloatArray) -> list[float]:
    """Row-major 36 numbers of a 6x6 covariance rotated into the message frame (zeros: None)."""
    if covariance is None:
        return [0.0] * 36
    return frames.rotate_covariance(covariance, rotation).reshape(36).tolist()


def state_to_odometry(
    x: ArrayLike,
    stamp: Time,
    *,
    pose_covariance_ned: ArrayLike | None = None,
    twist_covariance_frd: ArrayLike | None = None,
    frame_id: str = WORLD_FRAME,
    child_frame_id: str = BODY_FRAME,
) -> Odometry:
    """Odometry (pose in ``map`` ENU, twist in ``base_link`` FLU) of a state vector.

    ``pose_covariance_ned`` is 6x6 over [position NED, rotation about NED axes];
    ``twist_covariance_frd`` is 6x6 over the FRD body twist. Both are rotated
    into the message frames.
    """
    px, py, pz, qx, qy, qz, qw, vx, vy, vz, wx, wy, wz = _state_to_message_frames(x)
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    msg.pose.pose = Pose(position=Point(x=px, y=py, z=pz),
                         orientation=Quaternion(x=qx, y=qy, z=qz, w=qw))
    msg.twist.twist = Twist(linear=Vector3(x=vx, y=vy, z=vz), angular=Vector3(x=wx, y=wy, z=wz))
    if pose_covariance_ned is not None:
        msg.pose.covariance = _covariance_list(pose_covariance_ned, frames.NED_TO_ENU)
    if twist_covariance_frd is not None:
        msg.twist.covariance = _covariance_list(twist_covariance_frd, frames.FRD_TO_FLU)
    return msg


def odometry_to_cdr(
    x: ArrayLike,
    stamp_ns: int,
    *,
    pose_covariance_ned: ArrayLike | None = None,
    twist_covariance_frd: ArrayLike | None = None,
    frame_id: str = WORLD_FRAME,
    child_frame_id: str = BODY_FRAME,
) -> bytes:
    """Serialized :func:`state_to_odometry` (for a raw publisher)."""
    values = _state_to_message_frames(x)
    return cdr.write_odometry(
        stamp_ns, frame_id, child_frame_id,
        (*values[0:7], *_covariance_list(pose_covariance_ned, frames.NED_TO_ENU),
         *values[7:13], *_covariance_list(twist_covariance_frd, frames.FRD_TO_FLU)))


def odometry_from_msg(msg: Odometry, what: str = "odometry") -> tuple[int, FloatArray]:
    """``(stamp_ns, x)`` with ``x = [p_ned, q_ned_frd, nu_frd]`` of an Odometry message."""
    pose, twist = msg.pose.pose, msg.twist.twist
    p, q, v, w = pose.position, pose.orientation, twist.linear, twist.angular
    x = _state_from_message_frames((p.x, p.y, p.z), (q.x, q.y, q.z, q.w), (v.x, v.y, v.z),
                                   (w.x, w.y, w.z), what)
    return stamp_to_nanoseconds(msg.header.stamp), x


def odometry_from_cdr(data: bytes, what: str = "odometry") -> tuple[int, str, FloatArray]:
    """``(stamp_ns, frame_id, x)`` of a serialized Odometry (from a raw subscription)."""
    stamp_ns, frame_id, _, numbers = read_odometry_cdr(data, what)
    return stamp_ns, frame_id, state_of_odometry(numbers, what)


def read_odometry_cdr(data: bytes, what: str = "odometry"
                      ) -> tuple[int, str, str, tuple[float, ...]]:
    """:func:`cdr.read_odometry`, raising :class:`MessageError`: the stamp and frames are
    known even when :func:`state_of_odometry` then refuses the numbers."""
    return _read(cdr.read_odometry, data, what)


def state_of_odometry(numbers: Sequence[float], what: str = "odometry") -> FloatArray:
    """State ``x`` of an Odometry's 85 numbers (the order of :func:`cdr.read_odometry`)."""
    return _state_from_message_frames(numbers[0:3], numbers[3:7], numbers[43:46],
                                      numbers[46:49], what)


def _read(reader, data: bytes, what: str):
    """``reader(data)``, its :class:`cdr.CdrError` raised as :class:`MessageError`."""
    try:
        return reader(data)
    except cdr.CdrError as exc:
        raise MessageError(f"{what}: {exc}") from exc


def odometry_covariances_from_msg(msg: Odometry) -> tuple[FloatArray, FloatArray]:
    """``(pose_covariance_ned, twist_covariance_frd)`` (6x6 each) of an Odometry message."""
    pose = frames.rotate_covariance(np.array(msg.pose.covariance).reshape(6, 6), frames.NED_TO_ENU)
    twist = frames.rotate_covariance(np.array(msg.twist.covariance).reshape(6, 6),
                                     frames.FRD_TO_FLU)
    return pose, twist


# ---------------------------------------------------------------- sensors
def _imu_numbers(q_ned_frd: ArrayLike | None, gyro_frd: ArrayLike,
                 specific_force_frd: ArrayLike, orientation_variance: float,
                 gyro_variance: float, accel_variance: float) -> list[float]:
    """An Imu's 37 numbers (the order of :func:`cdr.read_imu`), in ENU / FLU."""
    if q_ned_frd is None or orientation_variance < 0.0:
        orientation = [0.0, 0.0, 0.0, 1.0]
        orientation_covariance = [-1.0] + [0.0] * 8
    else:
        w, x, y, z = frames.swap_attitude(*_floats(q_ned_frd, 4))
        orientation = [x, y, z, w]
        orientation_covariance = _isotropic3(orientation_variance)
    return [*orientation, *orientation_covariance,
            *frames.swap_body(*_floats(gyro_frd, 3)), *_isotropic3(gyro_variance),
            *frames.swap_body(*_floats(specific_force_frd, 3)), *_isotropic3(accel_variance)]


def imu_to_msg(
    stamp: Time,
    q_ned_frd: ArrayLike | None,
    gyro_frd: ArrayLike,
    specific_force_frd: ArrayLike,
    *,
    orientation_variance: float = -1.0,
    gyro_variance: float = 0.0,
    accel_variance: float = 0.0,
    frame_id: str = BODY_FRAME,
) -> Imu:
    """sensor_msgs/Imu (REP-145): orientation in ENU, rates and specific force in FLU.

    At rest a level IMU reads ``linear_acceleration.z = +9.81`` (specific force
    includes the reaction to gravity). ``q_ned_frd=None`` (or a negative
    ``orientation_variance``) marks the orientation as not provided.
    """
    n = _imu_numbers(q_ned_frd, gyro_frd, specific_force_frd, orientation_variance,
                     gyro_variance, accel_variance)
    msg = Imu()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.orientation = Quaternion(x=n[0], y=n[1], z=n[2], w=n[3])
    msg.orientation_covariance = n[4:13]
    msg.angular_velocity = Vector3(x=n[13], y=n[14], z=n[15])
    msg.angular_velocity_covariance = n[16:25]
    msg.linear_acceleration = Vector3(x=n[25], y=n[26], z=n[27])
    msg.linear_acceleration_covariance = n[28:37]
    return msg


def imu_to_cdr(
    stamp_ns: int,
    q_ned_frd: ArrayLike | None,
    gyro_frd: ArrayLike,
    specific_force_frd: ArrayLike,
    *,
    orientation_variance: float = -1.0,
    gyro_variance: float = 0.0,
    accel_variance: float = 0.0,
    frame_id: str = BODY_FRAME,
) -> bytes:
    """Serialized :func:`imu_to_msg` (for a raw publisher)."""
    return cdr.write_imu(stamp_ns, frame_id, _imu_numbers(
        q_ned_frd, gyro_frd, specific_force_frd, orientation_variance, gyro_variance,
        accel_variance))


def _isotropic3(variance: float) -> list[float]:
    """Row-major 3x3 ``variance * I``."""
    v = float(variance)
    return [v, 0.0, 0.0, 0.0, v, 0.0, 0.0, 0.0, v]


class ImuReading(NamedTuple):
    """What an Imu message says, in NED / FRD (``q_ned_frd`` None: orientation not given)."""

    stamp_ns: int
    frame_id: str
    q_ned_frd: FloatArray | None
    gyro_frd: FloatArray
    specific_force_frd: FloatArray
    orientation_variance: float
    gyro_variance: float
    accel_variance: float


def _imu_reading(stamp_ns: int, frame_id: str, n: Sequence[float]) -> ImuReading:
    """Validated reading of an Imu's 37 numbers (the order of :func:`cdr.read_imu`)."""
    gyro = np.array(_body_vector(n[13:16], "imu angular_velocity"))
    accel = np.array(_body_vector(n[25:28], "imu linear_acceleration"))
    q = None
    if n[4] >= 0.0:
        q = np.array(_attitude_from_xyzw(n[0:4], 1e-2, "imu orientation"))
    return ImuReading(stamp_ns, frame_id, q, gyro, accel, float(n[4]) if q is not None else -1.0,
                      float(n[16]), float(n[28]))


def imu_reading_from_msg(msg: Imu) -> ImuReading:
    """:class:`ImuReading` of an Imu message."""
    o, v, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
    numbers = (o.x, o.y, o.z, o.w, *msg.orientation_covariance,
               v.x, v.y, v.z, *msg.angular_velocity_covariance,
               a.x, a.y, a.z, *msg.linear_acceleration_covariance)
    return _imu_reading(stamp_to_nanoseconds(msg.header.stamp), msg.header.frame_id, numbers)


def imu_reading_from_cdr(data: bytes) -> ImuReading:
    """:class:`ImuReading` of a serialized Imu (a raw subscription)."""
    return _imu_reading(*_read(cdr.read_imu, data, "imu/data"))


def imu_from_msg(msg: Imu) -> tuple[int, FloatArray | None, FloatArray, FloatArray]:
    """``(stamp_ns, q_ned_frd or None, gyro_frd, specific_force_frd)`` of an Imu message."""
    r = imu_reading_from_msg(msg)
    return r.stamp_ns, r.q_ned_frd, r.gyro_frd, r.specific_force_frd


def dvl_to_msg(stamp: Time, velocity_frd: ArrayLike, variance: float,
               frame_id: str = BODY_FRAME) -> TwistWithCovarianceStamped:
    """DVL body velocity over ground (FLU of ``frame_id``) with its covariance."""
    msg = TwistWithCovarianceStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.twist.twist.linear = array_to_vector3(frames.frd_to_flu(velocity_frd))
    cov = np.zeros((6, 6))
    cov[:3, :3] = np.eye(3) * variance
    cov[3:, 3:] = np.eye(3) * -1.0  # angular part not measured
    msg.twist.covariance = [float(c) for c in cov.reshape(36)]
    return msg


def dvl_from_msg(msg: TwistWithCovarianceStamped) -> tuple[int, FloatArray, FloatArray, str]:
    """``(stamp_ns, velocity_frd, covariance_3x3_frd, frame_id)`` of a DVL message."""
    v = frames.flu_to_frd(vector3_to_array(msg.twist.twist.linear, "dvl velocity"))
    cov = np.array(msg.twist.covariance, dtype=float).reshape(6, 6)[:3, :3]
    return (stamp_to_nanoseconds(msg.header.stamp), v,
            frames.rotate_covariance(cov, frames.FRD_TO_FLU), msg.header.frame_id)


def pressure_to_msg(stamp: Time, pascal: float, variance: float,
                    frame_id: str = BODY_FRAME) -> FluidPressure:
    """FluidPressure (absolute, Pa)."""
    msg = FluidPressure(fluid_pressure=float(pascal), variance=float(variance))
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    return msg


def pressure_from_msg(msg: FluidPressure) -> tuple[int, float, float]:
    """``(stamp_ns, pressure_pa, variance_pa2)`` of a FluidPressure message."""
    value = float(msg.fluid_pressure)
    if not math.isfinite(value) or value < 0.0:
        raise MessageError(f"pressure {value} Pa is not a finite, non-negative number")
    return stamp_to_nanoseconds(msg.header.stamp), value, float(msg.variance)


def position_fix_to_msg(stamp: Time, p_ned: ArrayLike, covariance_ned: ArrayLike
                        ) -> PoseWithCovarianceStamped:
    """Position fix in ``map`` ENU (orientation unset, its covariance -1)."""
    msg = PoseWithCovarianceStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = WORLD_FRAME
    msg.pose.pose.position = array_to_point(frames.ned_to_enu(p_ned))
    msg.pose.pose.orientation.w = 1.0
    cov = np.zeros((6, 6))
    cov[:3, :3] = frames.rotate_covariance(covariance_ned, frames.NED_TO_ENU)
    cov[3:, 3:] = np.eye(3) * -1.0
    msg.pose.covariance = [float(c) for c in cov.reshape(36)]
    return msg


def position_fix_from_msg(msg: PoseWithCovarianceStamped) -> tuple[int, FloatArray, FloatArray]:
    """``(stamp_ns, p_ned, covariance_3x3_ned)`` of a position fix in ``map``."""
    _check_frame(msg.header.frame_id, WORLD_FRAME, "position_fix")
    p = frames.enu_to_ned(vector3_to_array(msg.pose.pose.position, "position_fix position"))
    cov = np.array(msg.pose.covariance, dtype=float).reshape(6, 6)[:3, :3]
    return stamp_to_nanoseconds(msg.header.stamp), p, frames.rotate_covariance(
        cov, frames.NED_TO_ENU)


def current_from_msg(msg: Vector3Stamped) -> tuple[int, FloatArray]:
    """``(stamp_ns, current_ned)`` of a current in ``map`` ENU (m/s)."""
    _check_frame(msg.header.frame_id or WORLD_FRAME, WORLD_FRAME, "current")
    return stamp_to_nanoseconds(msg.header.stamp), frames.enu_to_ned(
        vector3_to_array(msg.vector, "current"))


def current_to_msg(stamp: Time, current_ned: ArrayLike) -> Vector3Stamped:
    """Vector3Stamped in ``map`` ENU of an NED current (m/s)."""
    msg = Vector3Stamped(vector=array_to_vector3(frames.ned_to_enu(current_ned)))
    msg.header.stamp = stamp
    msg.header.frame_id = WORLD_FRAME
    return msg


# ---------------------------------------------------------------- thrusters
def thrusts_to_joint_state(stamp: Time, names: Sequence[str], thrusts: ArrayLike) -> JointState:
    """JointState with ``name`` = thruster names and ``effort`` = thrust (N)."""
    msg = JointState()
    msg.header.stamp = stamp
    msg.name = list(names)
    msg.effort = [float(t) for t in np.asarray(thrusts, dtype=float).reshape(-1)]
    return msg


def thrusts_to_cdr(stamp_ns: int, names: Sequence[str], thrusts: ArrayLike) -> bytes:
    """Serialized :func:`thrusts_to_joint_state` (for a raw publisher)."""
    efforts = np.asarray(thrusts, dtype=float).reshape(-1).tolist()
    return cdr.write_joint_state(stamp_ns, "", names, effort=efforts)


def thrusts_from_joint_state(msg: JointState, names: Sequence[str]) -> tuple[int, FloatArray]:
    """``(stamp_ns, thrusts)`` in the order of ``names`` (the vehicle file's order).

    Names may come in any order; every thruster must be present exactly once,
    an unknown name or a NaN/inf effort raises :class:`MessageError`.
    """
    return stamp_to_nanoseconds(msg.header.stamp), _thrusts_by_name(
        list(msg.name), list(msg.effort), names)


def thrusts_from_cdr(data: bytes, names: Sequence[str]) -> tuple[int, FloatArray]:
    """:func:`thrusts_from_joint_state` of a serialized JointState (a raw subscription)."""
    stamp_ns, _, given, _, _, efforts = _read(cdr.read_joint_state, data, "thrusters/command")
    return stamp_ns, _thrusts_by_name(given, efforts, names)


def _thrusts_by_name(given: list[str], efforts: Sequence[float], names: Sequence[str]
                     ) -> FloatArray:
    """Efforts reordered from the message's names to ``names``; checks names and values."""
    if len(given) != len(efforts):
        raise MessageError(
            f"thrusters/command has {len(given)} names but {len(efforts)} efforts")
    index = {n: i for i, n in enumerate(names)}
    unknown = [n for n in given if n not in index]
    if unknown:
        raise MessageError(f"unknown thruster name(s) {unknown}; this vehicle has {list(names)}")
    if len(set(given)) != len(given):
        raise MessageError(f"duplicate thruster names in {given}")
    missing = [n for n in names if n not in set(given)]
    if missing:
        raise MessageError(f"thrusters/command lacks thruster(s) {missing}")
    values = _finite_floats(efforts, "thrusters/command effort")
    out = np.zeros(len(names))
    for n, e in zip(given, values, strict=True):
        out[index[n]] = e
    return out


# Imports of the trajectory section (kept with it, appended after the others).
from builtin_interfaces.msg import Duration as DurationMsg  # noqa: E402
from geometry_msgs.msg import Transform  # noqa: E402
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint  # noqa: E402

from auv_control.reference import Trajectory  # noqa: E402
from auv_control.trajectories.base import TrajectoryError  # noqa: E402
from auv_control.trajectories.sampled import SampledTrajectory, sample_times  # noqa: E402


# ------------------------------------------------------------- trajectory
def trajectory_to_msg(trajectory: Trajectory, start_stamp: Time, *, dt: float = 0.1,
                      horizon: float | None = None, max_points: int | None = None
                      ) -> MultiDOFJointTrajectory:
    """MultiDOFJointTrajectory (``map`` ENU poses, ``base_link`` FLU twists) of a plan.

    The header stamp is the plan start; the points are the samples at
    :func:`auv_control.trajectories.sampled.sample_times` (every ``dt`` s and
    the end), each with one transform (pose), velocity (body twist) and
    acceleration (body), for the single joint ``base_link``.
    """
    msg = MultiDOFJointTrajectory()
    msg.header.stamp = start_stamp
    msg.header.frame_id = WORLD_FRAME
    msg.joint_names = [BODY_FRAME]
    for t in sample_times(trajectory.duration, dt=dt, horizon=horizon, max_points=max_points):
        s = trajectory.sample(float(t))
        pose = pose_to_msg(s.position, s.quaternion)
        point = MultiDOFJointTrajectoryPoint()
        point.transforms = [Transform(
            translation=Vector3(x=pose.position.x, y=pose.position.y, z=pose.position.z),
            rotation=pose.orientation)]
        point.velocities = [twist_to_msg(s.velocity)]
        point.accelerations = [twist_to_msg(s.acceleration)]
        sec, nsec = divmod(round(float(t) * 1e9), 1_000_000_000)
        point.time_from_start = DurationMsg(sec=int(sec), nanosec=int(nsec))
        msg.points.append(point)
    return msg


def trajectory_from_msg(msg: MultiDOFJointTrajectory, what: str = "reference"
                        ) -> tuple[int, SampledTrajectory]:
    """``(start_stamp_ns, SampledTrajectory)`` of a MultiDOFJointTrajectory.

    The frame must be ``map`` and ``joint_names`` must contain ``base_link``
    (that joint's transform, velocity and acceleration are used; missing
    velocities or accelerations read as zero). Raises :class:`MessageError`
    for a wrong frame, no points, NaN, a non-unit quaternion or times that do
    not increase.
    """
    _check_frame(msg.header.frame_id, WORLD_FRAME, what)
    names = list(msg.joint_names)
    if BODY_FRAME not in names:
        raise MessageError(f"{what} joint_names {names} do not contain '{BODY_FRAME}'")
    j = names.index(BODY_FRAME)
    if not msg.points:
        raise MessageError(f"{what} has no points")
    n = len(msg.points)
    times = np.zeros(n)
    positions = np.zeros((n, 3))
    quaternions = np.zeros((n, 4))
    velocities = np.zeros((n, 6))
    accelerations = np.zeros((n, 6))
    for k, point in enumerate(msg.points):
        where = f"{what} point {k}"
        if len(point.transforms) <= j:
            raise MessageError(f"{where} has no transform for '{BODY_FRAME}'")
        times[k] = point.time_from_start.sec + point.time_from_start.nanosec * 1e-9
        tf = point.transforms[j]
        positions[k] = frames.enu_to_ned(vector3_to_array(tf.translation, f"{where} translation"))
        quaternions[k] = quaternion_msg_to_ned_frd(tf.rotation, what=f"{where} rotation")
        if len(point.velocities) > j:
            velocities[k] = twist_from_msg(point.velocities[j], f"{where} velocity")
        if len(point.accelerations) > j:
            accelerations[k] = twist_from_msg(point.accelerations[j], f"{where} acceleration")
    try:
        plan = SampledTrajectory(times, positions, quaternions, velocities, accelerations)
    except TrajectoryError as exc:
        raise MessageError(f"{what}: {exc}") from exc
    return stamp_to_nanoseconds(msg.header.stamp), plan

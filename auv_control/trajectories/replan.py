"""Re-planning from a moving reference: a quintic move that continues the current motion."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_control.reference import ReferenceSample, sample_from_world
from auv_control.trajectories.base import Chain, Pose, TimedTrajectory, TrajectoryError, make_pose
from auv_control.trajectories.goto import goto, minimum_duration
from auv_dynamics import quaternion as quat
from auv_dynamics.vehicle import Vehicle, VehicleLimits

FloatArray = NDArray[np.float64]

#: Below these the start is taken as at rest and a plain straight-line goto is used.
REST_VELOCITY = 1e-9
#: Normalised times at which a candidate duration is checked.
_GRID = np.linspace(0.0, 1.0, 601)
_GRID_MARGIN = 1.0 + 1e-3


def _quintic(x0: FloatArray, v0: FloatArray, a0: FloatArray, x1: FloatArray) -> FloatArray:
    """Coefficients (6, 3) of the quintic ``x(tau)`` from ``(x0, v0, a0)`` to ``(x1, 0, 0)``."""
    h = x1 - x0
    return np.array([x0, v0, 0.5 * a0, 10 * h - 6 * v0 - 1.5 * a0,
                     -15 * h + 8 * v0 + 1.5 * a0, 6 * h - 3 * v0 - 0.5 * a0])


def _evaluate(coefficients: FloatArray, tau: FloatArray) -> tuple[FloatArray, FloatArray,
                                                                   FloatArray]:
    """``x, x', x''`` (each (n, 3)) of a quintic at normalised times ``tau`` (n,)."""
    t = tau[:, None]
    c = coefficients
    x = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))))
    dx = c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])))
    ddx = 2 * c[2] + t * (6 * c[3] + t * (12 * c[4] + t * 20 * c[5]))
    return x, dx, ddx


def _skew(v: FloatArray) -> FloatArray:
    """Skew matrices (n, 3, 3) of vectors (n, 3)."""
    z = np.zeros(v.shape[0])
    return np.stack([np.stack([z, -v[:, 2], v[:, 1]], -1), np.stack([v[:, 2], z, -v[:, 0]], -1),
                     np.stack([-v[:, 1], v[:, 0], z], -1)], -2)


def _jacobian_terms(psi: FloatArray, psi_dot: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Right Jacobian ``J_r(psi)`` of SO(3) and its time derivative, each (n, 3, 3).

    ``J_r = I - a S(psi) + b S(psi)^2`` with ``a = (1 - cos th) / th^2``,
    ``b = (th - sin th) / th^3``, ``th = |psi|`` (Chirikjian 2011, eq. 10.86);
    for ``q = q0 (x) exp(psi)`` the body angular velocity is ``J_r psi'``.
    """
    theta = np.linalg.norm(psi, axis=1)
    small = theta < 1e-4
    th = np.where(small, 1.0, theta)
    th2 = th * th
    a = np.where(small, 0.5 - theta**2 / 24, (1 - np.cos(th)) / th2)
    b = np.where(small, 1.0 / 6 - theta**2 / 120, (th - np.sin(th)) / (th2 * th))
    da = np.where(small, -theta / 12, (th * np.sin(th) - 2 * (1 - np.cos(th))) / (th2 * th))
    db = np.where(small, -theta / 60,
                  (3 * np.sin(th) - 2 * th - th * np.cos(th)) / (th2 * th2))
    theta_dot = np.where(small, 0.0, np.einsum("ij,ij->i", psi, psi_dot) / th)
    s, s_dot = _skew(psi), _skew(psi_dot)
    s2 = s @ s
    eye = np.eye(3)[None]
    jac = eye - a[:, None, None] * s + b[:, None, None] * s2
    jac_dot = (-(da * theta_dot)[:, None, None] * s - a[:, None, None] * s_dot
               + (db * theta_dot)[:, None, None] * s2
               + b[:, None, None] * (s_dot @ s + s @ s_dot))
    return jac, jac_dot


def _rotations(psi: FloatArray) -> FloatArray:
    """``R(exp(psi))`` (n, 3, 3) by Rodrigues' formula."""
    theta = np.linalg.norm(psi, axis=1)
    small = theta < 1e-8
    th = np.where(small, 1.0, theta)
    s = _skew(psi)
    sa = np.where(small, 1.0, np.sin(th) / th)
    ca = np.where(small, 0.5, (1 - np.cos(th)) / (th * th))
    return np.eye(3)[None] + sa[:, None, None] * s + ca[:, None, None] * (s @ s)


class GotoFromMotion(TimedTrajectory):
    """Move from a moving reference sample to a pose at rest, continuous to acceleration.

    Position: per NED axis the quintic on ``tau = t / T`` that starts at the
    sample's position, velocity and acceleration and ends at the target at
    rest. Attitude: ``q(t) = q0 (x) exp(psi(t))`` with a quintic rotation vector
    ``psi`` from 0 to ``phi = 2 ln(q0* q1)`` (shortest arc), starting with
    ``psi' = omega0`` and ``psi'' = omega0_dot`` (exact, because ``J_r(0) = I``
    and ``J_r'(0) psi' = -1/2 psi' x psi' = 0``). Body rates
    ``omega = J_r(psi) psi'`` and ``omega' = J_r psi'' + J_r' psi'`` with the
    right Jacobian of SO(3). With the sample at rest this is exactly
    :class:`~auv_control.trajectories.goto.Goto`.
    """

    def __init__(self, start: ReferenceSample, target: Pose, duration: float, *,
                 rotation: ArrayLike | None = None) -> None:
        if not (math.isfinite(duration) and duration > 0.0):
            raise TrajectoryError(f"re-plan duration must be finite and > 0, got {duration}")
        self.start = start
        self.target = make_pose(*target, name="re-plan target")
        self.duration = float(duration)
        q0 = quat.normalize(start.quaternion)
        rot = quat.rotation_matrix(q0)
        v_ned, a_ned = _world_motion(start)
        if rotation is None:
            q_rel = quat.multiply(quat.conjugate(q0), self.target.quaternion)
            phi = quat.log(q_rel if q_rel[0] >= 0.0 else -q_rel)
        else:
            phi = np.asarray(rotation, dtype=float).reshape(3)
        big_t = self.duration
        self.q0 = q0
        self.rotation0 = rot
        self.position_coefficients = _quintic(np.asarray(start.position, dtype=float),
                                              v_ned * big_t, a_ned * big_t**2,
                                              self.target.position)
        self.attitude_coefficients = _quintic(np.zeros(3), start.velocity[3:] * big_t,
                                              start.acceleration[3:] * big_t**2, phi)

    def body_motion(self, tau: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Body velocity and acceleration (each (n, 6)) at normalised times ``tau``."""
        tau = np.asarray(tau, dtype=float).reshape(-1)
        big_t = self.duration
        _, dp, ddp = _evaluate(self.position_coefficients, tau)
        psi, dpsi, ddpsi = _evaluate(self.attitude_coefficients, tau)
        dp, ddp, dpsi, ddpsi = dp / big_t, ddp / big_t**2, dpsi / big_t, ddpsi / big_t**2
        jac, jac_dot = _jacobian_terms(psi, dpsi)
        omega = np.einsum("nij,nj->ni", jac, dpsi)
        omega_dot = np.einsum("nij,nj->ni", jac, ddpsi) + np.einsum("nij,nj->ni", jac_dot, dpsi)
        rot_t = np.transpose(self.rotation0[None] @ _rotations(psi), (0, 2, 1))
        v_b = np.einsum("nij,nj->ni", rot_t, dp)
        a_b = np.einsum("nij,nj->ni", rot_t, ddp) - np.cross(omega, v_b)
        return np.hstack([v_b, omega]), np.hstack([a_b, omega_dot])

    def _sample(self, t: float) -> ReferenceSample:
        tau = np.array([min(1.0, max(0.0, t / self.duration))])
        big_t = self.duration
        p, dp, ddp = _evaluate(self.position_coefficients, tau)
        psi, dpsi, ddpsi = _evaluate(self.attitude_coefficients, tau)
        dpsi, ddpsi = dpsi / big_t, ddpsi / big_t**2
        jac, jac_dot = _jacobian_terms(psi, dpsi)
        omega = jac[0] @ dpsi[0]
        omega_dot = jac[0] @ ddpsi[0] + jac_dot[0] @ dpsi[0]
        q = quat.multiply(self.q0, quat.exp(psi[0]))
        return sample_from_world(p[0], q, dp[0] / big_t, ddp[0] / big_t**2, omega, omega_dot)


def _world_motion(sample: ReferenceSample) -> tuple[FloatArray, FloatArray]:
    """NED velocity and acceleration of a sample (the inverse of ``sample_from_world``)."""
    rot = quat.rotation_matrix(sample.quaternion)
    v_b, omega = sample.velocity[:3], sample.velocity[3:]
    return rot @ v_b, rot @ (sample.acceleration[:3] + np.cross(omega, v_b))


def stopping(start: ReferenceSample, duration: float) -> GotoFromMotion:
    """Smooth stop of the sample's motion in ``duration`` s, without a goal.

    The quintic of :class:`GotoFromMotion` with the end chosen as
    ``x1 = x0 + v0 T / 2 + a0 T^2 / 12`` (and likewise for the rotation vector
    with ``omega0``, ``omega0_dot``): its quintic coefficient vanishes and, for
    ``a0 = 0``, the speed falls monotonically as ``v0 (1 - 3 tau^2 + 2 tau^3)``.
    """
    v_ned, a_ned = _world_motion(start)
    big_t = float(duration)
    position = np.asarray(start.position, dtype=float) + v_ned * big_t / 2 + a_ned * big_t**2 / 12
    rotation = start.velocity[3:] * big_t / 2 + start.acceleration[3:] * big_t**2 / 12
    attitude = quat.multiply(start.quaternion, quat.exp(rotation))
    return GotoFromMotion(start, Pose(position, attitude), big_t, rotation=rotation)


def _shortest(build, limits: VehicleLimits, v_cap: FloatArray, a_cap: FloatArray, base: float,
              steps: range):
    """Shortest feasible member of ``build(duration)`` (geometric search, then bisection)."""
    previous = None
    for k in steps:
        duration = base * 1.25**k
        if _peak_use(build(duration), limits, v_cap, a_cap) <= 1.0:
            break
        previous = duration
    else:
        return None
    low = previous if previous is not None else 0.5 * duration
    high = duration
    for _ in range(30):
        mid = 0.5 * (low + high)
        if _peak_use(build(mid), limits, v_cap, a_cap) <= 1.0:
            high = mid
        else:
            low = mid
        if high - low < 1e-3 * high:
            break
    return build(high)


def _peak_use(candidate: GotoFromMotion, limits: VehicleLimits, v_cap: FloatArray,
              a_cap: FloatArray) -> float:
    vel, acc = candidate.body_motion(_GRID)
    vel = np.max(np.abs(vel), axis=0) * _GRID_MARGIN
    acc = np.max(np.abs(acc), axis=0) * _GRID_MARGIN
    return float(max(np.max(vel / v_cap), np.max(acc / a_cap)))


def goto_from(start: ReferenceSample, target_pose: Pose | tuple[ArrayLike, ArrayLike],
              vehicle: Vehicle) -> TimedTrajectory:
    """Shortest move from a (possibly moving) reference sample to a pose at rest.

    At rest, this is :func:`~auv_control.trajectories.goto.goto`. Moving, it is a
    :class:`GotoFromMotion` whose duration is the shortest found (geometric
    search, then bisection) keeping every body axis within the vehicle's
    limits, or within the start's own rates where those are already higher.
    If no such move exists (e.g. a turning vehicle whose extrapolated turn
    would put its speed on the sway axis), the motion is first brought to a
    smooth stop (:func:`stopping`, shortest admissible) and a ``goto`` follows.
    If even that breaks the limits (a reference far beyond them), the move is a
    ``goto`` from the sample's pose at rest: the one case with a velocity step.
    """
    target = make_pose(*target_pose, name="re-plan target")
    moving = np.max(np.abs(np.concatenate([start.velocity, start.acceleration])))
    if moving <= REST_VELOCITY:
        return goto((start.position, start.quaternion), target, vehicle)
    limits = vehicle.limits
    v_cap = np.maximum(limits.max_velocity, np.abs(start.velocity) * _GRID_MARGIN**2)
    a_cap = np.maximum(limits.max_acceleration, np.abs(start.acceleration) * _GRID_MARGIN**2)
    base = max(1.0, minimum_duration(Pose(start.position, start.quaternion), target, limits))
    direct = _shortest(lambda d: GotoFromMotion(start, target, d), limits, v_cap, a_cap, base,
                       range(-6, 12))
    if direct is not None:
        return direct
    # the motion cannot be bent towards the target within the limits: stop, then go
    stop = _shortest(lambda d: stopping(start, d), limits, v_cap, a_cap, 1.0, range(-8, 30))
    if stop is None:
        # even a stop breaks the limits (a reference far beyond them): start at rest
        return goto((start.position, start.quaternion), target, vehicle)
    return Chain([stop, goto(stop.target, target, vehicle)])


def waypoints_from(start: ReferenceSample, poses: Sequence[Pose | tuple[ArrayLike, ArrayLike]],
                   vehicle: Vehicle) -> TimedTrajectory:
    """Chained moves through ``poses`` (at least one) starting from a reference sample."""
    if not poses:
        raise TrajectoryError("waypoints_from needs at least one pose")
    checked = [make_pose(*p, name=f"waypoint {k}") for k, p in enumerate(poses)]
    first = goto_from(start, checked[0], vehicle)
    rest = [goto(a, b, vehicle) for a, b in zip(checked[:-1], checked[1:], strict=True)]
    return Chain([first, *rest]) if rest else first

"""Common pieces of the scenarios: errors, poses, time handling, chaining, hold."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_control.reference import ReferenceSample, Trajectory, hold_sample
from auv_dynamics import quaternion as quat
from auv_dynamics.vehicle import VehicleLimits

FloatArray = NDArray[np.float64]


class TrajectoryError(ValueError):
    """A trajectory cannot be built or sampled (the message names the parameter at fault)."""


class Pose(NamedTuple):
    """A pose in the math's frames: NED position (m) and attitude ``[w, x, y, z]`` body->NED."""

    position: FloatArray
    quaternion: FloatArray


def make_pose(position: ArrayLike, quaternion: ArrayLike, *, name: str = "pose") -> Pose:
    """A validated copy of a pose: finite 3-vector position and a normalised quaternion."""
    p = np.array(position, dtype=float).reshape(-1)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise TrajectoryError(f"{name} position must be 3 finite numbers, got {p.tolist()}")
    try:
        q = quat.normalize(quaternion)
    except quat.QuaternionError as exc:
        raise TrajectoryError(f"{name} quaternion: {exc}") from exc
    return Pose(p, q)


def pose_from_yaw(position: ArrayLike, yaw: float, *, name: str = "pose") -> Pose:
    """A level pose at ``position`` (NED, m) with heading ``yaw`` (rad)."""
    return make_pose(position, quat.from_euler(0.0, 0.0, float(yaw)), name=name)


def yaw_quaternion(yaw: float) -> FloatArray:
    """Quaternion ``cos(yaw/2) + k sin(yaw/2)`` of a pure heading (paper 000, eq. 23)."""
    return np.array([math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)])


def check_time(t: float) -> float:
    """``t`` as a float, refusing NaN or inf with :class:`TrajectoryError`."""
    value = float(t)
    if not math.isfinite(value):
        raise TrajectoryError(f"sample time must be finite, got {t!r}")
    return value


class TimedTrajectory(ABC):
    """Base of the analytic scenarios: rest before 0, motion on ``[0, duration]``, rest after.

    Subclasses set ``duration`` and implement ``_sample(t)`` for
    ``0 <= t <= duration``. Before the start the sample is the initial pose at
    rest; after ``duration`` it is the final pose at rest.
    """

    duration: float = 0.0

    @abstractmethod
    def _sample(self, t: float) -> ReferenceSample:
        """Desired motion for ``0 <= t <= duration``."""

    def sample(self, t: float) -> ReferenceSample:
        """Desired motion at ``t`` seconds since the plan start."""
        t = check_time(t)
        if t < 0.0:
            first = self._sample(0.0)
            return hold_sample(first.position, first.quaternion)
        if t >= self.duration:
            last = self._sample(self.duration)
            return hold_sample(last.position, last.quaternion)
        return self._sample(t)


class Hold(TimedTrajectory):
    """Station keeping: the same pose at rest for ever (``duration = inf``)."""

    def __init__(self, pose: Pose) -> None:
        self.pose = make_pose(pose[0], pose[1], name="hold pose")
        self.duration = math.inf

    def _sample(self, t: float) -> ReferenceSample:
        return hold_sample(self.pose.position, self.pose.quaternion)

    def sample(self, t: float) -> ReferenceSample:
        """The held pose at rest, whatever ``t``."""
        check_time(t)
        return self._sample(0.0)


class Chain(TimedTrajectory):
    """Trajectories played one after the other; each starts where the previous ended.

    The segment times are local: segment ``k`` is sampled at ``t - t_k`` where
    ``t_k`` is the sum of the durations before it. Only the last segment may be
    open-ended.
    """

    def __init__(self, segments: Sequence[Trajectory]) -> None:
        if not segments:
            raise TrajectoryError("a chain needs at least one segment")
        for k, seg in enumerate(segments[:-1]):
            if not math.isfinite(seg.duration):
                raise TrajectoryError(f"segment {k} of a chain is open-ended; only the last may be")
        self.segments: tuple[Trajectory, ...] = tuple(segments)
        starts = np.concatenate(([0.0], np.cumsum([s.duration for s in segments[:-1]])))
        self.starts: FloatArray = starts
        self.duration = float(starts[-1] + segments[-1].duration)

    def _sample(self, t: float) -> ReferenceSample:
        index = int(np.searchsorted(self.starts, t, side="right")) - 1
        index = max(0, min(index, len(self.segments) - 1))
        # a zero-length segment is skipped by the search (equal starts)
        return self.segments[index].sample(t - float(self.starts[index]))


def body_peaks(trajectory: Trajectory, times: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Largest ``|velocity|`` and ``|acceleration|`` per body axis over the given times."""
    vel = np.zeros(6)
    acc = np.zeros(6)
    for t in np.asarray(times, dtype=float).reshape(-1):
        s = trajectory.sample(float(t))
        vel = np.maximum(vel, np.abs(s.velocity))
        acc = np.maximum(acc, np.abs(s.acceleration))
    return vel, acc


AXES = ("surge", "sway", "heave", "roll rate", "pitch rate", "yaw rate")


def limit_violations(trajectory: Trajectory, limits: VehicleLimits, *, step: float = 0.05,
                     margin: float = 1e-6) -> list[str]:
    """Human-readable list of the body limits the trajectory exceeds (empty if none).

    Samples the (finite) trajectory every ``step`` seconds and compares the
    per-axis peaks with ``limits.max_velocity`` and ``limits.max_acceleration``,
    and the depth with ``[0, limits.max_depth]``.
    """
    if not math.isfinite(trajectory.duration):
        times = np.array([0.0])
    else:
        n = max(2, int(math.ceil(trajectory.duration / step)) + 1)
        times = np.linspace(0.0, trajectory.duration, n)
    vel, acc = body_peaks(trajectory, times)
    out = []
    for i, axis in enumerate(AXES):
        if vel[i] > limits.max_velocity[i] * (1 + margin) + margin:
            out.append(f"{axis} velocity {vel[i]:.3g} > limit {limits.max_velocity[i]:.3g}")
        if acc[i] > limits.max_acceleration[i] * (1 + margin) + margin:
            out.append(f"{axis} acceleration {acc[i]:.3g} > limit {limits.max_acceleration[i]:.3g}")
    depths = [trajectory.sample(float(t)).position[2] for t in times]
    if min(depths) < -margin or max(depths) > limits.max_depth + margin:
        out.append(f"depth leaves [0, {limits.max_depth:g}] m: "
                   f"{min(depths):.3g}..{max(depths):.3g}")
    return out

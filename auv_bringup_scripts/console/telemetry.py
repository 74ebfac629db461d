"""What the page shows, worked out from the latest messages (numpy only, no ROS).

Angles leave here in degrees (the user interface), positions as north / east /
depth in metres; the state vectors come in as the math has them (NED / FRD,
quaternion ``[w, x, y, z]``).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from auv_dynamics import quaternion as quat
from auv_dynamics.state import LINEAR_VELOCITY, POSITION, QUATERNION

#: A stamp within this many seconds of the wall clock is taken as a wall-clock stamp.
WALL_STAMP_WINDOW_S = 30.0


def _round(value: float, digits: int) -> float | None:
    return round(float(value), digits) if math.isfinite(value) else None


def pose_summary(x: ArrayLike) -> dict[str, float | None]:
    """North, east, depth (m), roll, pitch, heading (deg, heading in [0, 360)) and speed
    (m/s, body linear velocity norm) of a state ``[p_ned, q, nu]``."""
    s = np.asarray(x, dtype=float).reshape(13)
    roll, pitch, yaw = (math.degrees(a) for a in quat.to_euler(s[QUATERNION]))
    return {"n": _round(s[0], 4), "e": _round(s[1], 4), "d": _round(s[2], 4),
            "roll": _round(roll, 3), "pitch": _round(pitch, 3),
            "heading": _round(yaw % 360.0, 3),
            "speed": _round(float(np.linalg.norm(s[LINEAR_VELOCITY])), 4)}


def reference_summary(position_ned: ArrayLike, q_ned_frd: ArrayLike) -> dict[str, float | None]:
    """North, east, depth and heading of a reference pose."""
    p = np.asarray(position_ned, dtype=float).reshape(3)
    yaw = math.degrees(float(quat.to_euler(q_ned_frd)[2]))
    return {"n": _round(p[0], 4), "e": _round(p[1], 4), "d": _round(p[2], 4),
            "heading": _round(yaw % 360.0, 3)}


def estimate_error(truth: ArrayLike, estimate: ArrayLike) -> dict[str, float | None]:
    """Position error norm (m) and heading error (deg, wrapped to [-180, 180)) of an
    estimate against the ground truth."""
    a, b = np.asarray(truth, dtype=float), np.asarray(estimate, dtype=float)
    dyaw = math.degrees(float(quat.to_euler(b[QUATERNION])[2] - quat.to_euler(a[QUATERNION])[2]))
    return {"position": _round(float(np.linalg.norm(b[POSITION] - a[POSITION])), 4),
            "heading": _round((dyaw + 180.0) % 360.0 - 180.0, 3)}


def rounded(values: Iterable[float], digits: int = 3) -> list[float | None]:
    """A list of floats for JSON (NaN/inf as null)."""
    return [_round(v, digits) for v in values]


class RealTimeFactor:
    """Simulated seconds per wall second over the last ``window_s`` of samples."""

    def __init__(self, window_s: float = 2.0) -> None:
        self.window_ns = int(window_s * 1e9)
        self._samples: deque[tuple[int, int]] = deque()

    def add(self, wall_ns: int, stamp_ns: int) -> None:
        """Record the newest stamp seen at wall time ``wall_ns``."""
        if self._samples and stamp_ns < self._samples[-1][1]:
            self._samples.clear()  # the clock went back (a replay or a new run)
        self._samples.append((wall_ns, stamp_ns))
        while len(self._samples) > 2 and wall_ns - self._samples[0][0] > self.window_ns:
            self._samples.popleft()

    def value(self) -> float | None:
        """The factor, or None before two samples a tenth of a second apart."""
        if len(self._samples) < 2:
            return None
        (w0, s0), (w1, s1) = self._samples[0], self._samples[-1]
        if w1 - w0 < 100_000_000:
            return None
        return (s1 - s0) / (w1 - w0)


class LatencyStats:
    """Percentiles of the last ``size`` page-update latencies (ms)."""

    def __init__(self, size: int = 2000) -> None:
        self._values: deque[float] = deque(maxlen=size)

    def add(self, milliseconds: float) -> None:
        """Add one latency."""
        if math.isfinite(milliseconds) and milliseconds >= 0.0:
            self._values.append(milliseconds)

    def summary(self) -> dict[str, float | int | None]:
        """``{n, p50, p95, max}`` in ms (None while empty)."""
        if not self._values:
            return {"n": 0, "p50": None, "p95": None, "max": None}
        v = np.fromiter(self._values, dtype=float)
        return {"n": int(v.size), "p50": round(float(np.percentile(v, 50)), 2),
                "p95": round(float(np.percentile(v, 95)), 2), "max": round(float(v.max()), 2)}


def latency_ms(now_ns: int, stamp_ns: int, receipt_ns: int) -> float:
    """Latency of a shown value: from its stamp when that is a wall-clock stamp (real
    clock: the publisher's time), else from the console's receipt (simulated time)."""
    if abs(now_ns - stamp_ns) < WALL_STAMP_WINDOW_S * 1e9:
        return (now_ns - stamp_ns) * 1e-6
    return (now_ns - receipt_ns) * 1e-6


def plan_points(sample: Any, duration: float, *, points: int = 200,
                horizon_s: float = 600.0) -> list[list[float | None]]:
    """``[[n, e, d], ...]`` of a plan, sampled evenly over its first ``horizon_s`` seconds.

    ``sample(t)`` returns the reference sample at plan time ``t`` (with ``position``).
    """
    end = min(duration, horizon_s) if math.isfinite(duration) else horizon_s
    times = np.linspace(0.0, max(end, 0.0), points if end > 0.0 else 1)
    return [rounded(sample(float(t)).position, 3) for t in times]


def generic(value: Any, depth: int = 0) -> Any:
    """A JSON-ready view of any ROS message (fields by name), bounded in depth and size."""
    if depth > 4:
        return "..."
    fields = getattr(value, "get_fields_and_field_types", None)
    if fields is not None:
        return {name: generic(getattr(value, name), depth + 1) for name in fields()}
    if isinstance(value, bytes | bytearray):
        return list(value[:32])
    if isinstance(value, str | bool | int) or value is None:
        return value
    if isinstance(value, float):
        return _round(value, 4)
    if isinstance(value, Sequence) or hasattr(value, "tolist"):
        items = list(value)[:32]
        return [generic(v, depth + 1) for v in items]
    return str(value)

"""The AUVDH's docking hoop: its geometry, its actuator and the capture judge.

Geometry (a vehicle file's ``hoop:`` section, body FRD of the host): a ring of
radius ``R`` centred at ``c``, its plane normal to the unit ``entry direction``
``n`` (the way the incoming AUV travels through it). The shipped reading of
paper 001 (AUVDH 1.5 x 1 x 1.7 m) is in ``vehicles/auvdh.yaml``.

Capture (judged from the true states of both vehicles, two samples at a time):
the AUV's centre, in the host frame ``d(t) = R_h^T (p_auv - p_host) - c``,
crosses the hoop plane in the entry direction (``n.d`` from < 0 to >= 0); the
crossing is interpolated linearly between the samples (time, point, both
velocities). A crossing farther than ``passage_radius_m`` from the centre is not
a passage. It is a capture when, at that time, the hoop is fully deployed, the
lateral offset (the in-plane distance from the centre) is at most
``R - target_half_width_m`` and the heading misalignment (the horizontal angle
between the AUV's forward axis and ``n`` in NED) is within the bound.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_dynamics import quaternion as quat
from auv_dynamics.state import LINEAR_VELOCITY, POSITION, QUATERNION

FloatArray = NDArray[np.float64]

HOOP_KEYS = ("centre", "radius_m", "entry_direction", "deploy_time_s", "target_half_width_m",
             "max_heading_misalignment_deg", "passage_radius_m")


class HoopConfigError(ValueError):
    """A ``hoop`` parameter is invalid (the message names the key)."""


@dataclass(frozen=True)
class HoopGeometry:
    """The hoop in the host's body frame and its capture bounds (SI, radians)."""

    centre: tuple[float, float, float] = (0.9, 0.0, 0.0)  #: m, FRD from the host CG
    radius_m: float = 0.5  #: m
    entry_direction: tuple[float, float, float] = (-1.0, 0.0, 0.0)  #: unit FRD
    deploy_time_s: float = 8.0  #: s
    target_half_width_m: float = 0.235  #: m
    max_heading_misalignment: float = math.radians(15.0)  #: rad
    passage_radius_m: float = 5.0  #: m

    def __post_init__(self) -> None:
        c = np.asarray(self.centre, dtype=float)
        n = np.asarray(self.entry_direction, dtype=float)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise HoopConfigError(f"hoop.centre must be 3 finite numbers, got {self.centre}")
        if n.shape != (3,) or not np.isfinite(np.linalg.norm(n)) or np.linalg.norm(n) < 1e-9:
            raise HoopConfigError(f"hoop.entry_direction must be a non-zero 3-vector, "
                                  f"got {self.entry_direction}")
        object.__setattr__(self, "entry_direction", tuple(float(v) for v in n / np.linalg.norm(n)))
        for key in ("radius_m", "passage_radius_m"):
            if not (math.isfinite(getattr(self, key)) and getattr(self, key) > 0.0):
                raise HoopConfigError(f"hoop.{key} must be positive, got {getattr(self, key)}")
        for key in ("deploy_time_s", "target_half_width_m", "max_heading_misalignment"):
            if not (math.isfinite(getattr(self, key)) and getattr(self, key) >= 0.0):
                raise HoopConfigError(f"hoop.{key} must be >= 0, got {getattr(self, key)}")
        if self.target_half_width_m >= self.radius_m:
            raise HoopConfigError(f"hoop.target_half_width_m ({self.target_half_width_m}) must be "
                                  f"below radius_m ({self.radius_m}): nothing would fit")

    @property
    def capture_radius(self) -> float:
        """Largest lateral offset of the AUV's centre that still captures, m."""
        return self.radius_m - self.target_half_width_m

    def centre_ned(self, host_position: ArrayLike, host_quaternion: ArrayLike) -> FloatArray:
        """The hoop centre in NED for a host pose."""
        return np.asarray(host_position, dtype=float) + quat.rotation_matrix(
            np.asarray(host_quaternion, dtype=float)) @ np.asarray(self.centre)

    def host_yaw_facing(self, travel_yaw: float) -> float:
        """Host heading (rad) that puts the entry direction along a horizontal travel ``yaw``."""
        n = self.entry_direction
        return _wrap(travel_yaw - math.atan2(n[1], n[0]))


def hoop_geometry(section: Mapping[str, Any], source: str = "<vehicle>") -> HoopGeometry:
    """:class:`HoopGeometry` from a vehicle file's ``hoop:`` mapping (angle in degrees there)."""
    unknown = sorted(set(section) - set(HOOP_KEYS))
    if unknown:
        raise HoopConfigError(f"{source}: unknown hoop key(s) {unknown}; known: {HOOP_KEYS}")
    kwargs: dict[str, Any] = {}
    try:
        for key, value in section.items():
            if key in ("centre", "entry_direction"):
                kwargs[key] = tuple(float(v) for v in value)
            elif key == "max_heading_misalignment_deg":
                kwargs["max_heading_misalignment"] = math.radians(float(value))
            else:
                kwargs[key] = float(value)
        return HoopGeometry(**kwargs)
    except (TypeError, ValueError) as exc:
        raise HoopConfigError(f"{source}: hoop: {exc}") from exc


class HoopState(enum.Enum):
    """What the hoop actuator is doing."""

    STOWED = "stowed"
    DEPLOYING = "deploying"
    DEPLOYED = "deployed"
    STOWING = "stowing"


class HoopActuator:
    """Deterministic actuator: the deploy fraction moves at ``1 / deploy_time_s`` to its command.

    ``fraction`` 0 is stowed (open), 1 deployed (closed round the path, ready to capture).
    """

    def __init__(self, deploy_time_s: float) -> None:
        if not (math.isfinite(deploy_time_s) and deploy_time_s >= 0.0):
            raise HoopConfigError(f"hoop.deploy_time_s must be >= 0, got {deploy_time_s}")
        self.deploy_time_s = float(deploy_time_s)
        self.fraction = 0.0
        self.command = False
        self.deployed_since: float | None = None  #: s, time it became fully deployed

    @property
    def state(self) -> HoopState:
        """The actuator's state."""
        if self.fraction >= 1.0:
            return HoopState.DEPLOYED
        if self.fraction <= 0.0 and not self.command:
            return HoopState.STOWED
        return HoopState.DEPLOYING if self.command else HoopState.STOWING

    def step(self, t: float, dt: float, command: bool) -> HoopState:
        """Advance from ``t`` to ``t + dt`` with the deploy ``command``; the new state."""
        self.command = bool(command)
        rate = math.inf if self.deploy_time_s == 0.0 else 1.0 / self.deploy_time_s
        target = 1.0 if self.command else 0.0
        before = self.fraction
        if target > before:
            self.fraction = min(1.0, before + rate * dt)
            if self.fraction >= 1.0:
                # the moment it completed inside the step
                done = t + (1.0 - before) / rate if math.isfinite(rate) else t
                self.deployed_since = done
        elif target < before:
            self.fraction = max(0.0, before - rate * dt)
            self.deployed_since = None
        return self.state

    def deployed_at(self, t: float) -> bool:
        """Whether the hoop was fully deployed at ``t``."""
        return self.deployed_since is not None and t >= self.deployed_since - 1e-12


@dataclass(frozen=True)
class Passage:
    """The AUV's crossing of the hoop plane and the judge's verdict."""

    time: float  #: s
    lateral_offset_m: float  #: in-plane distance of the AUV centre from the hoop centre
    heading_misalignment_deg: float  #: signed horizontal angle AUV forward vs entry direction
    relative_speed_mps: float  #: |v_auv - v_host| (NED) at the crossing
    hoop_margin_s: float  #: time from fully deployed to the passage (NaN: not deployed)
    captured: bool
    reason: str  #: "captured" or why not


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class CaptureJudge:
    """Watches the AUV against the hoop sample by sample; reports each passage."""

    def __init__(self, geometry: HoopGeometry) -> None:
        self.geometry = geometry
        self._last: tuple[float, float, FloatArray, FloatArray, FloatArray] | None = None

    def _relative(self, host_x: FloatArray, auv_x: FloatArray) -> tuple[float, FloatArray]:
        rot = quat.rotation_matrix(host_x[QUATERNION])
        d = rot.T @ (auv_x[POSITION] - host_x[POSITION]) - np.asarray(self.geometry.centre)
        return float(np.asarray(self.geometry.entry_direction) @ d), d

    def update(self, t: float, host_x: ArrayLike, auv_x: ArrayLike,
               hoop: HoopActuator) -> Passage | None:
        """Feed the true states ``[p, q, nu]`` at ``t``; a :class:`Passage` when one happened."""
        hx = np.asarray(host_x, dtype=float)
        ax = np.asarray(auv_x, dtype=float)
        s, d = self._relative(hx, ax)
        last, self._last = self._last, (t, s, d, hx, ax)
        if last is None or not (last[1] < 0.0 <= s):
            return None
        t0, s0, d0, hx0, ax0 = last
        f = s0 / (s0 - s)
        return self.judge(t0 + f * (t - t0), d0 + f * (d - d0), hx0 + f * (hx - hx0),
                          ax0 + f * (ax - ax0), hoop)

    def judge(self, t: float, d: FloatArray, host_x: FloatArray, auv_x: FloatArray,
              hoop: HoopActuator) -> Passage | None:
        """The verdict for a crossing at ``t`` with the AUV at ``d`` (host FRD, from the centre)."""
        g = self.geometry
        n = np.asarray(g.entry_direction)
        lateral = float(np.linalg.norm(d - (n @ d) * n))
        if lateral > g.passage_radius_m:
            return None
        r_host = quat.rotation_matrix(quat.normalize(host_x[QUATERNION]))
        r_auv = quat.rotation_matrix(quat.normalize(auv_x[QUATERNION]))
        n_ned = r_host @ n
        fwd = r_auv[:, 0]
        misalign = _wrap(math.atan2(fwd[1], fwd[0]) - math.atan2(n_ned[1], n_ned[0]))
        v_rel = r_auv @ auv_x[LINEAR_VELOCITY] - r_host @ host_x[LINEAR_VELOCITY]
        deployed = hoop.deployed_at(t)
        margin = t - hoop.deployed_since if deployed else math.nan
        if not deployed:
            reason = "hoop not deployed"
        elif lateral > g.capture_radius:
            reason = f"outside the opening ({lateral:.2f} m > {g.capture_radius:.2f} m)"
        elif abs(misalign) > g.max_heading_misalignment:
            reason = (f"misaligned ({math.degrees(misalign):.1f} deg, bound "
                      f"{math.degrees(g.max_heading_misalignment):.1f} deg)")
        else:
            reason = "captured"
        return Passage(t, lateral, math.degrees(misalign), float(np.linalg.norm(v_rel)), margin,
                       reason == "captured", reason)

"""The AUVDH's heading in a current near what it holds: the bias within the bound, the wait.

A holding polar (``(direction the current flows towards, deg from the bow,
0..180; holdable m/s)``, :func:`auv_control.capability.holdable_polar`; the
vehicle symmetric port/starboard) says how strong a current the AUVDH holds
at rest, level, by the current's direction off its bow (paper 001's AUVDH:
1.02-1.33 m/s, 0.93 m/s near broadside). Two choices follow from it:

* :func:`heading_bias`: a turn off the heading that faces the AUV's path, by
  at most a given bound, to where it holds the most. Only when the current
  takes more than half the thrust facing the path: drag grows with the square
  of the speed, so that share is ``(|c| / holding)^2``. With more than half
  left for the manoeuvre, the turn would spend misalignment margin for nothing.
* :func:`waiting_turn`: if even so the AUVDH cannot hold the current facing
  the path, the heading within 90 deg of it where it holds most. It waits
  there and turns to face only for the passage.

The ring is one-way: it sits ahead of the bow inside the frame's outline, so
an AUV from astern would meet the frame first. Turning the AUVDH round to take
the hoop the other way is not an option.

:func:`vehicle_polar` and :func:`face_lead` give a vehicle's polar and the
lead of the final turn, from its model and limits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from auv_control.capability import holdable_polar
from auv_control.trajectories import Pose
from auv_control.trajectories.goto import minimum_duration
from auv_dynamics import quaternion as quat
from auv_dynamics.vehicle import Vehicle

Polar = Sequence[tuple[float, float]]


def vehicle_polar(vehicle: Vehicle, step_deg: float = 2.5) -> tuple[tuple[float, float], ...]:
    """The vehicle's holdable current by the direction it flows (0..180 deg from the bow,
    :func:`auv_control.capability.holdable_polar`; about 2 s for the AUVDH)."""
    directions = np.arange(0.0, 180.0 + step_deg / 2, step_deg)
    speeds = holdable_polar(vehicle, directions)
    return tuple((float(d), float(v)) for d, v in zip(directions, speeds, strict=True))


def face_lead(vehicle: Vehicle) -> float:
    """s before the arrival to turn to face the path: twice the shortest quarter turn
    within the vehicle's limits (:func:`auv_control.trajectories.goto.minimum_duration`),
    the turn and as long again for the position loop to settle after it."""
    return 2.0 * minimum_duration(Pose(np.zeros(3), quat.IDENTITY),
                                  Pose(np.zeros(3), quat.from_euler(0.0, 0.0, math.pi / 2)),
                                  vehicle.limits)


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def holding(polar: Polar, current_ned: ArrayLike | None, yaw: float) -> float:
    """Current (m/s) the vehicle holds at heading ``yaw`` (rad) in the direction of
    ``current_ned``; NaN without a polar or a current."""
    if current_ned is None or not polar:
        return math.nan
    c = np.asarray(current_ned, dtype=float)
    relative = abs(math.degrees(_wrap(math.atan2(c[1], c[0]) - yaw)))
    table = np.asarray(polar, dtype=float)
    return float(np.interp(relative, table[:, 0], table[:, 1]))


def _best_turn(polar: Polar, current_ned: ArrayLike, yaw: float, limit_deg: float,
               step_deg: float) -> float:
    """The turn (rad, within +-``limit_deg``) where it holds most; among equals the smallest."""
    magnitudes = np.arange(0.0, limit_deg + 1e-9, step_deg)
    turns = [0.0] + [sign * float(m) for m in magnitudes[1:] for sign in (-1.0, 1.0)]
    best = max(turns, key=lambda d: holding(polar, current_ned, yaw + math.radians(d)))
    return math.radians(float(best))


def heading_bias(polar: Polar, current_ned: ArrayLike | None, facing_yaw: float,
                 bound: float) -> float:
    """Turn (rad) off ``facing_yaw`` within +-``bound`` (rad) to where the vehicle holds
    most of the current, when that takes more than half its thrust; else 0."""
    held = holding(polar, current_ned, facing_yaw)
    if math.isnan(held) or current_ned is None:
        return 0.0
    speed = float(np.hypot(*np.asarray(current_ned, dtype=float)[:2]))
    if speed**2 <= 0.5 * held**2:
        return 0.0
    return _best_turn(polar, current_ned, facing_yaw, math.degrees(bound), 0.5)


def waiting_turn(polar: Polar, current_ned: ArrayLike | None, facing_yaw: float) -> float:
    """``facing_yaw`` if the vehicle holds the current there, else the heading (rad) within
    90 deg of it where it holds most (the smallest turn among equals)."""
    held = holding(polar, current_ned, facing_yaw)
    if math.isnan(held) or current_ned is None:
        return facing_yaw
    if held >= float(np.hypot(*np.asarray(current_ned, dtype=float)[:2])):
        return facing_yaw
    return _wrap(facing_yaw + _best_turn(polar, current_ned, facing_yaw, 90.0, 1.0))

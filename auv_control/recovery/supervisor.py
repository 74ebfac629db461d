"""Recovery supervisor: the AUVDH's mission state machine of paper 001, section 3.3.

Reading of section 3.3 (and Fig. 12): the AUVDH is lowered from the launch
vessel (standby); the mission begins as it descends to mission depth and
steers away from the vessel's aft; it detects the incoming AUV (first good
USBL fixes), aligns with the AUV's incoming path (heading along it, hoop
facing it, sway onto its line), closes (deploys) the hoop when the AUV is about
50 m away or its time to arrival is short (33 s at 1.5 m/s in the paper), and
the AUV passes into the hoop. If the passage fails, a second attempt follows:
the AUVDH does not chase the AUV, it stows the hoop, holds and waits for the
AUV's next approach. After the capture (or the last failed attempt) it
ascends to the surface near the winch. Lost or bad fixes for too long: it
holds, and if they do not come back, ascends (abort).

Phases and transitions (each recorded with its time and reason)::

    standby -> descend -> detect -> align -> capture -> ascend -> done
                                      ^        |  (passage missed)
                                      |        v
                                      +--- reattempt -> ascend (no new approach)
    align / capture --(no good fix for lost_fix_s)--> hold --(back)--> align
                                                      hold --(abort_s)--> ascend

Pure: no ROS. Inputs: relative fixes (:meth:`RecoverySupervisor.fix`) and the
AUVDH's own navigation pose (:meth:`RecoverySupervisor.step`); outputs: a
setpoint pose (NED, ``[w, x, y, z]``) for the AUVDH's trajectory, the hoop
command and the phase.

Its length (about 430 lines): one short method per phase of the one state machine, and the
alignment's geometry, which reads and keeps its state (the data is in
:mod:`auv_control.recovery.mission`, the heading choice in :mod:`auv_control.recovery.heading`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_control.recovery import heading
from auv_control.recovery.line import LineEstimate
from auv_control.recovery.mission import Command, Event, Phase, SupervisorParams, Transition
from auv_control.recovery.track import FixVerdict, TrackEstimator, TrackState
from auv_dynamics import quaternion as quat
from auv_dynamics.hoop import HoopGeometry

FloatArray = NDArray[np.float64]

__all__ = ["Command", "Event", "Phase", "RecoverySupervisor", "SupervisorParams", "Transition"]


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class RecoverySupervisor:
    """The mission state machine with the AUV's track estimator in the loop."""

    def __init__(self, params: SupervisorParams, hoop: HoopGeometry) -> None:
        self.params = params
        self.hoop = hoop
        self.tracker = TrackEstimator(params.track)
        self.phase = Phase.STANDBY
        self.timeline: list[Transition] = []
        self.events: list[Event] = []
        self.attempt = 0
        self.deploy = False
        self.captured = False
        self.detection_range_m = math.nan  #: range of the first confirmed track
        self.setpoint_position = np.asarray(params.launch_position_ned, dtype=float).copy()
        self.setpoint_quaternion = quat.from_euler(0.0, 0.0,
                                                   math.radians(params.vessel_heading_deg))
        self._sent: tuple[FloatArray, float] | None = None
        self._phase_since = 0.0
        self._bad_run = 0
        self._host_position = self.setpoint_position.copy()
        self._current: FloatArray | None = None
        self._anchor: FloatArray | None = None  #: hoop centre when the attempt began
        self._aligned: tuple[FloatArray, float] | None = None  #: the attempt's held setpoint

    def waiting_yaw(self) -> float:
        """Heading while waiting: bow into the current when it is known (above
        ``min_current``), else facing away from the vessel."""
        c = self._current
        if c is not None and float(np.hypot(c[0], c[1])) >= self.params.min_current:
            return math.atan2(-c[1], -c[0])
        return _wrap(math.radians(self.params.vessel_heading_deg) + math.pi)

    # ------------------------------------------------------------------ inputs
    def fix(self, t: float, position_frd: ArrayLike, covariance_frd: ArrayLike,
            host_position: ArrayLike, host_quaternion: ArrayLike) -> FixVerdict:
        """A USBL fix of ping time ``t``: the AUV relative to the host CG (FRD) and its
        covariance, put in NED with the host's navigation pose of that time."""
        rel = np.asarray(position_frd, dtype=float).reshape(-1)
        cov = np.asarray(covariance_frd, dtype=float)
        try:
            rot = quat.rotation_matrix(quat.normalize(np.asarray(host_quaternion, dtype=float)))
            z = np.asarray(host_position, dtype=float) + rot @ rel
            r = rot @ cov @ rot.T
        except (ValueError, quat.QuaternionError):
            z, r = np.full(3, math.nan), np.full((3, 3), math.nan)
        verdict = self.tracker.update(t, z, r)
        if verdict.accepted:
            self._bad_run = 0
            if (math.isnan(self.detection_range_m)
                    and self.tracker.accepted >= self.params.track.confirm_fixes):
                self.detection_range_m = float(np.linalg.norm(rel))
        else:
            self._bad_run += 1
            if self._bad_run == 1:
                self.events.append(Event(t, "warn", f"USBL fix rejected: {verdict.reason}"))
        return verdict

    # ------------------------------------------------------------------ geometry
    def hoop_centre(self, host_position: ArrayLike, host_quaternion: ArrayLike) -> FloatArray:
        """The hoop centre in NED for a host pose."""
        return self.hoop.centre_ned(host_position, host_quaternion)

    def approach(self, track: TrackState, hoop_centre: FloatArray) -> tuple[float, float, float]:
        """``(distance to go along the path, closing speed, range)`` of the AUV to the hoop."""
        v = track.velocity[:2]
        speed = float(np.hypot(*v))
        rng = float(np.linalg.norm(hoop_centre - track.position))
        if speed < 1e-9:
            return math.nan, 0.0, rng
        u = v / speed
        return float((hoop_centre[:2] - track.position[:2]) @ u), speed, rng

    def path_line(self, track: TrackState) -> LineEstimate | None:
        """The fitted straight path, oriented along the track's travel; ``None`` until
        its direction is known to three standard deviations within the heading bound
        (a line less sure than that is no basis for turning the hoop onto it)."""
        line = self.tracker.line.solve()
        if line is None or 3.0 * line.heading_std > self.hoop.max_heading_misalignment:
            return None
        if float(line.direction @ track.velocity[:2]) < 0.0:
            line = LineEstimate(line.point, -line.direction, line.covariance, line.count)
        return line

    def _known_current(self) -> FloatArray | None:
        c = self._current
        if c is None or float(np.hypot(c[0], c[1])) < self.params.min_current:
            return None
        return c

    def holding(self, yaw: float) -> float:
        """Current the AUVDH holds (m/s, :attr:`SupervisorParams.holding_polar`) at heading
        ``yaw`` in the known current's direction; NaN without a polar or a current."""
        return heading.holding(self.params.holding_polar, self._known_current(), yaw)

    def heading_bias(self, facing_yaw: float) -> float:
        """Turn (rad) off the facing heading, within half the hoop's heading bound
        (:func:`auv_control.recovery.heading.heading_bias`). The other half of the bound
        is left to the AUV's own heading error and the path's (known to 3 sigma within
        a third of the bound, :meth:`path_line`)."""
        return heading.heading_bias(self.params.holding_polar, self._known_current(),
                                    facing_yaw, 0.5 * self.hoop.max_heading_misalignment)

    def aligned_pose(self, track: TrackState) -> tuple[FloatArray, float]:
        """Host CG position and heading that put the hoop on the AUV's line, facing it.

        The line is the fit through the approach's fixes (:meth:`path_line`), else
        the track's position and velocity. The hoop centre goes to the foot of the
        perpendicular onto the line from the anchor (where the hoop is, see
        :meth:`_settled`; the station before an attempt): a sideways move, not a
        chase, at the AUV's depth. The heading faces the path, turned by
        :meth:`heading_bias`.
        """
        anchor = self.params.station_ned if self._anchor is None else self._anchor
        line = self.path_line(track)
        if line is not None:
            yaw_travel = math.atan2(line.direction[1], line.direction[0])
            foot = np.array([*line.foot(anchor), track.position[2]])
        else:
            v = track.velocity[:2]
            yaw_travel = math.atan2(v[1], v[0])
            u = np.array([math.cos(yaw_travel), math.sin(yaw_travel), 0.0])
            foot = track.position + u * float((anchor - track.position) @ u)
            foot[2] = track.position[2]
        yaw = self.hoop.host_yaw_facing(yaw_travel)
        yaw = _wrap(yaw + self.heading_bias(yaw))
        offset = quat.rotation_matrix(quat.from_euler(0.0, 0.0, yaw)) @ np.asarray(
            self.hoop.centre)
        return foot - offset, yaw

    # ------------------------------------------------------------------ the machine
    def _go(self, t: float, target: Phase, reason: str) -> None:
        self.timeline.append(Transition(t, self.phase, target, reason))
        self.phase = target
        self._phase_since = t

    def _set(self, position: ArrayLike, yaw: float) -> None:
        self.setpoint_position = np.asarray(position, dtype=float).copy()
        self.setpoint_quaternion = quat.from_euler(0.0, 0.0, yaw)

    def _incoming(self, t: float, centre: FloatArray) -> tuple[TrackState, float, float,
                                                                 float] | None:
        """The confirmed track and its approach, when the AUV is coming towards the hoop."""
        if not self.tracker.confirmed(t):
            return None
        track = self.tracker.predict(t)
        assert track is not None
        to_go, speed, rng = self.approach(track, centre)
        if speed < self.params.min_closing_speed or not to_go > 0.0:
            return None
        return track, to_go, speed, rng

    def step(self, t: float, host_position: ArrayLike, host_quaternion: ArrayLike, *,
             captured: bool = False, current_ned: ArrayLike | None = None) -> Command:
        """Advance the machine to ``t`` with the host's navigation pose; the command.

        ``captured``: the hoop reports the AUV inside (the capture judge / latch).
        ``current_ned``: an estimate of the current (m/s), if any: while it waits the
        AUVDH keeps its bow into it (where it holds more than broadside).
        """
        if current_ned is not None:
            c = np.asarray(current_ned, dtype=float).reshape(-1)
            if c.shape == (3,) and np.all(np.isfinite(c)):
                self._current = c
        host_p = np.asarray(host_position, dtype=float)
        host_q = np.asarray(host_quaternion, dtype=float)
        self._host_position = host_p
        centre = self.hoop_centre(host_p, host_q)
        since_fix = t - self.tracker.last_accepted
        handler = _HANDLERS[self.phase]
        handler(self, t, host_p, centre, since_fix, captured)
        return self._command()

    def _command(self) -> Command:
        yaw = quat.to_euler(self.setpoint_quaternion)[2]
        new = self._sent is None or (
            np.linalg.norm(self.setpoint_position - self._sent[0]) > self.params.setpoint_step_m
            or abs(_wrap(yaw - self._sent[1])) > math.radians(self.params.setpoint_step_deg))
        if new:
            self._sent = (self.setpoint_position.copy(), yaw)
        return Command(self.phase, self.setpoint_position.copy(),
                       self.setpoint_quaternion.copy(), bool(new), self.deploy, self.attempt)

    # ------------------------------------------------------------------ phase handlers
    def _standby(self, t: float, host_p: FloatArray, centre: FloatArray, since_fix: float,
                 captured: bool) -> None:
        self._set(host_p, math.radians(self.params.vessel_heading_deg))
        if t >= self.params.start_time_s:
            self._go(t, Phase.DESCEND, "mission start: descend and steer away from the aft")
            self._set(self.params.station_ned, self.waiting_yaw())

    def _descend(self, t: float, host_p: FloatArray, centre: FloatArray, since_fix: float,
                 captured: bool) -> None:
        p = self.params
        self._set(p.station_ned, self.waiting_yaw())
        error = host_p - p.station_ned
        if abs(error[2]) > p.arrival_tolerance_m:
            return
        off = float(np.hypot(error[0], error[1]))
        if off <= p.arrival_tolerance_m:
            self._go(t, Phase.DETECT, "at mission depth, clear of the aft")
        elif t - self._phase_since >= p.descend_timeout_s:
            self._go(t, Phase.DETECT, f"at mission depth, held {off:.1f} m off the station "
                                      f"after {p.descend_timeout_s:.0f} s")

    def _detect(self, t: float, host_p: FloatArray, centre: FloatArray, since_fix: float,
                captured: bool) -> None:
        incoming = self._incoming(t, centre)
        if incoming is None:
            self._set(self.setpoint_position, self.waiting_yaw())
        else:
            self.attempt = 1
            self._anchor, self._aligned = centre.copy(), None
            self._go(t, Phase.ALIGN, f"AUV detected at {incoming[3]:.1f} m, "
                                     f"{incoming[2]:.2f} m/s")
            self._align(t, host_p, centre, since_fix, captured)

    def _lost(self, t: float, since_fix: float) -> bool:
        if since_fix > self.params.lost_fix_s:
            self.events.append(Event(t, "warn", f"no good USBL fix for {since_fix:.1f} s"))
            self._go(t, Phase.HOLD, f"no good fix for {since_fix:.1f} s: hold")
            self._set(self._host_position, quat.to_euler(self.setpoint_quaternion)[2])
            return True
        return False

    def _align(self, t: float, host_p: FloatArray, centre: FloatArray, since_fix: float,
               captured: bool) -> None:
        if self._lost(t, since_fix) or not self.tracker.confirmed(t):
            return  # a restarted track: keep the setpoint until it is confirmed again
        track = self.tracker.predict(t)
        assert track is not None
        to_go, speed, rng = self.approach(track, centre)
        if speed < self.params.min_closing_speed:
            return
        settled = self._settled(track, host_p, centre)
        if settled is not None:
            position, yaw = settled
            if speed > 0.0 and to_go / speed > self.params.face_lead_s:
                yaw = self.waiting_turn(yaw)
            self._set(position, yaw)
        if self.phase is Phase.ALIGN and (
                rng <= self.params.deploy_range_m
                or (speed > 0 and to_go / speed <= self.params.deploy_time_to_arrival_s)):
            self.deploy = True
            self._go(t, Phase.CAPTURE, f"deploy the hoop: range {rng:.1f} m, "
                                       f"arrival in {to_go / max(speed, 1e-9):.1f} s")

    def waiting_turn(self, facing_yaw: float) -> float:
        """Heading while the AUV is still far (:func:`auv_control.recovery.heading.
        waiting_turn`): facing the path with the current near broadside, the AUVDH
        drifts across the line at whatever its thrusters fall short by, for as long as
        it faces; waiting where it holds and turning ``face_lead_s`` before the arrival
        keeps that drift to the last seconds. The CG stays where facing puts the hoop on
        the line, so the turn about it brings the hoop there."""
        return heading.waiting_turn(self.params.holding_polar, self._known_current(),
                                    facing_yaw)

    def _settled(self, track: TrackState, host_p: FloatArray,
                 centre: FloatArray) -> tuple[FloatArray, float] | None:
        """The attempt's aligned setpoint: ``None`` (keep the present one) while the path
        is not determined; else it moves only when the estimate moved by more than
        ``setpoint_sigma_gate`` of its standard deviations (cross position at the hoop,
        heading), so the AUVDH sways on news of the path and not on the noise of a fix,
        or when the current has pushed the hoop more than ``arrival_tolerance_m`` along
        the path from its setpoint. The foot is dropped from where the hoop is now: the
        passage needs the hoop on the line, not at one point of it, and winning back
        metres along the line takes thrust the AUVDH needs across it and in yaw near its
        capacity (the push is downstream, so it also never closes on the AUV)."""
        line = self.path_line(track)
        if line is None:
            return self._aligned
        self._anchor = centre.copy()
        position, yaw = self.aligned_pose(track)
        if self._aligned is not None:
            held, held_yaw = self._aligned
            k, p = self.params.setpoint_sigma_gate, self.params
            across = np.array([-line.direction[1], line.direction[0]])
            drift = abs(float((host_p[:2] - held[:2]) @ line.direction))
            near = drift <= p.arrival_tolerance_m and abs(float(
                (position[:2] - held[:2]) @ across)) <= max(
                p.setpoint_step_m, k * line.cross_std_at(position))
            same = abs(_wrap(yaw - held_yaw)) <= max(math.radians(p.setpoint_step_deg),
                                                     k * line.heading_std)
            if near and same and abs(position[2] - held[2]) <= p.arrival_tolerance_m:
                return self._aligned
        self._aligned = (position, yaw)
        return self._aligned

    def _capture(self, t: float, host_p: FloatArray, centre: FloatArray, since_fix: float,
                 captured: bool) -> None:
        if captured:
            self.captured = True
            self._go(t, Phase.ASCEND, f"AUV captured (attempt {self.attempt}): ascend")
            self._ascend_setpoint()
            return
        track = self.tracker.predict(t) if self.tracker.confirmed(t) else None
        if track is not None:
            to_go, _, _ = self.approach(track, centre)
            if to_go < -self.params.passed_margin_m:
                self._missed(t)
                return
        self._align(t, host_p, centre, since_fix, captured)

    def _missed(self, t: float) -> None:
        self.deploy = False
        if self.attempt < self.params.max_attempts:
            self._go(t, Phase.REATTEMPT, f"attempt {self.attempt} missed: stow, hold and "
                                         "wait for the next approach")
            self.tracker.line.reset()  # the next approach's path is learned from its fixes
            self._set(self._host_position, quat.to_euler(self.setpoint_quaternion)[2])
        else:
            self._go(t, Phase.ASCEND, f"attempt {self.attempt} missed, no attempt left: ascend")
            self._ascend_setpoint()

    def _reattempt(self, t: float, host_p: FloatArray, centre: FloatArray, since_fix: float,
                   captured: bool) -> None:
        incoming = self._incoming(t, centre)
        if incoming is not None and incoming[1] > 2 * self.params.passed_margin_m:
            self.attempt += 1
            self._anchor, self._aligned = centre.copy(), None
            self._go(t, Phase.ALIGN, f"new approach at {incoming[3]:.1f} m: "
                                     f"attempt {self.attempt}")
            self._align(t, host_p, centre, since_fix, captured)
        elif t - self._phase_since > self.params.reattempt_timeout_s:
            self._go(t, Phase.ASCEND, "no new approach: ascend")
            self._ascend_setpoint()

    def _hold(self, t: float, host_p: FloatArray, centre: FloatArray, since_fix: float,
              captured: bool) -> None:
        if captured:
            self._capture(t, host_p, centre, since_fix, captured)
            return
        if since_fix <= self.params.lost_fix_s:
            self.events.append(Event(t, "info", "USBL fixes back"))
            self._go(t, Phase.CAPTURE if self.deploy else Phase.ALIGN, "good fixes again")
        elif t - self._phase_since > self.params.abort_s:
            self.deploy = False
            self._go(t, Phase.ASCEND, f"abort: no good fix for {since_fix:.1f} s")
            self._ascend_setpoint()

    def _ascend_setpoint(self) -> None:
        p = np.asarray(self.params.launch_position_ned, dtype=float).copy()
        p[2] = self.params.surface_depth_m
        self._set(p, quat.to_euler(self.setpoint_quaternion)[2])

    def _ascend(self, t: float, host_p: FloatArray, centre: FloatArray, since_fix: float,
                captured: bool) -> None:
        if captured and not self.captured:
            self.captured = True
            self.events.append(Event(t, "info", "AUV captured during the ascent"))
        if host_p[2] <= self.params.surface_depth_m + 0.2:
            self._go(t, Phase.DONE, "at the surface near the winch")

    def _done(self, t: float, host_p: FloatArray, centre: FloatArray, since_fix: float,
              captured: bool) -> None:
        return None


_HANDLERS = {
    Phase.STANDBY: RecoverySupervisor._standby,
    Phase.DESCEND: RecoverySupervisor._descend,
    Phase.DETECT: RecoverySupervisor._detect,
    Phase.ALIGN: RecoverySupervisor._align,
    Phase.CAPTURE: RecoverySupervisor._capture,
    Phase.REATTEMPT: RecoverySupervisor._reattempt,
    Phase.HOLD: RecoverySupervisor._hold,
    Phase.ASCEND: RecoverySupervisor._ascend,
    Phase.DONE: RecoverySupervisor._done,
}

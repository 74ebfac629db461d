"""Recovery supervisor: every transition of the mission state machine, on synthetic fixes.

The host follows its setpoint exactly (teleported each step), the AUV moves on a
straight line; fixes are exact relative positions with a small covariance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_control.recovery import Phase, RecoverySupervisor, SupervisorParams
from auv_dynamics import quaternion as quat
from auv_dynamics.hoop import HoopGeometry

HOOP = HoopGeometry()
PARAMS = SupervisorParams(launch_position_ned=(0.0, 0.0, 0.0), vessel_heading_deg=0.0,
                          aft_clearance_m=10.0, mission_depth_m=5.0)
STATION = PARAMS.station_ned  # (-10, 0, 5)
DT = 0.5


class World:
    """The host at its last setpoint, the AUV on ``p0 + v t`` (reversing at ``turn_at``)."""

    def __init__(self, p0, v, params=PARAMS, turn_at: float | None = None) -> None:
        self.sup = RecoverySupervisor(params, HOOP)
        self.host_p = np.array([0.0, 0.0, 0.5])
        self.host_q = quat.from_euler(0.0, 0.0, 0.0)
        self.p0, self.v, self.turn_at = np.asarray(p0, float), np.asarray(v, float), turn_at
        self.t = 0.0

    def auv(self, t: float) -> np.ndarray:
        if self.turn_at is None or t <= self.turn_at:
            return self.p0 + self.v * t
        return self.p0 + self.v * self.turn_at - self.v * (t - self.turn_at)

    def run(self, until: float, *, fixes=True, bad=False, capture_within: float | None = None,
            stop_at: Phase | None = None):
        cmd = None
        while self.t < until:
            t = self.t
            if fixes and abs(t - round(t)) < 1e-9:  # 1 Hz
                rel = quat.rotation_matrix(self.host_q).T @ (self.auv(t) - self.host_p)
                if bad:
                    rel = np.full(3, math.nan)
                self.sup.fix(t, rel, 0.01 * np.eye(3), self.host_p, self.host_q)
            centre = HOOP.centre_ned(self.host_p, self.host_q)
            captured = (capture_within is not None and self.sup.deploy
                        and np.linalg.norm(self.auv(t) - centre) < capture_within)
            cmd = self.sup.step(t, self.host_p, self.host_q, captured=captured)
            self.host_p, self.host_q = cmd.setpoint_position, cmd.setpoint_quaternion
            self.t += DT
            if stop_at is not None and cmd.phase is stop_at:
                break
        return cmd

    def phases(self) -> list[Phase]:
        return [Phase.STANDBY] + [tr.target for tr in self.sup.timeline]


def test_nominal_mission_captures_on_the_first_attempt() -> None:
    # AUV at 30 deg, 3 m to the side of the station, 0.8 m/s: Fig. 12 (c)
    yaw = math.radians(30.0)
    u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    start = STATION + np.array([0.0, 3.0, 0.0]) - 90.0 * u
    world = World(start, 0.8 * u)
    world.run(200.0, capture_within=0.3, stop_at=Phase.DONE)
    assert world.phases() == [Phase.STANDBY, Phase.DESCEND, Phase.DETECT, Phase.ALIGN,
                              Phase.CAPTURE, Phase.ASCEND, Phase.DONE]
    sup = world.sup
    assert sup.captured and sup.attempt == 1
    deploy = next(tr for tr in sup.timeline if tr.target is Phase.CAPTURE)
    assert "range" in deploy.reason
    assert sup.detection_range_m > 50.0
    # the ascent ends at the surface by the winch
    np.testing.assert_allclose(world.host_p, [0.0, 0.0, PARAMS.surface_depth_m])


def test_aligned_pose_puts_the_hoop_on_the_line_facing_the_auv() -> None:
    sup = RecoverySupervisor(PARAMS, HOOP)
    yaw = math.radians(-50.0)
    u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    p_auv = STATION + np.array([4.0, 2.0, 0.5]) - 30 * u
    for k in range(5):
        sup.fix(float(k), p_auv + 0.8 * u * k - STATION, 0.01 * np.eye(3), STATION,
                [1.0, 0, 0, 0])
    track = sup.tracker.predict(4.0)
    position, host_yaw = sup.aligned_pose(track)
    centre = HOOP.centre_ned(position, quat.from_euler(0, 0, host_yaw))
    off_line = centre - track.position
    off_line -= (off_line @ u) * u
    assert np.linalg.norm(off_line) < 1e-6
    assert host_yaw == pytest.approx(yaw + math.pi - 2 * math.pi * (yaw + math.pi > math.pi))
    entry = quat.rotation_matrix(quat.from_euler(0, 0, host_yaw)) @ np.asarray(
        HOOP.entry_direction)
    np.testing.assert_allclose(entry, u, atol=1e-12)


def test_deploy_on_time_to_arrival_when_the_range_is_already_short() -> None:
    params = SupervisorParams(deploy_range_m=5.0, deploy_time_to_arrival_s=20.0)
    start = STATION + np.array([-40.0, 0.0, 0.0])
    world = World(start, [1.0, 0.0, 0.0], params)
    world.run(200.0, stop_at=Phase.CAPTURE)
    deploy = world.sup.timeline[-1]
    assert "arrival in" in deploy.reason
    assert float(deploy.reason.split("arrival in ")[1].split(" s")[0]) <= 20.0


def test_missed_passage_then_second_attempt_captures() -> None:
    start = STATION + np.array([-80.0, 0.0, 0.0])
    world = World(start, [0.8, 0.0, 0.0], turn_at=125.0)  # 20 m past the hoop, then back
    world.run(124.0)  # no capture on the first pass
    assert Phase.REATTEMPT in world.phases()
    assert not world.sup.deploy
    world.run(300.0, capture_within=0.3, stop_at=Phase.DONE)
    phases = world.phases()
    assert phases[phases.index(Phase.REATTEMPT):] == [Phase.REATTEMPT, Phase.ALIGN,
                                                      Phase.CAPTURE, Phase.ASCEND, Phase.DONE]
    assert world.sup.captured and world.sup.attempt == 2
    # the host turned round to face the returning AUV
    assert abs(quat.to_euler(world.host_q)[2]) < 1e-6


def test_two_misses_end_in_the_ascent() -> None:
    start = STATION + np.array([-80.0, 0.0, 0.0])
    world = World(start, [0.8, 0.0, 0.0], turn_at=125.0)
    world.run(400.0, stop_at=Phase.DONE)
    assert world.phases().count(Phase.REATTEMPT) == 1
    last = [tr for tr in world.sup.timeline if tr.target is Phase.ASCEND][-1]
    assert "no attempt left" in last.reason
    assert not world.sup.captured


def test_reattempt_times_out_without_a_new_approach() -> None:
    params = SupervisorParams(reattempt_timeout_s=20.0, max_attempts=2)
    world = World(STATION + np.array([-60.0, 0.0, 0.0]), [0.8, 0.0, 0.0], params)
    world.run(400.0, stop_at=Phase.ASCEND)
    assert world.sup.timeline[-1].reason == "no new approach: ascend"


def test_lost_fixes_hold_then_fixes_back_resume() -> None:
    world = World(STATION + np.array([-90.0, 0.0, 0.0]), [0.8, 0.0, 0.0])
    world.run(40.0)
    assert world.sup.phase is Phase.ALIGN
    world.run(60.0, fixes=False)
    assert world.sup.phase is Phase.HOLD
    assert any(e.level == "warn" and "no good USBL fix" in e.text for e in world.sup.events)
    world.run(66.0)
    assert world.sup.phase in (Phase.ALIGN, Phase.CAPTURE)
    back = [tr for tr in world.sup.timeline if tr.source is Phase.HOLD]
    assert back[0].reason == "good fixes again" and back[0].target is Phase.ALIGN


def test_nan_fixes_abort_safely() -> None:
    world = World(STATION + np.array([-90.0, 0.0, 0.0]), [0.8, 0.0, 0.0])
    world.run(40.0)
    cmd = world.run(100.0, bad=True)
    assert cmd.phase in (Phase.ASCEND, Phase.DONE) and not cmd.hoop_deploy
    targets = [tr.target for tr in world.sup.timeline]
    hold = targets.index(Phase.HOLD)
    assert targets[hold:hold + 2] == [Phase.HOLD, Phase.ASCEND]
    assert "abort" in world.sup.timeline[hold + 1].reason
    assert any("not finite" in e.text for e in world.sup.events)


def test_held_off_the_station_detects_after_the_descend_timeout() -> None:
    sup = RecoverySupervisor(SupervisorParams(descend_timeout_s=45.0), HOOP)
    q = quat.from_euler(0.0, 0.0, 0.0)
    off = STATION + np.array([3.0, 0.0, 0.2])  # at depth, 3 m downstream of the station
    phases = [sup.step(t, off, q).phase for t in np.arange(0.0, 60.0, 0.5)]
    first = phases.index(Phase.DETECT)
    assert 0.5 * first == pytest.approx(45.0, abs=0.5)
    assert "held 3.0 m off the station" in sup.timeline[-1].reason
    shallow = RecoverySupervisor(SupervisorParams(descend_timeout_s=45.0), HOOP)
    above = STATION + np.array([3.0, 0.0, -2.0])  # not at depth yet: keeps descending
    assert all(shallow.step(t, above, q).phase is Phase.DESCEND
               for t in np.arange(0.0, 100.0, 0.5)[1:])


def test_waits_bow_into_the_current_else_facing_away_from_the_vessel() -> None:
    sup = RecoverySupervisor(PARAMS, HOOP)
    q = quat.from_euler(0.0, 0.0, 0.0)
    cmd = sup.step(0.0, [0.0, 0.0, 0.5], q)
    assert abs(quat.to_euler(cmd.setpoint_quaternion)[2]) == pytest.approx(math.pi)
    cmd = sup.step(0.1, [0.0, 0.0, 0.5], q, current_ned=[0.0, 1.0, 0.0])  # flows east
    assert quat.to_euler(cmd.setpoint_quaternion)[2] == pytest.approx(-math.pi / 2)
    cmd = sup.step(0.2, [0.0, 0.0, 0.5], q, current_ned=[0.05, 0.0, 0.0])  # too weak
    assert abs(quat.to_euler(cmd.setpoint_quaternion)[2]) == pytest.approx(math.pi)


def test_no_fix_while_detecting_keeps_waiting() -> None:
    world = World(STATION + np.array([-90.0, 0.0, 0.0]), [0.8, 0.0, 0.0])
    cmd = world.run(100.0, fixes=False)
    assert cmd.phase is Phase.DETECT
    np.testing.assert_allclose(cmd.setpoint_position, STATION)


def test_setpoints_are_sent_only_when_they_change() -> None:
    world = World(STATION + np.array([-90.0, 0.0, 0.0]), [0.8, 0.0, 0.0])
    sent = []
    for _ in range(40):
        world.run(world.t + DT)
        sent.append(world.sup._command().new_setpoint)  # the same setpoint again
    assert not any(sent)


def test_noisy_fixes_move_the_aligned_setpoint_rarely_and_onto_the_line() -> None:
    # USBL-like noise: 0.5 deg across the beam, so the error grows with range
    rng = np.random.default_rng(11)
    yaw = math.radians(15.0)
    u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    n = np.array([-u[1], u[0], 0.0])
    start = STATION + 2.0 * n - 80.0 * u
    sup = RecoverySupervisor(PARAMS, HOOP)
    host_p, host_q = np.array([0.0, 0.0, 0.5]), quat.from_euler(0.0, 0.0, 0.0)
    moves, fixes, t = [], 0, 0.0
    while t < 95.0:
        auv = start + 0.8 * u * t
        if abs(t - round(t)) < 1e-9:
            sigma = max(0.1, math.radians(0.5) * float(np.linalg.norm(auv - host_p)))
            rel = quat.rotation_matrix(host_q).T @ (auv - host_p + rng.normal(0.0, sigma, 3))
            sup.fix(t, rel, sigma**2 * np.eye(3), host_p, host_q)
            fixes += sup.phase in (Phase.ALIGN, Phase.CAPTURE)
        cmd = sup.step(t, host_p, host_q)
        if cmd.new_setpoint and cmd.phase in (Phase.ALIGN, Phase.CAPTURE):
            moves.append(t)
        host_p, host_q = cmd.setpoint_position, cmd.setpoint_quaternion
        t += DT
    assert sup.phase is Phase.CAPTURE
    # a sway on news of the path, not on every fix
    assert 1 <= len(moves) < fixes / 4
    centre = HOOP.centre_ned(host_p, host_q)
    off = centre - STATION - 2.0 * n
    assert abs(float(off @ n)) < HOOP.capture_radius
    heading = quat.rotation_matrix(host_q) @ np.asarray(HOOP.entry_direction)
    assert math.degrees(math.acos(float(heading @ u))) < 3.0


def _confirmed_supervisor(params: SupervisorParams, yaw_travel: float) -> tuple[
        RecoverySupervisor, np.ndarray]:
    """A supervisor with a converged straight track through the station (exact fixes)."""
    sup = RecoverySupervisor(params, HOOP)
    u = np.array([math.cos(yaw_travel), math.sin(yaw_travel), 0.0])
    start = STATION - 40.0 * u
    for k in range(20):
        sup.fix(float(k), start + 0.8 * u * k - STATION, 0.01 * np.eye(3), STATION,
                [1.0, 0, 0, 0])
    return sup, u


def test_heading_bias_turns_towards_the_best_holding_within_half_the_bound() -> None:
    # a polar whose best direction is the current flowing 140 deg from the bow (from 40 deg
    # off it); the current here flows at 10 deg across the path, so from 10 deg off the bow
    polar = tuple((float(d), 1.0 + 0.3 * math.cos(math.radians(d - 140.0)))
                  for d in np.arange(0.0, 181.0, 2.5))
    params = SupervisorParams(holding_polar=polar)
    sup, u = _confirmed_supervisor(params, 0.0)
    current = 1.0 * np.array([math.cos(math.radians(10.0)), math.sin(math.radians(10.0)), 0])
    sup.step(19.0, STATION, quat.from_euler(0, 0, math.pi), current_ned=current)
    track = sup.tracker.predict(19.0)
    _, yaw = sup.aligned_pose(track)
    facing = HOOP.host_yaw_facing(0.0)
    bias = math.degrees(_wrapped(yaw - facing))
    half = 0.5 * math.degrees(HOOP.max_heading_misalignment)
    # the best (30 deg more) lies beyond half the bound: the turn stops at the limit, on the
    # side that brings the current nearer 40 deg off the bow
    assert abs(bias) == pytest.approx(half)
    assert sup.holding(yaw) > sup.holding(facing) > sup.holding(facing - math.radians(bias))
    # no polar, or no current: no bias
    plain, _ = _confirmed_supervisor(PARAMS, 0.0)
    plain.step(19.0, STATION, quat.from_euler(0, 0, math.pi), current_ned=current)
    assert plain.aligned_pose(plain.tracker.predict(19.0))[1] == pytest.approx(facing)
    still, _ = _confirmed_supervisor(params, 0.0)
    assert still.heading_bias(facing) == 0.0


def _wrapped(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def test_a_push_along_the_path_moves_the_setpoint_along_it_not_across() -> None:
    world = World(STATION + np.array([-80.0, 1.5, 0.0]), [0.8, 0.0, 0.0])
    world.run(60.0)
    assert world.sup.phase in (Phase.ALIGN, Phase.CAPTURE)
    held = world.sup.setpoint_position.copy()
    # the current pushes the AUVDH 3 m down the path (north, the AUV's way)
    world.host_p = held + np.array([3.0, 0.0, 0.0])
    cmd = world.sup.step(world.t, world.host_p, world.host_q)
    assert cmd.new_setpoint
    np.testing.assert_allclose(cmd.setpoint_position[:2], world.host_p[:2], atol=0.05)
    # a push smaller than the tolerance leaves the setpoint where it was
    world.host_p = cmd.setpoint_position + np.array([0.5, 0.0, 0.0])
    again = world.sup.step(world.t + DT, world.host_p, world.host_q)
    np.testing.assert_allclose(again.setpoint_position, cmd.setpoint_position)


def test_beyond_its_holding_facing_it_waits_where_it_holds_and_faces_late() -> None:
    # the AUVDH's own polar; a 1.0 m/s current flowing 70 deg across the path (north)
    from auv_control.recovery.offline import holding_polar

    params = SupervisorParams(holding_polar=holding_polar("auvdh"), face_lead_s=20.0)
    current = np.array([math.cos(math.radians(70.0)), math.sin(math.radians(70.0)), 0.0])
    world = World(STATION + np.array([-80.0, 1.0, 0.0]), [0.8, 0.0, 0.0], params)
    facing = HOOP.host_yaw_facing(0.0)
    yaws, arrival = [], []
    while world.t < 115.0:
        t = world.t
        rel = quat.rotation_matrix(world.host_q).T @ (world.auv(t) - world.host_p)
        if abs(t - round(t)) < 1e-9:
            world.sup.fix(t, rel, 0.01 * np.eye(3), world.host_p, world.host_q)
        cmd = world.sup.step(t, world.host_p, world.host_q, current_ned=current)
        world.host_p, world.host_q = cmd.setpoint_position, cmd.setpoint_quaternion
        if cmd.phase in (Phase.ALIGN, Phase.CAPTURE):
            yaws.append(quat.to_euler(cmd.setpoint_quaternion)[2])
            centre = HOOP.centre_ned(world.host_p, world.host_q)
            arrival.append((centre[0] - world.auv(t)[0]) / 0.8)
        world.t += DT
    sup = world.sup
    assert sup.holding(facing) < 1.0  # facing the path it cannot hold this current
    yaws, arrival = np.array(yaws), np.array(arrival)
    far, near = arrival > 25.0, (arrival < 15.0) & (arrival > 0.0)
    wait = yaws[far][-1]
    turn = abs(math.degrees(_wrapped(wait - facing)))
    assert 5.0 < turn <= 90.0
    assert sup.holding(wait) >= 1.0  # it waits where it holds the current
    # late in the approach it faces the path (within the heading bias)
    half = 0.5 * HOOP.max_heading_misalignment
    assert np.all(np.abs([_wrapped(y - facing) for y in yaws[near]]) <= half + 1e-9)


def test_no_heading_bias_while_the_current_takes_less_than_half_the_thrust() -> None:
    polar = tuple((float(d), 1.0 + 0.3 * math.cos(math.radians(d - 140.0)))
                  for d in np.arange(0.0, 181.0, 2.5))
    sup, _ = _confirmed_supervisor(SupervisorParams(holding_polar=polar), 0.0)
    facing = HOOP.host_yaw_facing(0.0)
    direction = np.array([math.cos(math.radians(10.0)), math.sin(math.radians(10.0)), 0.0])
    held = None
    for speed, biased in ((0.5, False), (1.0, True)):
        sup.step(19.0, STATION, quat.from_euler(0, 0, math.pi), current_ned=speed * direction)
        held = sup.holding(facing)
        # drag ~ speed^2: the share of the thrust the current takes facing the path
        assert ((speed / held) ** 2 > 0.5) is biased
        assert (sup.heading_bias(facing) != 0.0) is biased

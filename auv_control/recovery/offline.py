"""Offline two-vehicle recovery run: the AUVDH and the incoming AUV stepped together.

No ROS. At one rate (default 50 Hz), step ``k`` at ``t_k``:

1. each vehicle's closed loop (:class:`auv_control.closed_loop.ClosedLoop`) controls,
   allocates and integrates one step in the shared current; the AUVDH on its EKF
   (IMU + DVL + depth), the AUV on its own navigation setting;
2. the AUVDH's USBL pings the AUV (true geometry) when due; each fix is handed to
   the supervisor when it arrives (after the two-way travel time), put in NED with
   the AUVDH's navigation pose of the ping;
3. the capture judge compares the true states with the hoop;
4. the supervisor steps (at about 10 Hz) on the AUVDH's navigation pose and the
   current (the true one, as a current meter would read it): a changed setpoint
   re-plans the AUVDH's trajectory from its current reference (as its trajectory
   node does, :func:`auv_control.trajectories.goto_from`), and its hoop command
   drives the actuator.

The run ends a few seconds into the ascent, or at the case's ``max_duration_s``.
Same case and seed, same bits.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auv_control.closed_loop import ClosedLoop, Recording, SimConfig
from auv_control.recovery.cases import DrawnCase, RecoveryCase
from auv_control.recovery.heading import face_lead, vehicle_polar
from auv_control.recovery.supervisor import (
    Event,
    Phase,
    RecoverySupervisor,
    SupervisorParams,
    Transition,
)
from auv_control.reference import ReferenceSample, Trajectory
from auv_control.trajectories import Hold, goto_from, pose_from_yaw, transit
from auv_dynamics import quaternion as quat
from auv_dynamics.hoop import CaptureJudge, HoopActuator, Passage, hoop_geometry
from auv_dynamics.model import make_state
from auv_dynamics.sensors.usbl import UsblFix, UsblModel, usbl_params
from auv_dynamics.state import POSITION, QUATERNION
from auv_dynamics.vehicle import Vehicle, load_vehicle

FloatArray = NDArray[np.float64]

#: The vehicles of the mission.
HOST_VEHICLE = "auvdh"
TARGET_VEHICLE = "vectored8"
#: s the run goes on into the ascent.
ASCENT_SHOWN_S = 5.0
#: Hz, the supervisor's rate (a mission logic; the fixes come at about 1 Hz).
SUPERVISOR_RATE_HZ = 10.0
PHASES = tuple(Phase)


class Shifted:
    """A trajectory started at ``t0`` of the run (the plan's own time is ``t - t0``)."""

    def __init__(self, plan: Trajectory, t0: float) -> None:
        self.plan, self.t0 = plan, float(t0)
        self.duration = t0 + plan.duration

    def sample(self, t: float) -> ReferenceSample:
        """The plan at run time ``t``."""
        return self.plan.sample(t - self.t0)


@dataclass
class RecoveryResult:
    """Both tracks, the supervisor's timeline and the metrics of one recovery run."""

    drawn: DrawnCase
    t: FloatArray  #: (N,) s
    auvdh_x: FloatArray  #: (N, 13) true state of the AUVDH
    auvdh_est: FloatArray  #: (N, 13) its navigation estimate
    auv_x: FloatArray  #: (N, 13) true state of the AUV
    hoop_fraction: FloatArray  #: (N,) 0 stowed .. 1 deployed
    phase: NDArray[np.int64]  #: (N,) index into :data:`PHASES`
    fixes_ned: FloatArray  #: (M, 4) [ping time, NED position] of the fixes, host nav frame
    passages: list[Passage] = field(default_factory=list)
    timeline: list[Transition] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    metrics: dict[str, Any] = field(default_factory=dict)


def _loop(vehicle: Vehicle, controller: str, nav: str, trajectory: Trajectory, x0: FloatArray,
          drawn: DrawnCase, seed: int, tether: str = "off") -> ClosedLoop:
    case = drawn.case
    config = SimConfig(vehicle=vehicle, controller=controller, scenario=trajectory,
                       duration=case.max_duration_s, rate=case.rate_hz, seed=seed,
                       current_ned=drawn.current_ned, nav=nav, tether=tether,
                       initial_state=x0)
    return ClosedLoop.build(config, vehicle, trajectory, x0)


@functools.lru_cache(maxsize=4)
def holding_polar(vehicle: str = HOST_VEHICLE) -> tuple[tuple[float, float], ...]:
    """:func:`auv_control.recovery.heading.vehicle_polar` of a shipped vehicle, once per
    process."""
    return vehicle_polar(load_vehicle(vehicle))


def supervisor_params(case: RecoveryCase) -> SupervisorParams:
    """The supervisor's settings for a case (its launch geometry, the AUVDH's holding polar)."""
    return SupervisorParams(launch_position_ned=case.winch_ned,
                            vessel_heading_deg=case.vessel_heading_deg,
                            aft_clearance_m=case.aft_clearance_m,
                            mission_depth_m=case.mission_depth_m,
                            holding_polar=holding_polar(HOST_VEHICLE),
                            face_lead_s=face_lead(load_vehicle(HOST_VEHICLE)))


@dataclass
class _Run:
    """The mutable parts of a run between steps."""

    host: Vehicle
    host_loop: ClosedLoop
    auv_loop: ClosedLoop
    usbl: UsblModel
    hoop: HoopActuator
    judge: CaptureJudge
    supervisor: RecoverySupervisor
    pending: list[tuple[UsblFix, FloatArray]] = field(default_factory=list)
    fixes: list[list[float]] = field(default_factory=list)
    passages: list[Passage] = field(default_factory=list)
    captured: bool = False

    def replan(self, t: float, position: FloatArray, quaternion: FloatArray) -> None:
        start = self.host_loop.trajectory.sample(t)
        self.host_loop.trajectory = Shifted(goto_from(start, (position, quaternion), self.host),
                                            t)

    def sense(self, t: float, x_host: FloatArray, x_auv: FloatArray, est: FloatArray) -> None:
        if self.usbl.due(t):
            fix = self.usbl.ping(t, x_host[POSITION], x_host[QUATERNION], x_auv[POSITION])
            if fix is not None:
                self.pending.append((fix, est.copy()))
        while self.pending and self.pending[0][0].arrival <= t + 1e-12:
            fix, pose = self.pending.pop(0)
            self.supervisor.fix(fix.time, fix.position_frd(), fix.covariance_frd(), pose[POSITION],
                                pose[QUATERNION])
            rotation = quat.rotation_matrix(pose[QUATERNION])
            track_point = pose[POSITION] + rotation @ fix.position_frd()
            self.fixes.append([fix.time, *track_point])


def _build(drawn: DrawnCase) -> tuple[_Run, FloatArray, FloatArray]:
    """The run's parts and both initial states."""
    case = drawn.case
    host = load_vehicle(HOST_VEHICLE)
    target = load_vehicle(TARGET_VEHICLE)
    geometry = hoop_geometry(host.hoop, host.source)
    winch = np.asarray(case.winch_ned, dtype=float)
    start = pose_from_yaw([winch[0], winch[1], case.auvdh_start_depth_m],
                          math.radians(case.vessel_heading_deg))
    x_host = make_state(start.position, start.quaternion)
    auv_plan = transit(target, recovery_point_ned=case.station_ned,
                       approach_heading_deg=drawn.approach_heading_deg,
                       start_distance=drawn.start_distance_m,
                       lateral_offset=drawn.sway_offset_m, speed=case.auv_speed,
                       overshoot=case.overshoot_m, passes=case.passes)
    first = auv_plan.sample(0.0)
    x_auv = make_state(first.position, first.quaternion)
    seeds = np.random.default_rng([case.seed, 1]).integers(0, 2**31, 3)
    run = _Run(host=host,
               host_loop=_loop(host, case.auvdh_controller, case.auvdh_nav, Hold(start),
                               x_host, drawn, int(seeds[0]), case.tether),
               auv_loop=_loop(target, case.auv_controller, case.auv_nav, auv_plan, x_auv,
                              drawn, int(seeds[1])),
               usbl=UsblModel(usbl_params(host.usbl, host.source), int(seeds[2])),
               hoop=HoopActuator(geometry.deploy_time_s), judge=CaptureJudge(geometry),
               supervisor=RecoverySupervisor(supervisor_params(case), geometry))
    return run, x_host, x_auv


def simulate(case: RecoveryCase, *, progress: Callable[[float, str], None] | None = None
             ) -> RecoveryResult:
    """Run one recovery of ``case`` (its seed's draw) and score it.

    ``progress(sim_time_s, phase)`` is called about every simulated 5 s.
    """
    drawn = case.drawn()
    run, x_host, x_auv = _build(drawn)
    dt = 1.0 / case.rate_hz
    steps = int(round(case.max_duration_s * case.rate_hz))
    rec_h = Recording.empty(steps, dt, len(run.host.thrusters))
    rec_a = Recording.empty(steps, dt, run.auv_loop.actuation.thruster_count)
    hoop_fraction = np.zeros(steps)
    phase = np.zeros(steps, dtype=np.int64)
    wall = time.perf_counter()
    end, ascent_from = steps, None
    every = max(1, int(round(5.0 * case.rate_hz)))
    decimation = max(1, int(round(case.rate_hz / SUPERVISOR_RATE_HZ)))
    current = np.asarray(drawn.current_ned, dtype=float)  # a current meter's reading
    for k in range(steps):
        t = float(rec_h.t[k])
        next_host = run.host_loop.step(k, t, x_host, rec_h)
        next_auv = run.auv_loop.step(k, t, x_auv, rec_a)
        run.sense(t, x_host, x_auv, rec_h.x_est[k])
        passage = run.judge.update(t, x_host, x_auv, run.hoop)
        if passage is not None:
            run.passages.append(passage)
            run.captured = run.captured or passage.captured
        if k % decimation == 0 or passage is not None:
            command = run.supervisor.step(t, rec_h.x_est[k, 0:3], rec_h.x_est[k, 3:7],
                                          captured=run.captured, current_ned=current)
            if command.new_setpoint and command.phase is not Phase.STANDBY:
                run.replan(t, command.setpoint_position, command.setpoint_quaternion)
        run.hoop.step(t, dt, command.hoop_deploy)
        hoop_fraction[k], phase[k] = run.hoop.fraction, PHASES.index(command.phase)
        if progress is not None and k % every == 0:
            progress(t, command.phase.value)
        x_host, x_auv = next_host, next_auv
        if command.phase in (Phase.ASCEND, Phase.DONE):
            ascent_from = t if ascent_from is None else ascent_from
            if t - ascent_from >= ASCENT_SHOWN_S:
                end = k + 1
                break
    wall = time.perf_counter() - wall
    result = RecoveryResult(drawn, rec_h.t[:end], rec_h.x[:end], rec_h.x_est[:end],
                            rec_a.x[:end], hoop_fraction[:end], phase[:end],
                            np.array(run.fixes).reshape(-1, 4), run.passages,
                            list(run.supervisor.timeline), list(run.supervisor.events))
    result.metrics = recovery_metrics(result, run.supervisor, wall)
    return result


def recovery_metrics(result: RecoveryResult, supervisor: RecoverySupervisor,
                     wall_time_s: float) -> dict[str, Any]:
    """The issue's metrics of one run: from the capturing passage, else the last one."""
    passages = result.passages
    chosen = next((p for p in passages if p.captured), passages[-1] if passages else None)
    nan = math.nan
    return {
        "captured": bool(chosen is not None and chosen.captured),
        "attempts": int(supervisor.attempt),
        "lateral_offset_m": chosen.lateral_offset_m if chosen else nan,
        "heading_misalignment_deg": chosen.heading_misalignment_deg if chosen else nan,
        "relative_speed_mps": chosen.relative_speed_mps if chosen else nan,
        "hoop_margin_s": chosen.hoop_margin_s if chosen else nan,
        "detection_range_m": float(supervisor.detection_range_m),
        "failure": "" if chosen is not None and chosen.captured else (
            chosen.reason if chosen else f"no passage (ended in {supervisor.phase.value})"),
        "passages": len(passages),
        "final_phase": supervisor.phase.value,
        "sim_time_s": float(result.t[-1]) if len(result.t) else 0.0,
        "wall_time_s": wall_time_s,
    }

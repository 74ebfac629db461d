"""Trajectory library: analytic derivatives, paper scenarios, limits, registry, interpolation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from auv_control.reference import ReferenceSample, Trajectory, sample_from_world
from auv_control.trajectories import (
    Chain,
    Goto,
    GotoFromMotion,
    Hold,
    SampledTrajectory,
    TrajectoryError,
    goto,
    goto_from,
    lawnmower,
    limit_violations,
    make_pose,
    make_trajectory,
    minimum_duration,
    pose_from_yaw,
    scenario_names,
    scenario_parameters,
    slerp,
    waypoints,
    waypoints_from,
)
from auv_control.trajectories.base import body_peaks
from auv_control.trajectories.profile import (
    PEAK_ACCELERATION,
    PEAK_RATE,
    min_jerk,
    ramped_duration,
    ramped_progress,
    smooth_ramp,
)
from auv_control.trajectories.replan import stopping
from auv_control.trajectories.sampled import sample_times
from auv_dynamics import quaternion as quat
from auv_dynamics.vehicle import load_vehicle

VEHICLES = {name: load_vehicle(name) for name in ("vectored8", "auvdh")}
V8 = VEHICLES["vectored8"]
H = 1e-5
WAYPOINTS = [[3.0, 1.0, 2.0, 90.0], [3.0, -2.0, 4.0, -170.0], [0.0, 0.0, 1.0, 170.0]]


def build(name: str, vehicle=V8, **params) -> Trajectory:
    if name == "waypoints":
        params.setdefault("waypoints", WAYPOINTS)
    if name == "goto":
        params.setdefault("target_position_ned", [4.0, -3.0, 6.0])
        params.setdefault("target_yaw_deg", -120.0)
    return make_trajectory(name, vehicle, **params)


def central_derivatives(tr: Trajectory, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Finite-difference NED velocity, body angular velocity and d/dt of the 6-vector velocity."""
    a, b = tr.sample(t - H), tr.sample(t + H)
    v_ned = (b.position - a.position) / (2 * H)
    q_rel = quat.multiply(quat.conjugate(a.quaternion), b.quaternion)
    omega = quat.log(q_rel if q_rel[0] >= 0 else -q_rel) / (2 * H)
    accel = (b.velocity - a.velocity) / (2 * H)
    return v_ned, omega, accel


def interior_times(tr: Trajectory, count: int = 25, seed: int = 3) -> np.ndarray:
    end = tr.duration if math.isfinite(tr.duration) else 10.0
    return np.random.default_rng(seed).uniform(0.02 * end, 0.98 * end, count)


# ------------------------------------------------------------------ profiles
def test_min_jerk_boundaries_and_peaks() -> None:
    assert min_jerk(0.0) == (0.0, 0.0, 0.0)
    assert_allclose(min_jerk(1.0), (1.0, 0.0, 0.0), atol=1e-12)
    grid = np.linspace(0, 1, 20001)
    rates = np.array([min_jerk(x).rate for x in grid])
    accels = np.array([min_jerk(x).acceleration for x in grid])
    assert_allclose(rates.max(), PEAK_RATE, rtol=1e-6)
    assert_allclose(np.abs(accels).max(), PEAK_ACCELERATION, rtol=1e-6)
    # derivatives are those of the value
    values = np.array([min_jerk(x).value for x in grid])
    assert_allclose(np.gradient(values, grid)[1:-1], rates[1:-1], atol=1e-6)


def test_smooth_ramp_is_the_integral_of_the_min_jerk_rate() -> None:
    ramp = 4.0
    t = np.linspace(0, 6, 6001)
    ramps = [smooth_ramp(x, ramp) for x in t]
    value = np.array([r.value for r in ramps])
    rate = np.array([r.rate for r in ramps])
    accel = np.array([r.acceleration for r in ramps])
    assert_allclose(np.gradient(value, t)[1:-1], rate[1:-1], atol=1e-5)
    assert_allclose(np.gradient(rate, t)[1:-1], accel[1:-1], atol=1e-4)
    assert_allclose(smooth_ramp(ramp, ramp).value, ramp / 2)
    assert smooth_ramp(6.0, ramp) == (ramp / 2 + 2.0, 1.0, 0.0)


def test_ramped_progress_covers_the_length_and_ends_at_rest() -> None:
    kw = {"length": 30.0, "rate": 2.0, "ramp_time": 4.0}
    duration = ramped_duration(**kw)
    assert_allclose(duration, 2 * 4.0 + (30.0 - 8.0) / 2.0)
    assert ramped_progress(0.0, **kw) == (0.0, 0.0, 0.0)
    assert_allclose(ramped_progress(duration, **kw), (30.0, 0.0, 0.0), atol=1e-12)
    assert_allclose(ramped_progress(duration / 2, **kw)[1:], (2.0, 0.0))
    t = np.linspace(0.0, duration, 8001)
    values = np.array([ramped_progress(x, **kw) for x in t])
    assert_allclose(np.gradient(values[:, 0], t)[1:-1], values[1:-1, 1], atol=1e-4)
    assert np.all(np.diff(values[:, 0]) >= 0.0)
    with pytest.raises(ValueError, match="shorter"):
        ramped_duration(length=1.0, rate=2.0, ramp_time=4.0)


# --------------------------------------------------------- exact derivatives
@pytest.mark.parametrize("vehicle", list(VEHICLES))
@pytest.mark.parametrize("name", scenario_names())
def test_velocities_and_accelerations_are_the_analytic_derivatives(name: str,
                                                                   vehicle: str) -> None:
    tr = build(name, VEHICLES[vehicle])
    for t in interior_times(tr):
        s = tr.sample(float(t))
        v_ned, omega, accel = central_derivatives(tr, float(t))
        rotation = quat.rotation_matrix(s.quaternion)
        assert_allclose(rotation @ s.velocity[:3], v_ned, atol=1e-7, err_msg=f"{name} t={t}")
        assert_allclose(s.velocity[3:], omega, atol=1e-7, err_msg=f"{name} t={t}")
        assert_allclose(s.acceleration, accel, atol=2e-6, err_msg=f"{name} t={t}")


@pytest.mark.parametrize("name", scenario_names())
def test_rest_after_the_end_and_before_the_start(name: str) -> None:
    tr = build(name)
    end = tr.duration if math.isfinite(tr.duration) else 0.0
    last = tr.sample(end + 1e-3) if math.isfinite(tr.duration) else tr.sample(1e6)
    later = tr.sample(end + 50.0)
    for s in (last, later, tr.sample(-1.0)):
        assert isinstance(s, ReferenceSample)
        assert_allclose(s.velocity, 0.0)
        assert_allclose(s.acceleration, 0.0)
    assert_allclose(last.position, later.position)
    assert_allclose(tr.sample(-1.0).position, tr.sample(0.0).position)
    assert_allclose(np.linalg.norm(last.quaternion), 1.0)


@pytest.mark.parametrize("vehicle", list(VEHICLES))
@pytest.mark.parametrize("name", scenario_names())
def test_every_scenario_stays_within_the_vehicle_limits(name: str, vehicle: str) -> None:
    assert limit_violations(build(name, VEHICLES[vehicle]), VEHICLES[vehicle].limits,
                            step=0.1) == []


def test_nan_time_is_refused() -> None:
    with pytest.raises(TrajectoryError, match="finite"):
        build("sphere").sample(math.nan)


# -------------------------------------------------------------------- sphere
def test_sphere_is_paper_000_eq_23() -> None:
    tr = build("sphere")
    f = np.array([0.0, 0.0, 5.0])
    for t in np.linspace(0, 119, 15):
        s = tr.sample(float(t))
        alpha, beta = 4 * t / 63, math.pi * (1 + t / 180)
        q_tr = quat.multiply([math.cos(alpha / 2), 0, 0, math.sin(alpha / 2)],
                             [math.cos(beta / 2), 0, math.sin(beta / 2), 0])
        assert_allclose(q_tr, [math.cos(alpha / 2) * math.cos(beta / 2),
                               -math.sin(alpha / 2) * math.sin(beta / 2),
                               math.cos(alpha / 2) * math.sin(beta / 2),
                               math.sin(alpha / 2) * math.cos(beta / 2)], atol=1e-12)
        expected = quat.rotate(q_tr, f) + f + [0.0, 0.0, 0.09]
        assert_allclose(s.position, expected, atol=1e-12)
        q_d = [math.cos(alpha / 2), 0, 0, math.sin(alpha / 2)]
        assert abs(abs(float(np.dot(s.quaternion, q_d))) - 1.0) < 1e-12
        assert_allclose(np.linalg.norm(s.position - [0, 0, 5.09]), 5.0, atol=1e-12)


def test_sphere_starts_at_the_papers_initial_condition() -> None:
    s = build("sphere").sample(0.0)
    assert_allclose(s.position, [0.0, 0.0, 0.09], atol=1e-12)
    assert_allclose(s.quaternion, [1.0, 0.0, 0.0, 0.0], atol=1e-12)


def test_sphere_heading_faces_the_centre() -> None:
    tr = build("sphere")
    for t in np.linspace(1.0, 120.0, 40):
        s = tr.sample(float(t) - 1e-9)
        to_centre = np.array([0.0, 0.0, 5.09]) - s.position
        heading = quat.rotate(s.quaternion, [1.0, 0.0, 0.0])
        horizontal = to_centre[:2] / np.linalg.norm(to_centre[:2])
        assert_allclose(heading[:2], horizontal, atol=1e-9)
        assert abs(heading[2]) < 1e-12


def test_sphere_heading_crosses_180_deg_before_120_s() -> None:
    tr = build("sphere")
    yaw = np.array([quat.to_euler(tr.sample(float(t)).quaternion)[2]
                    for t in np.arange(0.0, 120.0, 0.5)])
    jumps = np.flatnonzero(np.abs(np.diff(yaw)) > math.pi)
    assert jumps.size == 1
    assert_allclose(jumps[0] * 0.5, 63 * math.pi / 4, atol=0.5)


# ---------------------------------------------------------------------- step
@pytest.mark.parametrize("vehicle", list(VEHICLES))
def test_step_reaches_depth_and_heading_and_uses_the_limits(vehicle: str) -> None:
    veh = VEHICLES[vehicle]
    tr = build("step", veh)
    start, end = tr.sample(0.0), tr.sample(tr.duration)
    assert_allclose(start.position, 0.0)
    assert_allclose(start.velocity, 0.0, atol=1e-12)
    assert_allclose(end.position, [0.0, 0.0, 5.0], atol=1e-12)
    assert_allclose(quat.to_euler(end.quaternion), [0.0, 0.0, math.radians(45)], atol=1e-12)
    # the duration is the shortest one: some axis reaches its limit (to the grid accuracy)
    times = np.linspace(0, tr.duration, 2001)
    vel = np.max([np.abs(tr.sample(float(t)).velocity) for t in times], axis=0)
    acc = np.max([np.abs(tr.sample(float(t)).acceleration) for t in times], axis=0)
    use = max(np.max(vel / veh.limits.max_velocity), np.max(acc / veh.limits.max_acceleration))
    assert 0.99 < use <= 1.0


def test_step_y_variant_and_heave_duration() -> None:
    tr = build("step_y")
    assert_allclose(tr.sample(tr.duration + 1).position, [0.0, 3.0, 5.0], atol=1e-12)
    # pure heave step, level: w_max = 15/8 * 5 / T must equal the heave limit
    heave = build("step", yaw_deg=0.0)
    assert_allclose(heave.duration, PEAK_RATE * 5.0 / V8.limits.max_velocity[2], rtol=2e-3)


# --------------------------------------------------------------------- helix
def test_helix_geometry() -> None:
    tr = build("helix", initial_position_ned=[1.0, 2.0, 3.0], initial_yaw_deg=30.0)
    assert tr.duration == 60.0
    start, end = tr.sample(0.0), tr.sample(60.0)
    assert_allclose(start.position, [1.0, 2.0, 3.0], atol=1e-12)
    assert_allclose(end.position, [1.0, 2.0, 7.0], atol=1e-9)  # one turn, 4 m down
    yaw0 = math.radians(30.0)
    centre = np.array([1.0, 2.0]) + 4.0 * np.array([-math.sin(yaw0), math.cos(yaw0)])
    for t in np.linspace(0, 59.9, 30):
        s = tr.sample(float(t))
        assert_allclose(np.linalg.norm(s.position[:2] - centre), 4.0, atol=1e-12)
        # tangent heading: no sway, constant surge 2 pi r / T and heave 4 / 60
        assert_allclose(s.velocity[:3], [2 * math.pi * 4 / 60, 0.0, 4 / 60], atol=1e-12)
        assert_allclose(s.acceleration, 0.0, atol=1e-12)


def test_helix_with_a_ramp_starts_and_ends_at_rest_on_the_same_path() -> None:
    plain = build("helix")
    ramped = build("helix", ramp_time=10.0)
    assert ramped.duration == 60.0
    assert_allclose(ramped.sample(0.0).velocity, 0.0, atol=1e-12)
    assert_allclose(ramped.sample(60.0 - 1e-9).velocity, 0.0, atol=1e-9)
    assert_allclose(ramped.sample(60.0).position, plain.sample(60.0).position, atol=1e-9)
    cruise = 60.0 / 50.0
    assert_allclose(ramped.sample(30.0).velocity[0], cruise * 2 * math.pi * 4 / 60, rtol=1e-12)
    for t in interior_times(ramped):
        s = ramped.sample(float(t))
        v_ned, omega, accel = central_derivatives(ramped, float(t))
        assert_allclose(quat.rotation_matrix(s.quaternion) @ s.velocity[:3], v_ned, atol=1e-7)
        assert_allclose(s.velocity[3:], omega, atol=1e-7)
        assert_allclose(s.acceleration, accel, atol=2e-6)
    with pytest.raises(TrajectoryError, match="ramp_time"):
        build("helix", ramp_time=31.0)


def test_helix_to_port_turns_the_other_way() -> None:
    tr = build("helix", direction=-1)
    assert tr.sample(1.0).velocity[5] < 0.0
    assert tr.sample(10.0).position[1] < 0.0


# ------------------------------------------------------------------ yaw wrap
def test_yaw_wrap_crosses_180_with_a_continuous_quaternion() -> None:
    tr = build("yaw_wrap", initial_position_ned=[0.0, 0.0, 2.0])
    times = np.arange(0.0, tr.duration, 0.1)
    samples = [tr.sample(float(t)) for t in times]
    yaw = np.array([quat.to_euler(s.quaternion)[2] for s in samples])
    assert np.sum(np.abs(np.diff(yaw)) > math.pi) == 4  # two sweeps there and back
    unwrapped = np.unwrap(yaw)
    assert_allclose(np.degrees(unwrapped.min()), 150.0, atol=1e-6)
    assert_allclose(np.degrees(unwrapped.max()), 210.0, atol=1e-3)
    steps = [min(np.linalg.norm(a.quaternion - b.quaternion), np.linalg.norm(a.quaternion
             + b.quaternion)) for a, b in zip(samples[:-1], samples[1:], strict=True)]
    assert max(steps) < 0.01
    assert all(np.allclose(s.position, [0.0, 0.0, 2.0]) for s in samples)


# ---------------------------------------------------------------------- goto
def test_goto_takes_the_shortest_heading() -> None:
    start = pose_from_yaw([0.0, 0.0, 1.0], math.radians(170.0))
    target = pose_from_yaw([0.0, 0.0, 1.0], math.radians(-170.0))
    tr = goto(start, target, V8)
    rates = [tr.sample(float(t)).velocity[5] for t in np.linspace(0.1, tr.duration - 0.1, 20)]
    assert min(rates) > 0.0  # turns +20 deg through 180, not -340 deg
    yaw_end = quat.to_euler(tr.sample(tr.duration).quaternion)[2]
    assert_allclose(math.degrees(yaw_end), -170.0, atol=1e-9)
    # the pure yaw turn is limited by the yaw rate or acceleration of the vehicle
    theta = math.radians(20.0)
    expected = max(PEAK_RATE * theta / V8.limits.max_velocity[5],
                   math.sqrt(PEAK_ACCELERATION * theta / V8.limits.max_acceleration[5]))
    assert_allclose(tr.duration, expected, rtol=2e-3)


def test_goto_duration_scales_and_respects_a_longer_request() -> None:
    start = pose_from_yaw([0.0, 0.0, 0.0], 0.0)
    target = pose_from_yaw([10.0, 0.0, 0.0], 0.0)
    shortest = minimum_duration(start, target, V8.limits)
    # straight surge: T = max(15/8 D / u_max, sqrt(10/sqrt3 D / a_max))
    assert_allclose(shortest, max(PEAK_RATE * 10.0 / 1.0, math.sqrt(PEAK_ACCELERATION * 10 / 0.5)),
                    rtol=2e-3)
    assert goto(start, target, V8, duration=60.0).duration == 60.0
    assert goto(start, target, V8, duration=1.0).duration == pytest.approx(shortest)
    same = goto(start, start, V8)
    assert same.duration == 0.0
    assert_allclose(same.sample(3.0).position, start.position)


@pytest.mark.parametrize("seed", range(4))
def test_goto_duration_is_the_shortest_within_the_limits_in_6_dof(seed: int) -> None:
    rng = np.random.default_rng(seed)
    start = make_pose(rng.uniform(-5, 5, 3) + [0, 0, 10], quat.from_euler(*rng.uniform(-1, 1, 3)))
    target = make_pose(rng.uniform(-5, 5, 3) + [0, 0, 10],
                       quat.from_euler(*rng.uniform(-1, 1, 3)))
    tr = goto(start, target, V8)
    times = np.linspace(0.0, tr.duration, 3001)
    vel, acc = body_peaks(tr, times)
    use = max(np.max(vel / V8.limits.max_velocity), np.max(acc / V8.limits.max_acceleration))
    assert 0.99 < use <= 1.0


def test_goto_does_not_keep_references_to_its_inputs() -> None:
    position = np.array([1.0, 1.0, 1.0])
    tr = goto((np.zeros(3), quat.IDENTITY), (position, quat.IDENTITY), V8)
    position[:] = 100.0
    assert_allclose(tr.sample(tr.duration).position, [1.0, 1.0, 1.0])


def test_goto_refuses_bad_poses() -> None:
    with pytest.raises(TrajectoryError, match="goto target position"):
        goto(pose_from_yaw([0, 0, 0], 0.0), ([math.nan, 0, 0], quat.IDENTITY), V8)
    with pytest.raises(TrajectoryError, match="quaternion"):
        goto(pose_from_yaw([0, 0, 0], 0.0), ([0, 0, 0], [0, 0, 0, 0]), V8)


# ----------------------------------------------------------------- waypoints
def test_waypoints_stop_at_every_pose() -> None:
    tr = build("waypoints")
    assert isinstance(tr, Chain)
    assert len(tr.segments) == len(WAYPOINTS)
    ends = np.cumsum([seg.duration for seg in tr.segments])
    for end, row in zip(ends, WAYPOINTS, strict=True):
        s = tr.sample(float(end))
        assert_allclose(s.position, row[:3], atol=1e-9)
        assert_allclose(math.degrees(quat.to_euler(s.quaternion)[2]), row[3], atol=1e-6)
        assert_allclose(s.velocity, 0.0, atol=1e-9)
    assert tr.duration == pytest.approx(ends[-1])


def test_waypoints_need_two_poses_and_four_numbers_each() -> None:
    with pytest.raises(TrajectoryError, match="at least 2"):
        waypoints([pose_from_yaw([0, 0, 0], 0.0)], V8)
    with pytest.raises(TrajectoryError, match=r"waypoints\[0\]"):
        build("waypoints", waypoints=[[1.0, 2.0, 3.0]])


# ---------------------------------------------------------------------- hold
def test_hold_is_open_ended_and_motionless() -> None:
    tr = build("hold", initial_position_ned=[1.0, -2.0, 3.0], initial_yaw_deg=-90.0)
    assert isinstance(tr, Hold)
    assert tr.duration == math.inf
    for t in (0.0, 10.0, 1e7):
        s = tr.sample(t)
        assert_allclose(s.position, [1.0, -2.0, 3.0])
        assert_allclose(math.degrees(quat.to_euler(s.quaternion)[2]), -90.0)
        assert_allclose(s.state()[7:], 0.0)


# ----------------------------------------------------------------- lawnmower
def test_lawnmower_legs_spacing_depth_and_end() -> None:
    legs, spacing, depth, length = 4, 5.0, 6.0, 20.0
    tr = build("lawnmower", legs=legs, spacing=spacing, depth=depth, speed=0.5,
               leg_length=length, initial_position_ned=[10.0, 0.0, 0.0], initial_yaw_deg=90.0)
    assert isinstance(tr, Chain)  # descent to the survey depth comes first
    lead_in, survey = tr.segments
    assert_allclose(lead_in.sample(lead_in.duration).position, [10.0, 0.0, depth])
    times = np.linspace(0.0, survey.duration, 4001)
    samples = [survey.sample(float(t)) for t in times]
    positions = np.array([s.position for s in samples])
    assert_allclose(positions[:, 2], depth)
    # first leg heads east (yaw 90), the survey advances to starboard (south = -x)
    east = positions[:, 1]
    assert_allclose([east.min(), east.max()], [0.0 - 0.0, length], atol=2 * spacing / math.pi
                    + 1e-9)
    assert_allclose(positions[-1], [10.0 - (legs - 1) * spacing, 0.0, depth], atol=1e-9)
    # legs: at mid-leg the heading is along +-east and the speed the survey speed
    period = (length + 2 * spacing) / 0.5
    for k in range(legs):
        t_mid = survey.ramp_time / 2 + 0.5 * length / 0.5 + k * period
        s = survey.sample(t_mid)
        assert_allclose(s.velocity[:3], [0.5, 0.0, 0.0], atol=1e-9)
        assert_allclose(s.position[0], 10.0 - k * spacing, atol=1e-9)
        yaw = math.degrees(quat.to_euler(s.quaternion)[2])
        assert_allclose(yaw, 90.0 if k % 2 == 0 else -90.0, atol=1e-9)
    # heading is the path tangent everywhere: no sway
    assert max(abs(s.velocity[1]) for s in samples) < 1e-9
    speeds = np.array([s.velocity[0] for s in samples])
    assert speeds.max() <= 0.5 + 1e-12


def test_lawnmower_to_port_and_at_the_start_depth() -> None:
    tr = build("lawnmower", legs=2, side="port", depth=0.0)
    end = tr.sample(tr.duration).position
    assert_allclose(end, [0.0, -5.0, 0.0], atol=1e-9)
    assert not isinstance(tr, Chain)


def test_lawnmower_refuses_bad_parameters() -> None:
    start = pose_from_yaw([0, 0, 0], 0.0)
    with pytest.raises(TrajectoryError, match="speed-up"):
        lawnmower(start, V8, legs=1, leg_length=0.1, speed=0.5)
    with pytest.raises(TrajectoryError, match="exceeds the limits"):
        lawnmower(start, V8, speed=0.9, spacing=1.0)
    with pytest.raises(TrajectoryError, match="depth"):
        lawnmower(start, V8, depth=V8.limits.max_depth + 1)
    with pytest.raises(TrajectoryError, match="side"):
        lawnmower(start, V8, side="left")
    with pytest.raises(TrajectoryError, match="legs"):
        lawnmower(start, V8, legs=0)


# ------------------------------------------------------------------ registry
def test_registry_names_and_errors() -> None:
    assert set(scenario_names()) == {"sphere", "step", "step_y", "helix", "yaw_wrap", "goto",
                                     "waypoints", "hold", "lawnmower"}
    with pytest.raises(TrajectoryError, match="known scenarios: sphere, step"):
        make_trajectory("circle", V8)
    with pytest.raises(TrajectoryError, match=r"unknown parameter\(s\) \['depht'\].*depth"):
        make_trajectory("step", V8, depht=3.0)
    with pytest.raises(TrajectoryError, match="radius"):
        make_trajectory("helix", V8, radius=-1.0)
    with pytest.raises(TrajectoryError, match="bad parameter value"):
        make_trajectory("step", V8, depth="deep")
    assert scenario_parameters("lawnmower")["spacing"] == 5.0
    assert isinstance(make_trajectory("step", "auvdh"), Goto)


# ------------------------------------------------------------------- sampled
def test_sample_times() -> None:
    assert_allclose(sample_times(1.0, dt=0.25), [0, 0.25, 0.5, 0.75, 1.0])
    assert_allclose(sample_times(1.1, dt=0.5), [0, 0.5, 1.0, 1.1])
    assert_allclose(sample_times(math.inf), [0.0])
    assert_allclose(sample_times(math.inf, dt=1.0, horizon=2.0), [0, 1, 2])
    assert len(sample_times(100.0, dt=0.1, max_points=11)) == 11
    with pytest.raises(TrajectoryError, match="dt"):
        sample_times(1.0, dt=0.0)


def test_sampled_trajectory_interpolates_an_analytic_plan() -> None:
    tr = build("helix")
    times = sample_times(tr.duration, dt=0.1)
    samples = [tr.sample(float(t)) for t in times]
    sampled = SampledTrajectory(times, [s.position for s in samples],
                                [s.quaternion for s in samples],
                                [s.velocity for s in samples],
                                [s.acceleration for s in samples])
    assert sampled.duration == tr.duration
    for t in np.linspace(0.0, 59.9, 50):
        a, b = tr.sample(float(t)), sampled.sample(float(t))
        # chord error of a 4 m circle sampled every 0.042 m: r (1 - cos(dphi/2)) ~ 5e-5 m
        assert np.linalg.norm(a.position - b.position) < 1e-4
        assert abs(abs(float(a.quaternion @ b.quaternion)) - 1.0) < 1e-9
        assert_allclose(a.velocity, b.velocity, atol=1e-9)
    assert_allclose(sampled.sample(70.0).velocity, 0.0)
    single = SampledTrajectory([0.0], [[1, 2, 3]], [[1, 0, 0, 0]], [[1] * 6], [[0] * 6])
    assert_allclose(single.sample(5.0).velocity, 0.0)


def test_slerp_follows_the_shortest_arc() -> None:
    q0 = quat.from_euler(0, 0, math.radians(170))
    q1 = -quat.from_euler(0, 0, math.radians(-170))  # the sign must not matter
    mid = slerp(q0, q1, 0.5)
    assert_allclose(abs(math.degrees(quat.to_euler(mid)[2])), 180.0, atol=1e-9)
    assert_allclose(abs(slerp(q0, q1, 1.0) @ q1), 1.0)


def test_slerp_closed_form_equals_the_exp_log_form() -> None:
    """q0 (x) exp(f log(q0* (x) q1)) on the shortest arc, for random pairs and fractions."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        q0, q1 = (quat.normalize(rng.normal(size=4)) for _ in range(2))
        f = float(rng.uniform())
        rel = quat.multiply(quat.conjugate(q0), q1)
        rel = rel if rel[0] >= 0.0 else -rel
        expected = quat.multiply(q0, quat.exp(f * quat.log(rel)))
        got = slerp(q0, q1, f)
        assert min(np.linalg.norm(got - expected), np.linalg.norm(got + expected)) < 1e-12
    q = quat.from_euler(0.1, 0.2, 0.3)
    assert_allclose(slerp(q, q, 0.4), q, atol=1e-15)


def test_sampled_trajectory_validates_its_arrays() -> None:
    with pytest.raises(TrajectoryError, match="increasing"):
        SampledTrajectory([0.0, 0.0], np.zeros((2, 3)), [[1, 0, 0, 0]] * 2, np.zeros((2, 6)),
                          np.zeros((2, 6)))
    with pytest.raises(TrajectoryError, match="positions"):
        SampledTrajectory([0.0], np.zeros((1, 2)), [[1, 0, 0, 0]], np.zeros((1, 6)),
                          np.zeros((1, 6)))
    with pytest.raises(TrajectoryError, match="NaN"):
        SampledTrajectory([0.0], [[math.nan, 0, 0]], [[1, 0, 0, 0]], np.zeros((1, 6)),
                          np.zeros((1, 6)))
    with pytest.raises(TrajectoryError, match="quaternions"):
        SampledTrajectory([0.0], np.zeros((1, 3)), [[0, 0, 0, 0]], np.zeros((1, 6)),
                          np.zeros((1, 6)))


# ------------------------------------------------------------------ re-plan
MOVING_STARTS = [("helix", 20.0), ("sphere", 60.0), ("yaw_wrap", 13.0), ("lawnmower", 70.0)]


@pytest.mark.parametrize(("name", "t"), MOVING_STARTS)
def test_goto_from_a_moving_reference_continues_its_motion(name: str, t: float) -> None:
    start = build(name).sample(t)
    assert np.max(np.abs(start.velocity)) > 0.01
    target = pose_from_yaw([2.0, -3.0, 4.0], math.radians(-150.0))
    tr = goto_from(start, target, V8)
    if name == "lawnmower":  # mid-turn: bending the turn towards the target breaks sway limits
        assert isinstance(tr, Chain) and isinstance(tr.segments[0], GotoFromMotion)
        assert isinstance(tr.segments[1], Goto)
    else:
        assert isinstance(tr, GotoFromMotion)
    first = tr.sample(0.0)
    assert_allclose(first.position, start.position, atol=1e-12)
    assert abs(abs(float(first.quaternion @ start.quaternion)) - 1.0) < 1e-12
    assert_allclose(first.velocity, start.velocity, atol=1e-12)
    assert_allclose(first.acceleration, start.acceleration, atol=1e-12)
    end = tr.sample(tr.duration)
    assert_allclose(end.position, target.position, atol=1e-9)
    assert abs(abs(float(end.quaternion @ target.quaternion)) - 1.0) < 1e-12
    near_end = tr.sample(tr.duration * (1 - 1e-6))
    assert_allclose(near_end.velocity, 0.0, atol=1e-9)
    for t_ in interior_times(tr, count=12):
        s = tr.sample(float(t_))
        v_ned, omega, accel = central_derivatives(tr, float(t_))
        assert_allclose(quat.rotation_matrix(s.quaternion) @ s.velocity[:3], v_ned, atol=1e-7)
        assert_allclose(s.velocity[3:], omega, atol=1e-7)
        assert_allclose(s.acceleration, accel, atol=2e-6)
    # within the limits, and not much slower than needed
    vel, acc = body_peaks(tr, np.linspace(0.0, tr.duration, 3001))
    use = max(np.max(vel / V8.limits.max_velocity), np.max(acc / V8.limits.max_acceleration))
    assert 0.97 < use <= 1.0


def test_goto_from_rest_is_the_straight_line_goto() -> None:
    start = build("hold", initial_position_ned=[1.0, 2.0, 3.0]).sample(0.0)
    target = pose_from_yaw([4.0, 0.0, 6.0], 1.0)
    tr = goto_from(start, target, V8)
    assert isinstance(tr, Goto)
    moving = GotoFromMotion(start, target, tr.duration)
    for t in np.linspace(0.0, tr.duration, 9):
        a, b = tr.sample(float(t)), moving.sample(float(t))
        assert_allclose(b.position, a.position, atol=1e-12)
        assert_allclose(b.velocity, a.velocity, atol=1e-12)
        assert_allclose(b.acceleration, a.acceleration, atol=1e-12)


def test_waypoints_from_a_moving_reference() -> None:
    start = build("helix").sample(30.0)
    poses = [pose_from_yaw([0.0, 5.0, 3.0], 0.0), pose_from_yaw([5.0, 5.0, 3.0], 1.5)]
    tr = waypoints_from(start, poses, V8)
    assert isinstance(tr, Chain)
    assert_allclose(tr.sample(0.0).velocity, start.velocity, atol=1e-12)
    assert_allclose(tr.sample(tr.segments[0].duration).position, poses[0].position, atol=1e-9)
    assert_allclose(tr.sample(tr.duration).position, poses[1].position, atol=1e-9)
    assert isinstance(waypoints_from(start, poses[:1], V8), GotoFromMotion)
    with pytest.raises(TrajectoryError, match="at least one"):
        waypoints_from(start, [], V8)


def test_stopping_brings_the_motion_smoothly_to_rest() -> None:
    # moving at constant NED velocity while turning (zero NED acceleration)
    start = sample_from_world([1.0, 2.0, 3.0], quat.from_euler(0.1, 0.0, 0.5), [0.3, -0.2, 0.1],
                              [0.0, 0.0, 0.0], [0.0, 0.02, 0.2], [0.0, 0.0, 0.0])
    stop = stopping(start, 4.0)
    speeds = np.array([np.linalg.norm(stop.sample(float(t)).velocity[:3])
                       for t in np.linspace(0, 4.0, 401)])
    assert np.all(np.diff(speeds) <= 1e-12)
    tau = np.linspace(0, 1, 11)
    assert_allclose(speeds[::40], speeds[0] * (1 - 3 * tau**2 + 2 * tau**3), atol=1e-12)
    yaw_rates = [stop.sample(float(t)).velocity[5] for t in np.linspace(0, 4.0, 401)]
    assert_allclose(yaw_rates[0], start.velocity[5])
    assert_allclose(stop.sample(4.0).velocity, 0.0)


def test_goto_from_a_reference_far_beyond_the_limits_starts_at_rest() -> None:
    fast = build("sphere", alpha_rate=0.5)
    assert limit_violations(fast, V8.limits) != []
    start = fast.sample(100.0)
    target = pose_from_yaw([3.0, 0.0, 1.0], 0.0)
    tr = goto_from(start, target, V8)
    assert isinstance(tr, Goto)
    assert_allclose(tr.sample(0.0).position, start.position)
    assert_allclose(tr.sample(tr.duration).position, target.position, atol=1e-9)
    assert limit_violations(tr, V8.limits) == []

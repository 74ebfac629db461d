"""Navigation pipeline on a 10-minute lawnmower survey of auvdh (seeded, offline).

The truth is the Fossen model of auvdh flown by the survey guidance of
``auv_control.navigation`` on ground truth (0.75 m/s, 10 m depth, 60 m legs).
To keep this file fast the long runs use a 50 Hz IMU and 50 Hz plant step
(the shipped default is 100 Hz); DVL 10 Hz and pressure 20 Hz as shipped.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import chi2

from auv_control.ekf import DP, DP_NORTH_EAST, DTHETA, DV, PVA, ErrorStateEkf
from auv_control.navigation import (
    METRIC_KEYS,
    NORTH_EAST,
    NavigationPipeline,
    SurveyPlan,
    navigation_metrics,
    replay_navigation,
    simulate_survey,
)
from auv_dynamics import quaternion as quat
from auv_dynamics.model import LINEAR_VELOCITY, POSITION, QUATERNION, make_state
from auv_dynamics.sensors import (
    DvlMeasurement,
    DvlWaterMeasurement,
    PressureMeasurement,
    SensorSuite,
)
from auv_dynamics.vehicle import load_vehicle

DT = 0.02
RATES = {"imu": 1.0 / DT}
NEES_DOF = 9
DVL_TYPES = (DvlMeasurement, DvlWaterMeasurement)


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle("auvdh")


@pytest.fixture(scope="module")
def truth(vehicle):
    return simulate_survey(vehicle, SurveyPlan(), duration=600.0, dt=DT)


@pytest.fixture(scope="module")
def survey(vehicle, truth):
    nav = NavigationPipeline(vehicle, seed=3, rates=RATES)
    x_est, nees, cov = replay_navigation(truth, nav)
    metrics = navigation_metrics(truth.t, truth.x_true, x_est, nees)
    print("10-min lawnmower, no position fix:", metrics, nav.ekf.counters())
    return x_est, nees, cov, metrics, nav


def test_truth_is_a_lawnmower_at_cruise_speed(truth):
    speed = np.linalg.norm(truth.x_true[:, LINEAR_VELOCITY][:, :2], axis=1)
    assert 0.5 <= np.median(speed) <= 1.0
    distance = np.sum(np.linalg.norm(np.diff(truth.x_true[:, NORTH_EAST], axis=0), axis=1))
    assert distance > 400.0
    assert np.max(np.abs(truth.depth_error)) < 0.05
    headings = np.array([quat.to_euler(q)[2] for q in truth.x_true[::500, QUATERNION]])
    assert np.any(np.abs(headings) < 0.1) and np.any(np.abs(np.abs(headings) - math.pi) < 0.1)


def test_ten_minute_survey_drift_depth_attitude(survey):
    _, _, _, metrics, _ = survey
    assert set(metrics) == set(METRIC_KEYS)
    assert metrics["nav_horizontal_error_pct_distance"] <= 1.0
    assert metrics["nav_depth_rms_m"] <= 0.05
    assert metrics["nav_attitude_rms_deg"] <= 1.0


def test_ten_minute_survey_nees_is_consistent(survey):
    _, nees, _, metrics, nav = survey
    # the time-averaged NEES of a consistent filter is the number of error states;
    # a single correlated run cannot support the tight Monte-Carlo bound, so the
    # mean must lie in the two-sided 95 % interval of one chi-square sample (9 dof, 11
    # with the current states) and at most 10 % of the epochs may exceed its 95 % quantile
    assert nav.nees_dof == NEES_DOF + 2
    lo, hi = chi2.ppf([0.025, 0.975], nav.nees_dof)
    assert lo <= metrics["nav_nees_mean"] <= hi
    assert np.mean(nees > chi2.ppf(0.95, nav.nees_dof)) <= 0.10


def test_depth_bias_of_paper_001_is_carried(survey):
    _, _, _, _, nav = survey
    # the installation bias (0.3 m) is calibrated; without a depth reference the
    # residual stays at its prior, so the estimate is within 3 sigma of the truth
    estimated = float(nav.ekf.nominal()["depth_bias"])
    assert abs(estimated - nav.sensors.pressure_bias_m) < 3 * 0.01
    assert abs(estimated - 0.3) < 0.05


def test_dvl_dropout_grows_covariance_then_recovers(vehicle, truth):
    def drop(t, ms):  # the whole DVL: bottom and water track
        return [m for m in ms if not (isinstance(m, DVL_TYPES) and 60.0 <= t < 90.0)]

    nav = NavigationPipeline(vehicle, seed=5, rates=RATES)
    x_est, nees, cov = replay_navigation(truth, nav, until=150.0, edit=drop)
    t = truth.t[: len(x_est)]
    vel_std = np.sqrt(cov[:, DV].sum(axis=1))
    pos_std = np.sqrt(cov[:, DP_NORTH_EAST].sum(axis=1))
    k60, k90, k100 = (int(np.searchsorted(t, s)) for s in (60.0, 89.98, 100.0))
    assert vel_std[k90] > 3.0 * vel_std[k60]
    assert pos_std[k90] > pos_std[k60]
    assert np.all(np.diff(vel_std[k60:k90]) >= -1e-12)  # grows during the whole dropout
    assert vel_std[k100] < 1.5 * vel_std[k60]  # back to the DVL-aided level
    err = np.linalg.norm(x_est[:, NORTH_EAST] - truth.x_true[: len(x_est), NORTH_EAST], axis=1)
    assert np.all(np.isfinite(x_est)) and err.max() < 1.0
    assert np.mean(nees[k60:]) < chi2.ppf(0.975, nav.nees_dof)
    print(f"DVL dropout 60-90 s: velocity std {vel_std[k60]:.4f} -> {vel_std[k90]:.4f} -> "
          f"{vel_std[k100]:.4f} m/s, max horizontal error {err.max():.3f} m")


def test_injected_outliers_are_rejected(vehicle, truth):
    injected = {"dvl": 0, "depth": 0}

    def corrupt(t, ms):
        out = []
        for m in ms:
            every_5s = round(t * 50) % 250 == 0 and t > 5.0
            if isinstance(m, DvlMeasurement) and every_5s:
                injected["dvl"] += 1
                m = DvlMeasurement(m.t, m.velocity_frd + np.array([1.5, -1.0, 0.5]),
                                   m.variance, m.valid)
            elif isinstance(m, PressureMeasurement) and every_5s:
                injected["depth"] += 1
                m = PressureMeasurement(m.t, m.pressure_pa + 3.0 * 1025.0 * 9.81, m.variance)
            out.append(m)
        return out

    clean = NavigationPipeline(vehicle, seed=8, rates=RATES)
    x_clean, _, _ = replay_navigation(truth, clean, until=60.0)
    dirty = NavigationPipeline(vehicle, seed=8, rates=RATES)
    x_dirty, _, _ = replay_navigation(truth, dirty, until=60.0, edit=corrupt)
    c = dirty.ekf.counters()
    assert injected["dvl"] >= 10 and injected["depth"] >= 10
    assert c["dvl_rejected"] - clean.ekf.counters()["dvl_rejected"] == injected["dvl"]
    assert c["depth_rejected"] - clean.ekf.counters()["depth_rejected"] == injected["depth"]
    # dropping a handful of samples changes the estimate by far less than an outlier
    assert np.max(np.abs(x_dirty[:, POSITION] - x_clean[:, POSITION])) < 0.05


def test_position_fixes_bound_the_horizontal_error(vehicle, truth):
    nav = NavigationPipeline(vehicle, seed=2, position_fix=True, rates=RATES)
    x_est, nees, cov = replay_navigation(truth, nav, until=120.0)
    assert nav.ekf.counters()["position"] >= 55
    # the fixes (1 m std) pull the horizontal covariance to a steady level
    pos_std = np.sqrt(cov[:, DP_NORTH_EAST].sum(axis=1))
    assert pos_std[-1] < 1.0
    assert np.mean(nees) < chi2.ppf(0.975, nav.nees_dof)


def test_closing_the_loop_through_the_ekf(vehicle, truth):
    duration = 150.0
    nav = NavigationPipeline(vehicle, seed=4, rates=RATES)
    through_ekf = simulate_survey(vehicle, SurveyPlan(), duration=duration, dt=DT, navigation=nav)
    n = len(through_ekf.t)
    gt_rms = float(np.sqrt(np.mean(truth.cross_track[:n] ** 2 + truth.depth_error[:n] ** 2)))
    print(f"survey tracking RMS over {duration:.0f} s: ground truth {gt_rms:.3f} m, "
          f"through the EKF {through_ekf.tracking_rms_m:.3f} m")
    assert through_ekf.tracking_rms_m <= 2.0 * gt_rms


def test_metrics_against_hand_computed_values():
    t = np.arange(5.0)
    xt = np.array([make_state(position=(k, 0.0, 5.0)) for k in range(5)])
    xe = xt.copy()
    xe[:, NORTH_EAST] += [3.0, 4.0]  # 5 m horizontal error everywhere
    xe[:, 2] += [0.0, 0.1, -0.1, 0.1, -0.1]
    xe[:, QUATERNION] = quat.from_euler(0.0, 0.0, math.radians(2.0))
    m = navigation_metrics(t, xt, xe, nees=[9.0, 9.0, 9.0, 6.0, 12.0])
    assert m["nav_horizontal_error_pct_distance"] == pytest.approx(100.0 * 5.0 / 4.0)
    assert m["nav_horizontal_rms_m"] == pytest.approx(5.0)
    assert m["nav_depth_rms_m"] == pytest.approx(math.sqrt(4 * 0.01 / 5))
    assert m["nav_attitude_rms_deg"] == pytest.approx(2.0)
    assert m["nav_nees_mean"] == pytest.approx(9.0)
    windowed = navigation_metrics(t, xt, xe, metrics_from=1.0)
    assert windowed["nav_depth_rms_m"] == pytest.approx(0.1)
    assert windowed["nav_nees_mean"] is None
    still = navigation_metrics(t, np.repeat(xt[:1], 5, axis=0), np.repeat(xe[:1], 5, axis=0))
    assert still["nav_horizontal_error_pct_distance"] is None
    with pytest.raises(ValueError, match="13"):
        navigation_metrics(t, xt[:, :7], xe)


def test_pipeline_is_deterministic_for_a_seed(vehicle, truth):
    a = replay_navigation(truth, NavigationPipeline(vehicle, seed=1, rates=RATES), until=5.0)[0]
    b = replay_navigation(truth, NavigationPipeline(vehicle, seed=1, rates=RATES), until=5.0)[0]
    np.testing.assert_array_equal(a, b)


def test_seed_gives_the_sensor_noise_and_the_initial_error(vehicle, truth):
    """The pipeline of a seed is its sensor suite feeding a filter started at the first true
    state plus an error drawn from the filter's initial covariance (``SeedSequence([seed, 7])``;
    the current states from ``SeedSequence([seed, 11])``), built here by hand from those
    parts."""
    seed = 2
    got = replay_navigation(truth, NavigationPipeline(vehicle, seed=seed, rates=RATES),
                            until=5.0)[0]
    suite = SensorSuite(vehicle, seed=seed, rates=RATES)
    ekf = ErrorStateEkf(vehicle)
    p0 = ekf.params.initial_covariance()
    rng = np.random.default_rng(np.random.SeedSequence([seed, 7]))
    err = rng.standard_normal(9) * np.sqrt(np.diag(p0)[PVA])  # position, velocity, attitude
    x0 = truth.x_true[0]
    q0 = quat.multiply(x0[QUATERNION], quat.exp(err[DTHETA]))
    v0 = quat.rotate(x0[QUATERNION], x0[LINEAR_VELOCITY]) + err[DV]
    dc = ekf.layout.dc  # still water: the current starts at a draw from its prior
    current = np.random.default_rng(np.random.SeedSequence([seed, 11])).standard_normal(2) \
        * np.sqrt(np.diag(p0)[dc])
    ekf.initialize(0.0, x0[POSITION] + err[DP], q0, v0, p0, current_ne=current)
    expected = []
    for k in range(len(got)):
        for m in suite.measure(float(truth.t[k]), truth.x_true[k], truth.nu_dot[k]):
            ekf.fuse(m)
        expected.append(ekf.state())
    np.testing.assert_array_equal(got, np.array(expected))


def test_initial_state_is_used(vehicle, truth):
    x0 = truth.x_true[0].copy()
    x0[POSITION] += [1.0, -2.0, 0.0]
    nav = NavigationPipeline(vehicle, seed=0, initial_state=x0, rates=RATES)
    est = nav.update(0.0, truth.x_true[0], truth.nu_dot[0])
    np.testing.assert_allclose(est[NORTH_EAST], x0[NORTH_EAST], atol=1e-9)


def test_nftsmc_sphere_through_the_ekf():
    """Paper 000's NFTSMC sphere run (vectored8) closed through the EKF (offline runner).

    On ground truth the NFTSMC tracks the sphere to about a millimetre, so the true
    position error through the EKF is the navigation error itself: the run must stay
    within the ground-truth error plus twice the navigation RMS, and the controller
    must track what it sees (its estimate) within a few ground-truth RMS.
    """
    from auv_control.closed_loop import SimConfig, run

    def position_rms(a, b):
        return float(np.sqrt(np.mean(np.sum((a[:, POSITION] - b[:, POSITION]) ** 2, axis=1))))

    config = dict(vehicle="vectored8", controller="nftsmc", scenario="sphere", duration=40.0)
    gt = run(SimConfig(**config, nav="ground_truth"))
    ekf = run(SimConfig(**config, nav="ekf"))
    gt_rms = position_rms(gt.x, gt.x_ref)
    true_rms = position_rms(ekf.x, ekf.x_ref)
    seen_rms = position_rms(ekf.x_est, ekf.x_ref)
    nav_rms = position_rms(ekf.x, ekf.x_est)
    print(f"NFTSMC sphere 40 s: position RMS ground truth {gt_rms:.4f} m, through the EKF "
          f"{true_rms:.4f} m (navigation RMS {nav_rms:.4f} m, tracking of the estimate "
          f"{seen_rms:.4f} m), nav metrics {ekf.metrics.get('nav_horizontal_rms_m')}")
    assert nav_rms < 0.05
    assert true_rms <= gt_rms + 2.0 * nav_rms
    assert seen_rms <= 10.0 * max(gt_rms, 1e-3)


def test_random_walk_current_has_the_filter_model_spread():
    from auv_control.navigation import random_walk_current

    t = np.arange(0.0, 100.0 + 1e-9, 0.5)
    density = 0.005
    runs = np.array([random_walk_current(t, density, seed) for seed in range(400)])
    assert np.all(runs[:, 0] == 0.0) and np.all(runs[:, :, 2] == 0.0)  # from still water
    # the variance of a random walk grows as density^2 t (within 20 %: 3 standard errors of 400)
    np.testing.assert_allclose(np.var(runs[:, -1, :2], axis=0), density ** 2 * t[-1], rtol=0.2)
    np.testing.assert_array_equal(runs[7], random_walk_current(t, density, 7))
    with pytest.raises(ValueError):
        random_walk_current(t[::-1], density, 0)


def test_replay_without_the_nees_gives_the_same_estimates(vehicle, truth):
    full = replay_navigation(truth, NavigationPipeline(vehicle, seed=2, rates=RATES), until=5.0)
    lean = replay_navigation(truth, NavigationPipeline(vehicle, seed=2, rates=RATES), until=5.0,
                             record_nees=False)
    np.testing.assert_array_equal(lean[0], full[0])  # the filter is the same
    np.testing.assert_array_equal(lean[2], full[2])
    assert np.isfinite(lean[1][0]) and np.all(np.isnan(lean[1][1:]))

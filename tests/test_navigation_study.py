"""The navigation study on short runs: its figures recomputed from its arrays, its section."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_bringup_scripts import navigation_study as ns
from auv_bringup_scripts.reproduce import navigation as section
from auv_dynamics import quaternion as quat

DURATION = 40.0


@pytest.fixture(scope="module")
def study() -> ns.NavigationStudy:
    return ns.run_study(lawnmower_duration=DURATION, current_duration=DURATION)


def _heading_rms_deg(q_true: np.ndarray, q_est: np.ndarray) -> float:
    """Heading error from the ZYX Euler angles of each attitude (a second computation)."""
    errors = []
    for a, b in zip(q_true, q_est, strict=True):
        d = quat.to_euler(b)[2] - quat.to_euler(a)[2]
        errors.append(math.degrees(math.atan2(math.sin(d), math.cos(d))))
    return math.sqrt(np.mean(np.square(errors)))


def test_lawnmower_rows_are_the_arrays_figures(study) -> None:
    truth = study.lawnmower
    assert [r["variant"] for r in study.lawnmower_rows] == list(ns.VARIANTS)
    steps = np.diff(truth.x_true[:, :2], axis=0)
    distance = float(np.sum(np.hypot(steps[:, 0], steps[:, 1])))
    assert distance == pytest.approx(ns.PLAN.speed * DURATION, rel=0.1)  # at survey speed
    for row in study.lawnmower_rows:
        x_est = study.estimates[row["variant"]]
        final = math.dist(x_est[-1, :2], truth.x_true[-1, :2])
        assert row["distance_m"] == pytest.approx(distance, rel=1e-9)
        assert row["final_horizontal_error_m"] == pytest.approx(final, rel=1e-9)
        assert row["drift_pct_distance"] == pytest.approx(100.0 * final / distance, rel=1e-9)
        assert row["heading_rms_deg"] == pytest.approx(
            _heading_rms_deg(truth.x_true[:, 3:7], x_est[:, 3:7]), rel=1e-6)
        assert row["meets_targets"] == (row["heading_rms_deg"] < ns.HEADING_TARGET_DEG
                                        and row["drift_pct_distance"] < ns.DRIFT_TARGET_PCT)
        assert row["nees_dof"] == 11  # 9 and the two current states
    with_compass, without = (study.estimates[v] for v in ns.VARIANTS)
    assert not np.array_equal(with_compass, without)  # the compass was left out of one


def test_current_turns_and_its_estimate_is_scored_after_the_first_minute(study) -> None:
    run, est = study.current_run, study.current_est
    angle = math.radians(ns.TURN_DEG * run.t[-1] / ns.TURN_DURATION)  # clockwise from above
    np.testing.assert_allclose(run.current[-1], [0.5 * math.cos(angle), 0.5 * math.sin(angle),
                                                 0.0], atol=1e-12)
    row = study.current_rows[0]
    window = run.t >= min(ns.CURRENT_SCORED_FROM, 0.5 * DURATION)
    error = np.hypot(*(est[window, :2] - run.current[window, :2]).T)
    assert row["current_rms_mps"] == pytest.approx(math.sqrt(np.mean(error ** 2)), rel=1e-9)
    assert row["current_max_error_mps"] == pytest.approx(error.max(), rel=1e-9)
    assert row["meets_target"] == (row["current_rms_mps"] < ns.CURRENT_TARGET_MPS)
    assert np.all(np.isfinite(est))  # the filter carried the current from the start


def test_figures_and_the_results_section(study, tmp_path) -> None:
    for path in (ns.plot_lawnmower(study, tmp_path / "a.png"),
                 ns.plot_current(study, tmp_path / "b.png")):
        assert path.stat().st_size > 10_000
    lines = section.document_lines({"navigation_lawnmower_rows": study.lawnmower_rows,
                                    "navigation_current_rows": study.current_rows,
                                    "navigation_wall_s": study.wall_s})
    text = "\n".join(lines)
    assert text.startswith("## Navigation")
    for name in (section.LAWNMOWER_FIGURE, section.CURRENT_FIGURE, "with compass",
                 "without compass", "heading RMS deg", "drift % of distance"):
        assert name in text, name
    assert text.count("**met**") + text.count("**not met**") == 3


@pytest.mark.slow
def test_the_current_estimate_meets_its_target_in_the_whole_turning_current() -> None:
    """The issue's target on the study's full run: 0.5 m/s turning 90 deg over 10 minutes,
    the estimate's error below 0.05 m/s RMS after its first minute (1 to 4 minutes of wall,
    by load)."""
    full = ns.run_study(lawnmower_duration=1.0, current_duration=ns.CURRENT_DURATION)
    row = full.current_rows[0]
    assert row["duration_s"] == pytest.approx(ns.CURRENT_DURATION)
    assert row["current_rms_mps"] < ns.CURRENT_TARGET_MPS, row


@pytest.mark.slow
def test_an_hour_without_fixes_meets_the_heading_and_drift_targets() -> None:
    """The study's hour (truth at the IMU's 100 Hz, one replay with the compass)."""
    truth, _, rows, _ = ns.run_lawnmower(variants={"with compass": True}, nees=False)
    row = rows[0]
    assert truth.t[-1] == pytest.approx(ns.LAWNMOWER_DURATION)
    assert row["distance_m"] > 0.9 * ns.PLAN.speed * ns.LAWNMOWER_DURATION  # about 2.7 km
    assert row["heading_rms_deg"] < ns.HEADING_TARGET_DEG, row
    assert row["drift_pct_distance"] < ns.DRIFT_TARGET_PCT, row
    assert row["nees_mean"] is None  # left out of the replay



def test_the_section_gives_the_monte_carlo_nees_of_a_few_short_runs(study, tmp_path) -> None:
    mc = section.monte_carlo("auvdh", 3, 5.0, section.NEES_IMU_RATE)
    summary = mc.summary()
    nees = {"seeds": 3, "duration_s": 5.0, "dof": mc.dof, **summary}
    text = "\n".join(section.document_lines({
        "navigation_lawnmower_rows": study.lawnmower_rows,
        "navigation_current_rows": study.current_rows, "navigation_nees": nees}))
    assert mc.dof == 11 and mc.nees_runs.shape[0] == 3
    assert f"mean {summary['mean']:.2f}" in text
    assert f"[{summary['lower']:.2f}, {summary['upper']:.2f}]" in text
    assert text.count("**met**") + text.count("**not met**") == 4

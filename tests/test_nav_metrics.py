"""Navigation metrics: the heading and current figures against hand-computed values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_control.nav_metrics import (
    METRIC_KEYS,
    attitude_error_deg,
    attitude_errors_deg,
    current_errors,
    heading_errors_deg,
    headings,
    navigation_metrics,
)
from auv_dynamics import quaternion as quat
from auv_dynamics.model import QUATERNION, make_state


def test_headings_are_the_yaw_and_their_errors_wrap():
    q = [quat.from_euler(0.1, -0.2, yaw) for yaw in (0.0, 1.0, -3.0)]
    np.testing.assert_allclose(headings(q), [0.0, 1.0, -3.0], atol=1e-12)
    # 179 deg estimated, -179 deg true: 2 deg apart across the wrap, not 358
    true = [quat.from_euler(0, 0, math.radians(-179.0))]
    est = [quat.from_euler(0, 0, math.radians(179.0))]
    assert heading_errors_deg(true, est)[0] == pytest.approx(-2.0)


def test_monte_carlo_nees_interval_and_fractions():
    from scipy.stats import chi2

    from auv_control.nav_metrics import monte_carlo_nees

    runs, dof = 20, 11
    lo, hi = chi2.ppf([0.025, 0.975], runs * dof) / runs  # a second computation
    at_dof = monte_carlo_nees(np.full((runs, 4), float(dof)), dof)
    assert at_dof["lower"] == pytest.approx(lo) and at_dof["upper"] == pytest.approx(hi)
    assert at_dof["mean"] == pytest.approx(dof) and at_dof["inside"] == 1.0
    mixed = np.full((runs, 4), float(dof))
    mixed[:, 0], mixed[:, 1] = 0.5 * lo, 2.0 * hi  # one epoch below, one above
    m = monte_carlo_nees(mixed, dof)
    assert (m["inside"], m["above"], m["below"]) == (0.5, 0.25, 0.25)
    # exact chi-square draws (a consistent filter): inside at about 95 % of the epochs
    draws = np.random.default_rng(0).chisquare(dof, (runs, 4000))
    assert monte_carlo_nees(draws, dof)["inside"] == pytest.approx(0.95, abs=0.015)
    with pytest.raises(ValueError):
        monte_carlo_nees(np.ones(5), dof)


def test_heading_and_current_rms_over_the_window():
    t = np.arange(4.0)
    xt = np.array([make_state(position=(k, 0.0, 5.0)) for k in range(4)])
    xe = xt.copy()
    for k, error_deg in enumerate((0.0, 1.0, -2.0, 3.0)):
        xe[k, QUATERNION] = quat.from_euler(0.0, 0.0, math.radians(error_deg))
    current = np.tile([0.5, 0.0, 0.0], (4, 1))
    estimate = current + [[0.0, 0.0, 0.0], [0.03, 0.04, 0.0], [0.0, -0.05, 0.3], [0, 0, 0]]
    m = navigation_metrics(t, xt, xe, metrics_from=1.0, current_true=current,
                           current_est=estimate)
    assert set(m) == set(METRIC_KEYS)
    assert m["nav_heading_rms_deg"] == pytest.approx(math.sqrt((1 + 4 + 9) / 3))
    # the vertical part of an estimate is not scored (the filter's current is horizontal)
    assert m["current_estimate_rms_mps"] == pytest.approx(math.sqrt(2 * 0.05 ** 2 / 3))
    np.testing.assert_allclose(current_errors(current, estimate), [0.0, 0.05, 0.05, 0.0])


def test_no_current_estimate_is_none_and_a_partial_one_is_refused():
    t = np.arange(3.0)
    xt = np.array([make_state() for _ in range(3)])
    assert navigation_metrics(t, xt, xt)["current_estimate_rms_mps"] is None
    nan = np.full((3, 3), np.nan)
    assert navigation_metrics(t, xt, xt, current_true=np.zeros((3, 3)),
                              current_est=nan)["current_estimate_rms_mps"] is None
    nan[2] = 0.0
    with pytest.raises(ValueError, match="NaN at some samples"):
        navigation_metrics(t, xt, xt, current_true=np.zeros((3, 3)), current_est=nan)
    with pytest.raises(ValueError, match="current_true and current_est"):
        navigation_metrics(t, xt, xt, current_true=np.zeros((2, 3)), current_est=np.zeros((2, 3)))


def test_the_array_attitude_errors_are_the_per_sample_floats():
    """``attitude_errors_deg`` against the per-sample function it replaces in the metrics,
    bit for bit: random pairs at every scale of error, equal, opposite and unnormalised
    attitudes; a pair the serial function refuses raises the same error."""
    rng = np.random.default_rng(3)
    q = rng.standard_normal((4000, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    other = q + rng.standard_normal((4000, 4)) * np.exp(rng.uniform(-35.0, 0.5, (4000, 1)))
    other[:50] = q[:50]
    other[50:100] = -q[50:100]
    other[100:150] *= 1.7
    serial = np.array([attitude_error_deg(a, b) for a, b in zip(q, other, strict=True)])
    assert np.array_equal(attitude_errors_deg(q, other), serial)
    other[7] = np.nan
    with pytest.raises(quat.QuaternionError):
        attitude_errors_deg(q, other)

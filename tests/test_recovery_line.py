"""Straight-path fit: exact lines, the textbook variance of a slope, weights, degenerate input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_control.recovery.line import LineFit

YAW = math.radians(20.0)
U = np.array([math.cos(YAW), math.sin(YAW)])
N = np.array([-U[1], U[0]])
P0 = np.array([-60.0, 3.0])


def _points(count: int, spacing: float = 0.8) -> np.ndarray:
    return P0 + np.outer(spacing * np.arange(count), U)


def _fit(points: np.ndarray, sigmas: np.ndarray) -> LineFit:
    fit = LineFit()
    for p, s in zip(points, sigmas, strict=True):
        fit.add([p[0], p[1], 5.0], s**2 * np.eye(3))
    return fit


def test_points_on_a_line_give_that_line() -> None:
    line = _fit(_points(20), np.full(20, 0.3)).solve()
    assert line is not None and line.count == 20
    np.testing.assert_allclose(line.direction, U, atol=1e-12)
    assert float((line.point - P0) @ N) == pytest.approx(0.0, abs=1e-9)
    # the foot of a point off the line is on the line, and the offset is perpendicular
    q = P0 + 30.0 * U + 4.0 * N
    foot = line.foot(q)
    assert float((foot - P0) @ N) == pytest.approx(0.0, abs=1e-9)
    assert float((q - foot) @ U) == pytest.approx(0.0, abs=1e-9)


def test_slope_variance_is_the_textbook_one_and_the_spread_matches_it() -> None:
    count, sigma = 40, 0.4
    along = 0.8 * np.arange(count)
    expected_slope_var = sigma**2 / float(((along - along.mean()) ** 2).sum())
    rng = np.random.default_rng(7)
    far = P0 + 100.0 * U  # 70 m beyond the last fix, where the hoop would be
    errors, stds, slope_stds = [], [], []
    for _ in range(300):
        noisy = _points(count) + np.outer(rng.normal(0.0, sigma, count), N)
        line = _fit(noisy, np.full(count, sigma)).solve()
        assert line is not None
        errors.append(float((line.foot(far) - far) @ N))
        stds.append(line.cross_std_at(far))
        slope_stds.append(line.heading_std)
    # the reported slope sigma is the textbook one (scaled up only by a chi-square > 1)
    assert np.median(slope_stds) == pytest.approx(math.sqrt(expected_slope_var), rel=0.15)
    # and the cross errors at the far point are spread as the reported sigma says
    z = np.array(errors) / np.array(stds)
    assert 0.9 < float(np.mean(np.abs(z) < 2.0)) <= 1.0
    assert abs(float(np.mean(z))) < 0.2


def test_a_fix_with_a_large_covariance_barely_counts() -> None:
    points = _points(10)
    points[4] = points[4] + 5.0 * N  # an outlier ...
    sigmas = np.full(10, 0.2)
    sigmas[4] = 100.0  # ... that says it is unsure
    line = _fit(points, sigmas).solve()
    assert line is not None
    assert abs(float((line.point - P0) @ N)) < 0.01
    plain = _fit(points, np.full(10, 0.2)).solve()
    assert plain is not None and abs(float((plain.point - P0) @ N)) > 0.2


def test_too_few_or_coincident_fixes_give_no_line_and_reset_forgets() -> None:
    assert _fit(_points(2), np.full(2, 0.3)).solve() is None
    same = np.repeat(P0[None, :], 5, axis=0)
    assert _fit(same, np.full(5, 0.3)).solve() is None
    fit = _fit(_points(10), np.full(10, 0.3))
    fit.reset()
    assert len(fit) == 0 and fit.solve() is None

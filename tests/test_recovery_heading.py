"""Heading choice near capacity: the polar read both ways round, the bias within its bound
and only for a strong current, the wait only where facing cannot hold."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_control.recovery.heading import heading_bias, holding, waiting_turn

#: a made-up polar: 1.0 m/s head-on (flowing towards 180), 0.6 broadside, 1.4 from 45 off
POLAR = ((0.0, 1.0), (45.0, 1.0), (90.0, 0.6), (135.0, 1.4), (180.0, 1.0))
FACING = math.pi  # facing south


def _current(speed: float, towards_deg: float) -> np.ndarray:
    a = math.radians(towards_deg)
    return speed * np.array([math.cos(a), math.sin(a), 0.0])


def test_holding_reads_the_polar_symmetrically_and_interpolates() -> None:
    # flowing north onto a south-facing bow: head-on, 180 deg from the bow
    assert holding(POLAR, _current(1.0, 0.0), FACING) == pytest.approx(1.0)
    # flowing east: 90 deg off the bow on either side gives the same
    assert holding(POLAR, _current(1.0, 90.0), FACING) == pytest.approx(0.6)
    assert holding(POLAR, _current(1.0, -90.0), FACING) == pytest.approx(0.6)
    # halfway between two rows: the mean of the two
    assert holding(POLAR, _current(1.0, 67.5), FACING) == pytest.approx(0.5 * (0.6 + 1.4))
    assert math.isnan(holding((), _current(1.0, 0.0), FACING))
    assert math.isnan(holding(POLAR, None, FACING))


def test_bias_stays_within_its_bound_and_needs_a_strong_current() -> None:
    bound = math.radians(7.5)
    strong = _current(1.0, 60.0)  # 120 from the bow: 1.13 there, more towards 135
    bias = heading_bias(POLAR, strong, FACING, bound)
    assert abs(bias) == pytest.approx(bound)
    assert holding(POLAR, strong, FACING + bias) > holding(POLAR, strong, FACING)
    # a weak current takes less than half the thrust: no turn
    assert heading_bias(POLAR, _current(0.5, 60.0), FACING, bound) == 0.0
    # at the best direction already: no turn either (the smallest among equals)
    assert heading_bias(POLAR, _current(1.2, 45.0), FACING, bound) == 0.0


def test_waiting_turn_only_when_facing_cannot_hold() -> None:
    assert waiting_turn(POLAR, _current(0.9, 0.0), FACING) == FACING  # holds 1.0 head-on
    broadside = _current(0.9, 90.0)  # 0.6 facing: it cannot hold
    wait = waiting_turn(POLAR, broadside, FACING)
    turn = math.degrees((wait - FACING + math.pi) % (2 * math.pi) - math.pi)
    assert abs(turn) == pytest.approx(45.0)  # to where the current is 135 deg from the bow
    assert holding(POLAR, broadside, wait) == pytest.approx(1.4)

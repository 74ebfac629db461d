"""The pitch lower bound: the linear pitch model, its bound, the AUVDH's figures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_bringup_scripts import pitch_bound
from auv_bringup_scripts.pitch_bound import PitchModel
from auv_dynamics.vehicle import load_vehicle

DT = 0.01


def test_an_overdamped_pitch_settles_at_moment_over_stiffness_and_the_bound_subtracts_reach():
    # Overdamped (zeta = 5): h >= 0, so ||h||_1 = 1/K and a held moment M0 gives M0/K.
    model = PitchModel(inertia=10.0, damping=2 * 5 * math.sqrt(200.0 * 10.0), stiffness=200.0,
                       max_moment=30.0)
    step = np.full(int(200.0 / DT), 80.0)
    free, bound = model.pitch_bound(step, DT)
    assert free == pytest.approx(80.0 / 200.0, rel=2e-3)
    assert bound == pytest.approx((80.0 - 30.0) / 200.0, rel=5e-3)


def test_a_resonant_moment_is_amplified_by_the_quality_factor():
    inertia, stiffness, zeta = 10.0, 250.0, 0.05
    natural = math.sqrt(stiffness / inertia)
    model = PitchModel(inertia=inertia, damping=2 * zeta * math.sqrt(stiffness * inertia),
                       stiffness=stiffness, max_moment=0.0)
    t = np.arange(0.0, 400.0, DT)
    free, bound = model.pitch_bound(np.sin(natural * t), DT)
    assert free == pytest.approx(1.0 / (stiffness * 2 * zeta), rel=0.02)  # steady amplitude
    assert bound == free  # nothing to oppose it


def test_a_bound_is_never_negative():
    model = PitchModel(inertia=10.0, damping=50.0, stiffness=200.0, max_moment=100.0)
    assert model.pitch_bound(np.full(1000, 5.0), DT)[1] == 0.0


def test_the_auvdh_figures_of_the_vehicle_file_and_paper_001():
    auvdh = load_vehicle("auvdh")
    assert pitch_bound.metacentric_height(auvdh) == pytest.approx(0.15)
    assert pitch_bound.max_pitch_moment(auvdh) == pytest.approx(37.5, abs=0.1)  # eq. 6 sum
    model = pitch_bound.pitch_model(auvdh, 0.15, largest_rate=0.0)
    assert model.stiffness == pytest.approx(auvdh.weight * 0.15)


def test_the_study_runs_and_a_larger_bg_pitches_less():
    rows = pitch_bound.study(sea_state=4, depth=5.0, bgs=[0.15, 0.45], rate=20.0, hold_s=8.0)
    assert [r["bg_m"] for r in rows] == [0.15, 0.45]
    assert rows[1]["uncontrolled_pitch_deg"] < rows[0]["uncontrolled_pitch_deg"]
    assert rows[0]["wave_moment_max_nm"] > 0.0
    assert all(r["pitch_bound_deg"] <= r["uncontrolled_pitch_deg"] for r in rows)


def test_the_active_variant_controls_roll_and_pitch_and_ranks_them_with_heading():
    auvdh = load_vehicle("auvdh")
    active = pitch_bound.active_attitude(auvdh)
    assert active.passive_axes == () and auvdh.passive_axes == (3, 4)
    priority = active.allocation["axis_priority"]
    assert priority[3] == priority[4] == priority[5] == auvdh.allocation["axis_priority"][5]
    assert priority[:3] == auvdh.allocation["axis_priority"][:3]

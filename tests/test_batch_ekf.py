"""Vectorised navigation (``batch.ekf``, ``batch.ekf_aids``, ``batch.sensors``): the serial
pipeline's floats, bit for bit, with the shipped sensor files' aids.

The reference is the serial offline runner (``closed_loop.run``, one
``NavigationPipeline`` per run): estimates, NEES and the current estimates of every
run are compared for equality. Each test first checks that the batch really took the
vectorised navigation (a silent fall back to the serial pipelines would pass any
equality test).
"""

from __future__ import annotations

import dataclasses
from dataclasses import replace

import numpy as np
import pytest

from auv_control.batch import run_batch
from auv_control.batch.ekf import vector_support
from auv_control.batch.environment import BatchEnvironment
from auv_control.batch.navigation import VectorNavigation, make_navigation
from auv_control.closed_loop import SimConfig, run
from auv_control.ekf import EkfParams
from auv_control.sim_world import navigation_of
from auv_dynamics.model import make_state
from auv_dynamics.vehicle import load_vehicle

TIMING = ("wall_time_s", "real_time_factor")


def assert_same_navigation(serial, batch) -> None:
    """Every array, the current estimates and the metrics of two runs are equal."""
    for name in ("t", "x", "x_est", "tau", "tau_achieved", "thrusts", "current_est"):
        a, b = getattr(serial, name), getattr(batch, name)
        assert a is not None and b is not None, name
        assert a.shape == b.shape, name
        assert np.array_equal(a, b, equal_nan=True), name
    assert ({k: v for k, v in batch.metrics.items() if k not in TIMING}
            == {k: v for k, v in serial.metrics.items() if k not in TIMING})


def configs_of(base: SimConfig) -> list[SimConfig]:
    """Still water, two currents (one across), a mismatch, other seeds."""
    return [base, replace(base, current_ned=(0.2, 0.6, 0.0), seed=1),
            replace(base, current_ned=(-0.4, 0.0, 0.0), model_mismatch={"D": 0.8}, seed=5)]


def assert_vectorised(configs: list[SimConfig], vehicle) -> None:
    """The batch of ``configs`` takes the vectorised navigation."""
    assert vector_support(vehicle) is None
    x0 = np.array([make_state() for _ in configs]).T
    environment = BatchEnvironment(configs, vehicle, x0)
    assert isinstance(make_navigation(configs, vehicle, environment), VectorNavigation)


@pytest.mark.parametrize(("vehicle", "controller", "scenario"),
                         [("auvdh", "smc", "step_y"), ("vectored8", "nftsmc", "sphere")])
def test_the_shipped_sensor_files_run_vectorised_and_equal_the_serial_runs(
        vehicle, controller, scenario) -> None:
    loaded = load_vehicle(vehicle)
    layout = EkfParams.from_vehicle(loaded).layout
    assert layout.current and layout.magnetometer_bias  # the aids these files use
    configs = configs_of(SimConfig(vehicle, controller, scenario, 2.0, nav="ekf"))
    assert_vectorised(configs, loaded)
    serial = [run(c) for c in configs]
    for s, b in zip(serial, run_batch(configs), strict=True):
        assert_same_navigation(s, b)
    # the water track moved the current estimate away from its prior draw
    moved = serial[1].current_est[-1, :2] - serial[1].current_est[0, :2]
    assert np.all(np.isfinite(moved)) and np.any(moved != 0.0)


def test_the_pipeline_fused_every_aid_the_batch_follows() -> None:
    """The serial filter of such a run fused headings and water tracks (what the batch
    has to follow) and fused no altimeter (which the batch does not sample)."""
    config = SimConfig("auvdh", "smc", "step_y", 1.0, nav="ekf", current_ned=(0.0, 0.5, 0.0))
    nav = navigation_of(config, load_vehicle("auvdh"))
    result = run(config)
    x = result.x
    for k, t in enumerate(result.t):
        nav.update(float(t), x[k], np.zeros(6), current_ned=(0.0, 0.5, 0.0))
    counts = nav.ekf.counters()
    assert counts["heading"] > 0 and counts["water_track"] > 0 and counts["dvl"] > 0
    assert counts["altitude"] == 0


def test_magnetic_interference_and_disturbances_are_followed() -> None:
    """A strong thrust interference makes the compass refuse readings as disturbed in some
    runs and not others; a soft-iron residual draws per run: still the serial runs."""
    auvdh = load_vehicle("auvdh")
    sensors = {**auvdh.sensors,
               "magnetometer": {**auvdh.sensors["magnetometer"],
                                "thrust_interference_t_per_n": [1.2e-7, -0.6e-7, 1.0e-7],
                                "soft_iron_residual_std": 0.01}}
    vehicle = dataclasses.replace(auvdh, sensors=sensors)
    base = SimConfig(vehicle, "smc", "step_y", 2.0, nav="ekf")
    configs = configs_of(base)
    assert_vectorised(configs, vehicle)
    serial = [run(c) for c in configs]
    for s, b in zip(serial, run_batch(configs), strict=True):
        assert_same_navigation(s, b)
    nav = navigation_of(configs[0], vehicle)
    for k, t in enumerate(serial[0].t):
        nav.update(float(t), serial[0].x[k], np.zeros(6), thrusts=serial[0].thrusts[k])
    counts = nav.ekf.counters()
    assert 0 < counts["heading_disturbed"] and counts["heading"] > 0


def test_a_filter_the_batch_does_not_know_runs_the_serial_pipelines(monkeypatch) -> None:
    """An EKF parameter the vectorised filter was not written for sends the batch to the
    per-run pipelines (exact, slow) and vector_support says why."""
    import auv_control.batch.ekf as batch_ekf

    known = dict(batch_ekf._KNOWN)
    known[EkfParams] = known[EkfParams] - {"seabed"}
    monkeypatch.setattr(batch_ekf, "_KNOWN", known)
    assert "EkfParams" in vector_support(load_vehicle("auvdh"))
    configs = configs_of(SimConfig("auvdh", "pid", "step_y", 0.5, nav="ekf"))
    for s, b in zip((run(c) for c in configs), run_batch(configs), strict=True):
        assert_same_navigation(s, b)

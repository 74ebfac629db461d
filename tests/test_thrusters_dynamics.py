"""Thruster dynamics: first-order lag, asymmetric saturation, dead band, thrust maps."""

import copy

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from auv_dynamics import load_vehicle
from auv_dynamics.vehicle import VEHICLES_DIR, parse_vehicle
from auv_thrusters import ThrusterDynamics, ThrusterDynamicsError, ThrusterMapError


def vehicle_with(name, **thruster_fields):
    """A shipped vehicle with fields of every thruster replaced."""
    data = yaml.safe_load((VEHICLES_DIR / f"{name}.yaml").read_text())
    data = copy.deepcopy(data)
    for thruster in data["thrusters"]:
        thruster.update(thruster_fields)
        for key, value in list(thruster.items()):
            if value is None:
                del thruster[key]
    return parse_vehicle(data, f"<{name} variant>")


@pytest.mark.parametrize("name", ["auvdh", "vectored8"])
def test_step_response_is_the_analytic_first_order_curve(name):
    vehicle = load_vehicle(name)
    dyn = ThrusterDynamics(vehicle)
    tau = np.array([t.time_constant for t in vehicle.thrusters])
    command = np.linspace(-30.0, 35.0, len(tau))
    dt = 0.01
    thrust = np.zeros(len(tau))
    for k in range(1, 101):
        thrust = dyn.step(thrust, command, dt)
        assert_allclose(thrust, command * (1.0 - np.exp(-k * dt / tau)), atol=1e-10)


def test_lag_matches_numerical_integration_from_a_nonzero_start():
    vehicle = load_vehicle("auvdh")
    dyn = ThrusterDynamics(vehicle)
    start = np.array([50.0, -20.0, 0.0, 10.0, 90.0, -70.0])
    command = np.array([-40.0, 60.0, 25.0, 10.0, -10.0, 0.0])
    tau = 0.15
    solution = solve_ivp(lambda t, f: (command - f) / tau, (0.0, 0.4), start, rtol=1e-11,
                         atol=1e-11)
    assert_allclose(dyn.step(start, command, 0.4), solution.y[:, -1], atol=1e-7)


def test_splitting_a_step_does_not_change_the_result():
    dyn = ThrusterDynamics(load_vehicle("vectored8"))
    start = np.linspace(-10, 10, 8)
    command = np.linspace(20, -20, 8)
    once = dyn.step(start, command, 0.3)
    halves = dyn.step(dyn.step(start, command, 0.15), command, 0.15)
    assert_allclose(once, halves, atol=1e-12)


def test_asymmetric_saturation():
    dyn = ThrusterDynamics(load_vehicle("vectored8"))
    thrust = np.zeros(8)
    command = np.array([500.0, -500.0] * 4)
    for _ in range(300):
        thrust = dyn.step(thrust, command, 0.01)
        assert np.all(thrust <= 51.5) and np.all(thrust >= -40.2)
    assert_allclose(thrust, [51.5, -40.2] * 4, atol=1e-6)
    assert_allclose(dyn.saturate([60, -60, 0, 0, 0, 0, 0, 0]), [51.5, -40.2, 0, 0, 0, 0, 0, 0])


def test_dead_band_on_and_off():
    vehicle = vehicle_with("vectored8", dead_band=0.2, time_constant=0.1)
    command = np.full(8, 0.15)
    assert_allclose(ThrusterDynamics(vehicle).steady_state(command), 0.0)
    assert_allclose(ThrusterDynamics(vehicle, dead_band=False).steady_state(command), 0.15)
    assert_allclose(ThrusterDynamics(vehicle).steady_state(np.full(8, 0.25)), 0.25)
    thrust = ThrusterDynamics(vehicle).step(np.full(8, 5.0), command, 1.0)
    assert_allclose(thrust, 5.0 * np.exp(-1.0 / 0.1), atol=1e-12)  # decays towards zero


def test_zero_time_constant_responds_at_once():
    dyn = ThrusterDynamics(vehicle_with("vectored8", time_constant=0.0))
    assert_allclose(dyn.step(np.zeros(8), np.full(8, 12.0), 0.01), 12.0)
    assert_allclose(dyn.step(np.zeros(8), np.full(8, 12.0), 0.0), 12.0)


def test_zero_dt_keeps_the_thrust():
    dyn = ThrusterDynamics(load_vehicle("auvdh"))
    start = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    assert_allclose(dyn.step(start, np.zeros(6), 0.0), start)


def test_square_law_map_and_inverse():
    dyn = ThrusterDynamics(load_vehicle("vectored8"))  # k = 51.5 N
    command = np.array([0.5, -0.5, 1.0, -1.0, 0.0, 0.2, -0.8, 0.9])
    expected = np.clip(51.5 * command * np.abs(command), -40.2, 51.5)
    assert_allclose(dyn.command_to_thrust(command), expected)
    inside = np.array([0.5, -0.5, 1.0, -0.8, 0.0, 0.2, -0.3, 0.9])
    assert_allclose(dyn.thrust_to_command(dyn.command_to_thrust(inside)), inside, atol=1e-12)
    # a thrust beyond the reverse limit maps to the command of the limit
    assert dyn.thrust_to_command(np.full(8, -100.0))[0] == pytest.approx(-np.sqrt(40.2 / 51.5))


def test_lookup_table_map_and_inverse():
    dyn = ThrusterDynamics(load_vehicle("auvdh"))  # table: 4 n^2 forward, 3.2 n^2 reverse
    command = np.array([2.5, -2.5, 5.0, -5.0, 0.0, 3.0])
    assert_allclose(dyn.command_to_thrust(command), [26.0, -20.8, 100.0, -80.0, 0.0, 36.0])
    assert_allclose(dyn.thrust_to_command([50.0, -40.0, 0.0, 4.0, 100.0, -80.0]),
                    [3.5, -3.5, 0.0, 1.0, 5.0, -5.0])  # -40 N: halfway -28.8..-51.2
    inside = np.array([1.2, -0.7, 4.4, -4.9, 0.05, 2.0])
    assert_allclose(dyn.thrust_to_command(dyn.command_to_thrust(inside)), inside, atol=1e-12)


def test_table_wins_over_square_law_and_missing_map_is_named():
    both = vehicle_with("auvdh", thrust_coefficient=1.0)
    assert ThrusterDynamics(both).command_to_thrust(np.full(6, 2.0))[0] == pytest.approx(16.0)
    neither = vehicle_with("auvdh", lookup_table=None)
    dyn = ThrusterDynamics(neither)
    assert_allclose(dyn.step(np.zeros(6), np.full(6, 10.0), 10.0), 10.0)  # lag still works
    with pytest.raises(ThrusterMapError, match="'t1'"):
        dyn.command_to_thrust(np.zeros(6))


def test_non_invertible_table_is_refused():
    table = [[-1, 0], [0, 1], [1, 0.5]]
    with pytest.raises(ThrusterMapError, match="'t1'.*strictly increasing"):
        ThrusterDynamics(vehicle_with("auvdh", lookup_table=table))


def test_bad_inputs_are_refused_and_inputs_not_mutated():
    dyn = ThrusterDynamics(load_vehicle("auvdh"))
    with pytest.raises(ThrusterDynamicsError, match="thrust_command needs 6"):
        dyn.step(np.zeros(6), np.zeros(5), 0.01)
    with pytest.raises(ThrusterDynamicsError, match="thrust_actual contains NaN"):
        dyn.step(np.full(6, np.nan), np.zeros(6), 0.01)
    with pytest.raises(ThrusterDynamicsError, match="dt"):
        dyn.step(np.zeros(6), np.zeros(6), -0.1)
    actual = np.full(6, 3.0)
    command = np.full(6, 7.0)
    out = dyn.step(actual, command, 0.05)
    assert_allclose(actual, 3.0) and assert_allclose(command, 7.0)
    assert out is not actual

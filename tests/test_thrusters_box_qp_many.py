"""Many allocations at once: each row the serial ``Allocator.solve``'s thrusts, bit for bit."""

import dataclasses

import numpy as np
import pytest

from auv_dynamics import load_vehicle
from auv_thrusters import (
    AllocationError,
    Allocator,
    axis_capacity,
    configuration_matrix,
    thrust_bounds,
)
from auv_thrusters.box_qp import FreeSetSolver, box_qp
from auv_thrusters.box_qp_many import box_qp_many


def requests(vehicle, count, seed):
    """Directions from well inside to far outside the capacity, some with no roll or pitch."""
    rng = np.random.default_rng(seed)
    cap = np.max(np.abs(axis_capacity(configuration_matrix(vehicle),
                                      *thrust_bounds(vehicle))), axis=1)
    d = rng.normal(size=(count, 6))
    d /= np.linalg.norm(d, axis=1)[:, None]
    tau = d * cap * rng.uniform(0.05, 3.0, size=(count, 1))
    tau[::5, 3:5] = 0.0
    return tau


@pytest.mark.parametrize("name", ["auvdh", "vectored8"])
@pytest.mark.parametrize("failed", [(), ("t2",)])
@pytest.mark.parametrize("file_priority", [True, False])
def test_every_row_is_the_serial_solve(name, failed, file_priority):
    vehicle = load_vehicle(name)
    if not file_priority:
        vehicle = dataclasses.replace(vehicle, allocation={})
    allocator = Allocator(vehicle, failed=failed)
    tau = requests(vehicle, 400, seed=5)
    serial = [allocator.solve(row) for row in tau]
    saturated = sum(s.saturated for s in serial)
    assert saturated > 100
    assert saturated < 400 or (failed and name == "auvdh")  # 5 thrusters left: all saturate
    many = allocator.solve_many(tau)
    assert np.array_equal(many, np.array([s.thrusts for s in serial]))
    if failed:
        assert not many[:, vehicle.thruster_names.index(failed[0])].any()


def test_one_qp_per_row_is_the_serial_box_qp():
    """Random strictly convex QPs with an equality: iterate for iterate the serial method."""
    rng = np.random.default_rng(11)
    n, count = 8, 300
    m = rng.normal(size=(n, n))
    solver = FreeSetSolver(m @ m.T + 0.1 * np.eye(n), rng.normal(size=(2, n)))
    serial_solver = FreeSetSolver(solver.h, solver.a)
    lo, hi = -np.ones(n), np.ones(n) * 1.5
    g = rng.normal(size=(count, n)) * 20.0
    x0 = rng.uniform(-1.0, 1.5, size=(count, n))
    starts = [None if i % 3 == 0 else rng.integers(-1, 2, size=n).tolist()
              for i in range(count)]
    x, status = box_qp_many(solver, g, lo, hi, x0, starts)
    for i in range(count):
        xs, _, ss = box_qp(serial_solver, g[i], lo, hi, x0[i], starts[i], None)
        assert np.array_equal(x[i], xs), i
        assert status[i].tolist() == list(ss), i
    assert (status != 0).sum() > count  # the bounds are active in many of them


@pytest.mark.parametrize(("bad", "what"), [
    (np.zeros((3, 5)), "(R, 6)"), (np.full((2, 6), np.nan), "rows [0, 1]"),
])
def test_bad_requests_are_refused(bad, what):
    with pytest.raises(AllocationError, match=what.replace("(", r"\(").replace(")", r"\)")
                       .replace("[", r"\[").replace("]", r"\]")):
        Allocator(load_vehicle("auvdh")).solve_many(bad)


def test_a_rate_limited_allocator_refuses_independent_requests():
    with pytest.raises(AllocationError, match="rate limit"):
        Allocator(load_vehicle("auvdh"), rate_limit=50.0).solve_many(np.zeros((2, 6)))

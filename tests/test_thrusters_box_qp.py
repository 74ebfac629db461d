"""The allocator's bounded QP solver against independent solvers (BVLS, SLSQP)."""

import numpy as np
from numpy.testing import assert_allclose
from scipy.optimize import lsq_linear, minimize

from auv_thrusters.box_qp import FreeSetSolver, box_qp, solve_box_qp


def test_box_qp_matches_bounded_least_squares():
    rng = np.random.default_rng(2)
    for _ in range(50):
        a = rng.normal(size=(9, 6))
        y = rng.normal(size=9) * 5
        lo = -rng.uniform(0.1, 1.0, 6)
        hi = rng.uniform(0.1, 1.0, 6)
        reference = lsq_linear(a, y, bounds=(lo, hi), method="bvls", tol=1e-14).x
        x, _ = solve_box_qp(a.T @ a, a.T @ y, lo, hi, np.zeros(6))
        assert_allclose(x, reference, atol=1e-7)


def slsqp_with_equality(a, y, eq, x0, lo, hi):
    """Independent reference: min |a z - y|^2 on the box with eq z = eq x0 (SLSQP)."""
    return minimize(lambda z: np.sum((a @ z - y) ** 2), x0, jac=lambda z: 2 * a.T @ (a @ z - y),
                    bounds=list(zip(lo, hi, strict=True)), method="SLSQP",
                    constraints=[{"type": "eq", "fun": lambda z: eq @ z - eq @ x0}],
                    options={"ftol": 1e-14, "maxiter": 500}).x


def test_box_qp_keeps_equality_and_is_optimal():
    rng = np.random.default_rng(4)
    for _ in range(30):
        a = rng.normal(size=(8, 7))
        y = rng.normal(size=8) * 5
        eq = rng.normal(size=(2, 7))
        lo, hi = -np.ones(7), np.ones(7)
        x0 = rng.uniform(-0.5, 0.5, 7)
        x, _ = solve_box_qp(a.T @ a, a.T @ y, lo, hi, x0, equality=eq)
        assert_allclose(eq @ x, eq @ x0, atol=1e-9)
        assert np.all(x >= lo - 1e-12) and np.all(x <= hi + 1e-12)
        ref = slsqp_with_equality(a, y, eq, x0, lo, hi)
        assert np.sum((a @ x - y) ** 2) <= np.sum((a @ ref - y) ** 2) + 1e-7


def test_remembered_ranks_change_no_bit_of_a_solution():
    """A solver that remembers the rank of each free set's equality rows gives the floats,
    iterations and working sets of one that checks the rank every time (the solver of
    old), on random QPs solved again and again from warm starts."""
    rng = np.random.default_rng(11)
    for _ in range(40):
        n, k = int(rng.integers(4, 9)), int(rng.integers(1, 4))
        m = rng.standard_normal((n + 2, n))
        hessian = m.T @ m + 1e-3 * np.eye(n)
        basis = np.linalg.qr(rng.standard_normal((n, k)))[0].T
        remembered, checked = FreeSetSolver(hessian, basis), FreeSetSolver(hessian, basis)
        checked.rank_cache = None
        lo, hi = -rng.uniform(0.1, 2.0, n), rng.uniform(0.1, 2.0, n)
        status = None
        x0 = np.zeros(n)
        for _ in range(25):
            g = rng.standard_normal(n) * rng.uniform(0.1, 20.0)
            a = box_qp(remembered, g, lo, hi, x0, status, None)
            b = box_qp(checked, g, lo, hi, x0, status, None)
            assert np.array_equal(a[0], b[0]) and a[1:] == b[1:]
            x0, status = a[0], a[2]
        assert remembered.rank_cache

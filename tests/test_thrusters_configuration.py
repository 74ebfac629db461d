"""Configuration matrix from geometry: paper 001 eq. 6, vectored8 rank, capacities."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from auv_dynamics import load_vehicle
from auv_thrusters import (
    UnknownThrusterError,
    axis_capacity,
    condition_number,
    configuration_matrix,
    thrust_bounds,
    thruster_indices,
)

ALPHA = BETA = math.radians(45.0)


def printed_eq6() -> np.ndarray:
    """Paper 001 eq. 6 as printed (rows X Y Z K M N, columns T1..T6)."""
    ca, sa, cb, sb = math.cos(ALPHA), math.sin(ALPHA), math.cos(BETA), math.sin(BETA)
    return np.array([
        [0.0, 0.0, ca, ca, 0.0, 0.0],
        [-cb, cb, sa, -sa, 0.0, 0.0],
        [cb, cb, 0.0, 0.0, 1.0, 1.0],
        [0.155 * cb, -0.155 * cb, 0.0, 0.0, -0.275, 0.275],
        [0.3945 * cb, 0.3945 * cb, 0.4305 * cb, 0.4305 * cb, -0.0355, -0.0355],
        [-0.3945 * sb, 0.3945 * sb, -0.6605 * sb, 0.6605 * sb, 0.0, 0.0],
    ])


@pytest.fixture(scope="module")
def auvdh():
    return load_vehicle("auvdh")


@pytest.fixture(scope="module")
def vectored8():
    return load_vehicle("vectored8")


def test_eq6_force_rows_every_entry(auvdh):
    b = configuration_matrix(auvdh)
    assert b.shape == (6, 6)
    assert_allclose(b[:3], printed_eq6()[:3], atol=1e-3)


def test_eq6_columns_5_and_6_entirely(auvdh):
    assert_allclose(configuration_matrix(auvdh)[:, 4:], printed_eq6()[:, 4:], atol=1e-3)


def test_eq6_columns_1_to_4_moments_are_the_realisable_projection(auvdh):
    b = configuration_matrix(auvdh)
    printed = printed_eq6()
    for i in range(4):
        d = printed[:3, i]
        m = printed[3:, i]
        assert_allclose(b[3:, i], m - (m @ d) * d, atol=1e-3, err_msg=f"column {i + 1}")


def test_eq6_as_printed_is_not_realisable_by_point_thrusters():
    printed = printed_eq6()
    m_dot_d = [float(printed[3:, i] @ printed[:3, i]) for i in range(6)]
    assert_allclose(m_dot_d[:4], [-0.3945, 0.3945, 0.2152, -0.2152], atol=1e-4)
    assert_allclose(m_dot_d[4:], [0.0, 0.0], atol=1e-12)
    # For every position r, r x d is orthogonal to d, so the best any position can do
    # leaves a moment error of exactly |m . d| in columns 1-4.
    for i in range(4):
        d = printed[:3, i]
        m = printed[3:, i]
        cross_with_d = np.array([np.cross(e, d) for e in np.eye(3)]).T  # r -> r x d
        r, *_ = np.linalg.lstsq(cross_with_d, m, rcond=None)
        residual = np.linalg.norm(cross_with_d @ r - m)
        assert residual == pytest.approx(abs(m_dot_d[i]), abs=1e-9)
        assert residual > 0.2


@pytest.mark.parametrize("name", ["auvdh", "vectored8"])
def test_columns_are_unit_force_and_orthogonal_moment(name):
    vehicle = load_vehicle(name)
    b = configuration_matrix(vehicle)
    assert b.shape == (6, len(vehicle.thrusters))
    assert_allclose(np.linalg.norm(b[:3], axis=0), 1.0, atol=1e-9)
    assert_allclose(np.sum(b[:3] * b[3:], axis=0), 0.0, atol=1e-12)


@pytest.mark.parametrize("name", ["auvdh", "vectored8"])
def test_matrix_sums_forces_and_moments_of_each_thruster(name):
    vehicle = load_vehicle(name)
    u = np.random.default_rng(3).uniform(-40, 50, len(vehicle.thrusters))
    force = sum(ui * t.direction for ui, t in zip(u, vehicle.thrusters, strict=True))
    moment = sum(np.cross(t.position, ui * t.direction)
                 for ui, t in zip(u, vehicle.thrusters, strict=True))
    assert_allclose(configuration_matrix(vehicle) @ u, np.concatenate([force, moment]),
                    atol=1e-12)


def test_vectored8_rank_6_and_eq7_pattern(vectored8):
    b = configuration_matrix(vectored8)
    assert np.linalg.matrix_rank(b) == 6
    # paper 000 eq. 7: every thruster contributes 1/2 in X, 1/sqrt(2) in Y, 1/2 in Z
    assert_allclose(np.abs(b[:3]), np.array([[0.5] * 8, [1 / math.sqrt(2)] * 8, [0.5] * 8]),
                    atol=1e-6)


@pytest.mark.parametrize("name", ["auvdh", "vectored8"])
def test_condition_number_is_singular_value_ratio(name):
    b = configuration_matrix(load_vehicle(name))
    eig = np.linalg.eigvalsh(b @ b.T)
    assert condition_number(b) == pytest.approx(math.sqrt(eig[-1] / eig[0]), rel=1e-9)
    assert 1.0 < condition_number(b) < 100.0


def test_condition_number_of_rank_deficient_matrix_is_inf(auvdh):
    assert condition_number(configuration_matrix(auvdh)[:, :5]) == math.inf


def test_auvdh_heave_and_pitch_capacity_analytic(auvdh):
    # Pure heave: X = 0 forces T3 = -T4 (then M from T3/T4 vanishes), M = 0 then
    # forces T5 + T6 = 0, so only T1 = T2 lift: Z = sqrt(2) T, T in [-80, 100] N.
    # Pure pitch: T3 = T4 = 0, T1 = T2 = -sqrt(2) s, T5 = T6 = s, M = -0.071 s.
    cap = axis_capacity(configuration_matrix(auvdh), *thrust_bounds(auvdh))
    assert_allclose(cap[2], [-80 * math.sqrt(2), 100 * math.sqrt(2)], rtol=1e-6)
    s_lo, s_hi = -100 / math.sqrt(2), 80 / math.sqrt(2)  # T1 = -sqrt(2) s in [-80, 100]
    assert_allclose(cap[4], [-0.071 * s_hi, -0.071 * s_lo], rtol=1e-4)


@pytest.mark.parametrize("name", ["auvdh", "vectored8"])
def test_capacity_is_reachable_and_maximal(name):
    vehicle = load_vehicle(name)
    b = configuration_matrix(vehicle)
    lo, hi = thrust_bounds(vehicle)
    cap = axis_capacity(b, lo, hi)
    assert np.all(cap[:, 0] < 0) and np.all(cap[:, 1] > 0)
    from scipy.optimize import linprog
    for j in range(6):
        for c in cap[j]:
            tau = np.zeros(6)
            tau[j] = c
            inside = linprog(np.zeros(b.shape[1]), A_eq=b, b_eq=0.999 * tau,
                             bounds=list(zip(lo, hi, strict=True)), method="highs")
            outside = linprog(np.zeros(b.shape[1]), A_eq=b, b_eq=1.01 * tau,
                              bounds=list(zip(lo, hi, strict=True)), method="highs")
            assert inside.status == 0, (j, c)
            assert outside.status == 2, (j, c)  # infeasible


def test_thruster_indices_and_unknown_name(auvdh):
    assert thruster_indices(auvdh, ["t3", "t1", "t3"]) == (0, 2)
    with pytest.raises(UnknownThrusterError, match="'t9'.*t1, t2, t3, t4, t5, t6"):
        thruster_indices(auvdh, ["t9"])
    assert issubclass(UnknownThrusterError, ValueError)

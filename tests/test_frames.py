"""NED/ENU and FRD/FLU conversions, both ways, against the geometric definitions."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from auv_dynamics import frames
from auv_dynamics import quaternion as quat

RNG = np.random.default_rng(3)


def test_depth_is_negative_z_in_map():
    assert_allclose(frames.ned_to_enu([1.0, 2.0, 5.0]), [2.0, 1.0, -5.0])


def test_body_axes_flip():
    assert_allclose(frames.frd_to_flu([1.0, 2.0, 3.0]), [1.0, -2.0, -3.0])
    assert_allclose(frames.wrench_frd_to_flu([1, 2, 3, 4, 5, 6]), [1, -2, -3, 4, -5, -6])


@pytest.mark.parametrize("v", RNG.normal(size=(5, 3)))
def test_vector_round_trips(v):
    assert_allclose(frames.enu_to_ned(frames.ned_to_enu(v)), v)
    assert_allclose(frames.flu_to_frd(frames.frd_to_flu(v)), v)


@pytest.mark.parametrize("w", RNG.normal(size=(5, 6)))
def test_wrench_round_trip(w):
    assert_allclose(frames.wrench_flu_to_frd(frames.wrench_frd_to_flu(w)), w)


@pytest.mark.parametrize("q", [quat.normalize(q) for q in RNG.normal(size=(10, 4))])
def test_quaternion_conversion_agrees_with_matrices_and_round_trips(q):
    q_enu = frames.quaternion_ned_frd_to_enu_flu(q)
    expected = frames.NED_TO_ENU @ quat.rotation_matrix(q) @ frames.FRD_TO_FLU
    assert_allclose(quat.rotation_matrix(q_enu), expected, atol=1e-12)
    back = frames.quaternion_enu_flu_to_ned_frd(q_enu)
    assert min(np.linalg.norm(back - q), np.linalg.norm(back + q)) < 1e-12


def test_facing_north_is_yaw_90_deg_in_enu():
    q_enu = frames.quaternion_ned_frd_to_enu_flu(quat.IDENTITY)
    assert_allclose(quat.to_euler(q_enu), [0.0, 0.0, math.pi / 2], atol=1e-12)


def test_heading_east_in_ned_is_yaw_zero_in_enu():
    q_ned = quat.from_euler(0.0, 0.0, math.pi / 2)  # nose east
    assert_allclose(quat.to_euler(frames.quaternion_ned_frd_to_enu_flu(q_ned)), [0, 0, 0],
                    atol=1e-12)


def test_body_vector_maps_to_same_world_vector_in_both_conventions():
    q = quat.normalize(RNG.normal(size=4))
    v_frd = RNG.normal(size=3)
    world_ned = quat.rotate(q, v_frd)
    world_enu = quat.rotate(frames.quaternion_ned_frd_to_enu_flu(q), frames.frd_to_flu(v_frd))
    assert_allclose(frames.ned_to_enu(world_ned), world_enu, atol=1e-12)


def test_ros_quaternion_ordering_round_trip():
    q = np.array([0.1, 0.2, 0.3, 0.9])
    xyzw = frames.internal_to_ros_quaternion(q)
    assert_allclose(xyzw, [0.2, 0.3, 0.9, 0.1])
    assert_allclose(frames.ros_to_internal_quaternion(xyzw), q)


def test_covariance_rotation_preserves_trace_and_maps_axes():
    p = np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    out = frames.rotate_covariance(p, frames.NED_TO_ENU)
    assert_allclose(np.diag(out), [2.0, 1.0, 3.0, 5.0, 4.0, 6.0])
    with pytest.raises(ValueError, match="multiple of 3"):
        frames.rotate_covariance(np.eye(4), frames.NED_TO_ENU)


def test_covariance_rotation_is_the_block_diagonal_product():
    rng = np.random.default_rng(4)
    c, s = math.cos(0.7), math.sin(0.7)
    r = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ frames.FRD_TO_FLU
    for n in (1, 2, 3):
        a = rng.normal(size=(3 * n, 3 * n))
        p = a @ a.T
        g = np.zeros((3 * n, 3 * n))
        for k in range(n):
            g[3 * k:3 * k + 3, 3 * k:3 * k + 3] = r
        assert_allclose(frames.rotate_covariance(p, r), g @ p @ g.T, atol=1e-12)


def test_scalar_attitude_swap_is_the_product_q_t_q_q_f():
    """The closed form equals q_T (x) q (x) q_F written as two Hamilton products."""
    s = 1.0 / math.sqrt(2.0)
    q_t, q_f = np.array([0.0, s, s, 0.0]), np.array([0.0, 1.0, 0.0, 0.0])
    rng = np.random.default_rng(7)
    for q in rng.normal(size=(200, 4)):
        q = q / np.linalg.norm(q)
        expected = quat.multiply(quat.multiply(q_t, q), q_f)
        expected = expected if expected[0] >= 0.0 else -expected
        assert_allclose(frames.swap_attitude(*q), expected, atol=1e-15)

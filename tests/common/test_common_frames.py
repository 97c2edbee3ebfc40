"""upset_common.frames against analytic results: rotations, quaternions, wind and stability axes.

Checks: L_BE is orthonormal and equals the quaternion's DCM for the same attitude; Euler angles
come back from the quaternion through pitch +-90 deg; the quaternion rate integrates a constant
roll rate to the analytic q(t) = (cos(pt/2), sin(pt/2), 0, 0); Euler rates give the body rates
of the finite-difference DCM (omega~ = -dL_BE/dt L_BE^T); wind and stability axes invert
(thesis eqs 3.15-3.16, 3.18-3.19).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from upset_common import frames
from upset_common.physics import DEG

ATTITUDES = [(0.0, 0.0, 0.0), (30 * DEG, 10 * DEG, -120 * DEG), (-170 * DEG, 89.9 * DEG, 45 * DEG),
             (5 * DEG, -90 * DEG, 0.0), (120 * DEG, -40 * DEG, 179 * DEG)]


@pytest.mark.parametrize("attitude", ATTITUDES)
def test_the_euler_and_quaternion_dcms_are_one_rotation(attitude):
    m = frames.ned_to_body_matrix(*attitude)
    np.testing.assert_allclose(m @ m.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(m) == pytest.approx(1.0)
    q = frames.quaternion_from_euler(*attitude)
    assert math.fsum(x * x for x in q) == pytest.approx(1.0)
    np.testing.assert_allclose(frames.quaternion_to_matrix(q), m, atol=1e-14)
    np.testing.assert_allclose(frames.body_to_ned_matrix(*attitude), m.T, atol=0)
    v = (1.0, -2.0, 3.0)
    np.testing.assert_allclose(frames.ned_to_body(q, *v), m @ v, atol=1e-13)
    np.testing.assert_allclose(frames.body_to_ned(q, *frames.ned_to_body(q, *v)), v, atol=1e-13)
    np.testing.assert_allclose(frames.rotate_transposed(frames.euler_dcm(*attitude), *v), m.T @ v, atol=1e-13)


@pytest.mark.parametrize("attitude", ATTITUDES)
def test_euler_angles_come_back_from_the_quaternion(attitude):
    q = frames.quaternion_from_euler(*attitude)
    back = frames.quaternion_to_euler(q)
    # the DCM rebuilt from the angles equals the original one, also at theta = +-90 deg
    np.testing.assert_allclose(frames.ned_to_body_matrix(*back), frames.quaternion_to_matrix(q), atol=1e-12)
    if abs(abs(attitude[1]) - 90 * DEG) > 1e-3:
        np.testing.assert_allclose(back, attitude, atol=1e-12)


def test_the_quaternion_rate_integrates_a_constant_roll_to_the_analytic_rotation():
    p, t_end, n = 0.7, 2.0, 2000
    q = np.array([1.0, 0.0, 0.0, 0.0])
    h = t_end / n
    for _ in range(n):            # RK4
        k1 = np.array(frames.quaternion_rate(q, p, 0.0, 0.0))
        k2 = np.array(frames.quaternion_rate(q + 0.5 * h * k1, p, 0.0, 0.0))
        k3 = np.array(frames.quaternion_rate(q + 0.5 * h * k2, p, 0.0, 0.0))
        k4 = np.array(frames.quaternion_rate(q + h * k3, p, 0.0, 0.0))
        q = q + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(q, [math.cos(p * t_end / 2), math.sin(p * t_end / 2), 0, 0], atol=1e-12)
    assert frames.quaternion_to_euler(q)[0] == pytest.approx(p * t_end)


def test_euler_rates_give_the_body_rates_of_the_rotating_dcm():
    phi, theta, psi = 20 * DEG, 35 * DEG, -60 * DEG
    rates = (0.3, -0.2, 0.5)
    h = 1e-6
    after = frames.ned_to_body_matrix(phi + h * rates[0], theta + h * rates[1], psi + h * rates[2])
    before = frames.ned_to_body_matrix(phi - h * rates[0], theta - h * rates[1], psi - h * rates[2])
    skew = -((after - before) / (2 * h)) @ frames.ned_to_body_matrix(phi, theta, psi).T
    expected = (skew[2, 1], skew[0, 2], skew[1, 0])
    np.testing.assert_allclose(frames.body_rates(phi, theta, *rates), expected, atol=1e-8)


def test_wind_axes_round_trip_and_the_rest_case():
    u, v, w = frames.body_velocity(84.7, 5.7 * DEG, -3.0 * DEG)
    V, alpha, beta = frames.air_data(u, v, w)
    assert (V, alpha, beta) == pytest.approx((84.7, 5.7 * DEG, -3.0 * DEG))
    assert frames.air_data(0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)
    assert frames.air_data(1e-9, 0.0, 1e-9, min_speed=1e-6)[1:] == (0.0, 0.0)


def test_stability_and_body_axes_invert_thesis_eqs_3_15_to_3_19():
    alpha = 12 * DEG
    cx, cz = frames.stability_to_body((1.1, 0.1), alpha)
    assert frames.body_to_stability(cx, cz, alpha) == pytest.approx((1.1, 0.1))
    # at alpha = 0 lift is -CZ and drag -CX; at 90 deg the body roll axis is the stability yaw axis
    assert frames.body_to_stability(-0.05, -0.9, 0.0) == pytest.approx((0.9, 0.05))
    assert frames.body_to_stability_moments(0.02, -0.01, 90 * DEG) == pytest.approx((-0.01, -0.02))

"""Rotational dynamics of the eom core (eqs 3.4-3.6) against rigid-body mechanics.

Torque-free conservation laws, the intermediate-axis (tennis-racket) instability
with its linearised growth rate, constant-moment closed forms, an independent
vector-form integration (omega_dot = J^-1 (M - omega x J omega)) for Ixz != 0,
and the fourth-order convergence of the RK4 integrator.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from upset_common.frames import (
    ned_to_body,
    quaternion_dcm,
    quaternion_rate,
    quaternion_to_matrix,
    rotate_transposed,
)
from upset_eom import DEFAULT_MASS_PROPERTIES, InitialCondition, MassProperties, RigidBodyEom

ZERO = (0.0, 0.0, 0.0)


def inertia_tensor(mp: MassProperties) -> np.ndarray:
    """Body-axis inertia tensor with the CR-2144 sign convention (off-diagonal -Ixz)."""
    return np.array([[mp.Ixx, 0.0, -mp.Ixz], [0.0, mp.Iyy, 0.0], [-mp.Ixz, 0.0, mp.Izz]])


def body_rates(body: RigidBodyEom) -> np.ndarray:
    return np.array(body.state[10:13])


def inertial_angular_momentum(body: RigidBodyEom) -> np.ndarray:
    """H in NED axes: L_EB J omega."""
    l_be = quaternion_to_matrix(body.state[6:10])
    return l_be.T @ inertia_tensor(body.mass_properties) @ body_rates(body)


def kinetic_energy(body: RigidBodyEom) -> float:
    omega = body_rates(body)
    return 0.5 * omega @ inertia_tensor(body.mass_properties) @ omega


def free_body(mp: MassProperties, p: float, q: float, r: float, substeps: int = 2,
              **attitude) -> RigidBodyEom:
    return RigidBodyEom(mp, InitialCondition(altitude=1e4, p=p, q=q, r=r, **attitude), substeps=substeps)


@pytest.mark.parametrize("mp", [
    DEFAULT_MASS_PROPERTIES,
    MassProperties(mass=1.0, Ixx=1.0, Iyy=2.0, Izz=2.6, Ixz=0.3),
], ids=["b747_approach", "generic_asymmetric"])
def test_torque_free_body_conserves_energy_and_inertial_angular_momentum(mp):
    body = free_body(mp, p=0.6, q=-0.35, r=0.45, phi=0.2, theta=-0.4, psi=1.0)
    energy0 = kinetic_energy(body)
    momentum0 = inertial_angular_momentum(body)
    worst_energy = worst_momentum = 0.0
    for _ in range(3000):  # 60 s at 0.02 s, 2 substeps
        body.step(0.02, ZERO, ZERO, ZERO)
        worst_energy = max(worst_energy, abs(kinetic_energy(body) / energy0 - 1.0))
        worst_momentum = max(worst_momentum, np.linalg.norm(inertial_angular_momentum(body) - momentum0)
                             / np.linalg.norm(momentum0))
    assert worst_energy < 1e-6
    assert worst_momentum < 1e-6
    # the motion is not trivial: the body-axis rates really changed
    assert np.linalg.norm(body_rates(body) - np.array([0.6, -0.35, 0.45])) > 0.05


PRINCIPAL_747 = MassProperties(DEFAULT_MASS_PROPERTIES.mass, DEFAULT_MASS_PROPERTIES.Ixx,
                               DEFAULT_MASS_PROPERTIES.Iyy, DEFAULT_MASS_PROPERTIES.Izz, 0.0)


def test_rotation_about_intermediate_axis_is_unstable_with_the_linear_growth_rate():
    mp = PRINCIPAL_747  # Ixx < Iyy < Izz: pitch is the intermediate axis
    spin, eps = 1.0, 1e-7
    growth = spin * math.sqrt((mp.Iyy - mp.Ixx) * (mp.Izz - mp.Iyy) / (mp.Ixx * mp.Izz))
    body = free_body(mp, p=eps, q=spin, r=eps, substeps=4)
    times, perturbation, pitch_rate = [], [], []
    for n in range(1, 2001):  # 40 s
        body.step(0.02, ZERO, ZERO, ZERO)
        times.append(0.02 * n)
        perturbation.append(math.hypot(body.state[10], body.state[12]))
        pitch_rate.append(body.state[11])
    times, perturbation = np.array(times), np.array(perturbation)
    # exponential phase: fit ln|perturbation| between 1e-5 and 1e-3 rad/s
    window = (perturbation > 1e-5) & (perturbation < 1e-3)
    slope = np.polyfit(times[window], np.log(perturbation[window]), 1)[0]
    assert slope == pytest.approx(growth, rel=0.02)
    # and it is a real instability: the body tumbles, the pitch rate reverses
    assert min(pitch_rate) < -0.9 * spin


@pytest.mark.parametrize("axis", ["minor_x", "major_z"])
def test_rotation_about_major_and_minor_axes_is_stable(axis):
    spin, eps = 1.0, 1e-4
    rates = dict(p=spin, q=eps, r=eps) if axis == "minor_x" else dict(p=eps, q=eps, r=spin)
    body = free_body(PRINCIPAL_747, **rates, substeps=4)
    worst = 0.0
    for _ in range(2000):
        body.step(0.02, ZERO, ZERO, ZERO)
        p, q, r = body.state[10:13]
        worst = max(worst, math.hypot(q, r) if axis == "minor_x" else math.hypot(p, q))
    # bounded: the transverse rates only exchange energy (amplitude ratio sqrt of inertia ratios)
    assert worst < 3 * eps * math.sqrt(2)


def test_constant_roll_moment_gives_linear_roll_rate_and_quadratic_roll_angle():
    mp = PRINCIPAL_747
    moment = 2.0e6  # N.m
    body = RigidBodyEom(mp, InitialCondition(altitude=1e4), force=ZERO, moment=(moment, 0, 0))
    acceleration = moment / mp.Ixx
    assert body.outputs.p_dot == pytest.approx(acceleration, rel=1e-14)
    for n in range(1, 101):
        body.step(0.02, ZERO, (moment, 0.0, 0.0), ZERO)
        t = 0.02 * n
        o = body.outputs
        assert o.p == pytest.approx(acceleration * t, rel=1e-12)
        assert abs(o.q) < 1e-15 and abs(o.r) < 1e-15
        expected_phi = math.remainder(0.5 * acceleration * t * t, 2 * math.pi)
        assert o.phi == pytest.approx(expected_phi, abs=1e-10)


@pytest.mark.parametrize("moment", [(3e6, 0.0, 0.0), (0.0, 0.0, 2e6), (1e6, -2e6, 1.5e6)])
def test_constant_moment_with_product_of_inertia_matches_inverse_inertia_solution(moment):
    mp = DEFAULT_MASS_PROPERTIES  # Ixz != 0: roll and yaw couple through C3, C4, C10, C11
    tensor = inertia_tensor(mp)
    m = np.array(moment)
    body = RigidBodyEom(mp, InitialCondition(altitude=1e4, p=0.05, q=0.02, r=-0.03), moment=moment)
    omega0 = np.array([0.05, 0.02, -0.03])
    expected_acc0 = np.linalg.solve(tensor, m - np.cross(omega0, tensor @ omega0))
    got_acc0 = np.array([body.outputs.p_dot, body.outputs.q_dot, body.outputs.r_dot])
    np.testing.assert_allclose(got_acc0, expected_acc0, rtol=1e-12, atol=1e-15)

    def euler_equations(_t, omega):
        return np.linalg.solve(tensor, m - np.cross(omega, tensor @ omega))

    times = np.arange(1, 251) * 0.02
    reference = solve_ivp(euler_equations, (0, times[-1]), omega0, method="DOP853", t_eval=times,
                          rtol=1e-12, atol=1e-14).y.T
    got = []
    for _ in times:
        body.step(0.02, ZERO, moment, ZERO)
        got.append(body_rates(body))
    scale = np.abs(reference).max()
    assert np.abs(np.array(got) - reference).max() < 1e-8 * scale
    assert scale > 0.1  # a real manoeuvre, rates well beyond the initial ones


def test_rk4_error_falls_sixteen_fold_when_the_step_halves():
    mp = DEFAULT_MASS_PROPERTIES
    ic = dict(p=1.2, q=-0.8, r=0.9, phi=0.1, theta=0.2, psi=0.3)
    duration = 8.0

    def final_state(step: float, substeps: int = 1) -> np.ndarray:
        body = RigidBodyEom(mp, InitialCondition(altitude=1e4, V_tas=100.0, **ic), substeps=substeps)
        for _ in range(round(duration / step)):
            body.step(step, (1e5, 2e4, -2.0e6), (1e6, -5e5, 3e5), ZERO)
        o = body.outputs
        return np.array([o.pos_north, o.pos_east, o.pos_down, o.vel_north, o.vel_east, o.vel_down,
                         o.p, o.q, o.r, *quaternion_dcm(*body.state[6:10])[0:3]])

    reference = final_state(0.1, substeps=64)
    errors = [np.abs(final_state(h) - reference).max() for h in (0.2, 0.1, 0.05)]
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(12.0 < ratio < 20.0 for ratio in ratios), (errors, ratios)
    # substeps are the same thing as a smaller communication step
    np.testing.assert_allclose(final_state(0.2, substeps=2), final_state(0.1), rtol=0, atol=1e-9)


def test_the_written_out_kinematics_are_the_shared_frames_transforms():
    """The core writes out frames.quaternion_dcm, rotate_transposed, quaternion_rate and ned_to_body
    (so that its step runs as C): the same order of operations, so bit-identical values."""
    wind = (3.0, -4.0, 1.5)
    ic = InitialCondition(altitude=1e3, V_tas=100.0, alpha=0.1, beta=0.05, phi=0.3, theta=0.2, psi=-1.0,
                          p=0.1, q=-0.05, r=0.02)
    body = RigidBodyEom(DEFAULT_MASS_PROPERTIES, ic, wind_ned=wind)
    body.step(0.01, (1e5, 2e4, -2e6), (1e6, -5e5, 3e5), wind)
    s = body.state
    ax, ay, az, moment = 0.5, -0.2, -9.0, (1e6, -5e5, 3e5)
    k = body.derivatives(s, ax, ay, az, *moment)
    dcm = quaternion_dcm(*s[6:10])
    u, v, w = s[3:6]
    p, q, r = s[10:13]
    g = body.gravity
    assert tuple(k[0:3]) == rotate_transposed(dcm, u, v, w)
    assert tuple(k[3:6]) == (ax + g * dcm[2] - q * w + r * v, ay + g * dcm[5] - r * u + p * w,
                             az + g * dcm[8] - p * v + q * u)
    assert tuple(k[6:10]) == quaternion_rate(s[6:10], p, q, r)
    wx, wy, wz = ned_to_body(s[6:10], *wind)
    o = body.outputs
    assert (o.u, o.v, o.w) == (u - wx, v - wy, w - wz)

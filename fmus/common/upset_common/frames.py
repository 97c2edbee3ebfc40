"""Axis-system rotations shared by the units (bundled privately into each FMU).

Conventions (docs/icd.md): earth axes NED, body axes x forward / y right /
z down, Euler angles 3-2-1 (psi, theta, phi) in rad, quaternions scalar-first
(q0, q1, q2, q3) rotating NED into body axes.
"""

from __future__ import annotations

import math

import numpy as np


def ned_to_body_matrix(phi: float, theta: float, psi: float) -> np.ndarray:
    """Direction-cosine matrix L_BE with v_body = L_BE @ v_ned (3-2-1 Euler angles, rad)."""
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    sp, cp = math.sin(psi), math.cos(psi)
    return np.array([
        [ct * cp, ct * sp, -st],
        [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
        [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct],
    ])


def body_to_ned_matrix(phi: float, theta: float, psi: float) -> np.ndarray:
    """Direction-cosine matrix L_EB = L_BE^T with v_ned = L_EB @ v_body."""
    return ned_to_body_matrix(phi, theta, psi).T


def quaternion_from_euler(phi: float, theta: float, psi: float) -> np.ndarray:
    """Unit quaternion (scalar first) equivalent to 3-2-1 Euler angles (rad)."""
    cf, sf = math.cos(phi / 2), math.sin(phi / 2)
    ct, st = math.cos(theta / 2), math.sin(theta / 2)
    cp, sp = math.cos(psi / 2), math.sin(psi / 2)
    return np.array([
        cf * ct * cp + sf * st * sp,
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
    ])


def quaternion_to_matrix(q: np.ndarray) -> np.ndarray:
    """NED-to-body direction-cosine matrix L_BE of a unit quaternion (scalar first)."""
    q0, q1, q2, q3 = q
    return np.array([
        [q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 + q0 * q3), 2 * (q1 * q3 - q0 * q2)],
        [2 * (q1 * q2 - q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 + q0 * q1)],
        [2 * (q1 * q3 + q0 * q2), 2 * (q2 * q3 - q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3],
    ])


def quaternion_to_euler(q: np.ndarray) -> tuple[float, float, float]:
    """3-2-1 Euler angles (phi, theta, psi) in rad of a unit quaternion.

    Uses atan2 for phi and psi and a clipped asin for theta, so the angles stay
    finite through theta = +-90 deg (phi and psi are then not unique).
    """
    q0, q1, q2, q3 = q
    phi = math.atan2(2 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3)
    sin_theta = max(-1.0, min(1.0, -2 * (q1 * q3 - q0 * q2)))
    theta = math.asin(sin_theta)
    psi = math.atan2(2 * (q1 * q2 + q0 * q3), q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3)
    return phi, theta, psi


def quaternion_rate(q: np.ndarray, p: float, q_rate: float, r: float) -> np.ndarray:
    """Time derivative of the attitude quaternion for body rates p, q, r (rad/s)."""
    q0, q1, q2, q3 = q
    return 0.5 * np.array([
        -q1 * p - q2 * q_rate - q3 * r,
        q0 * p + q2 * r - q3 * q_rate,
        q0 * q_rate - q1 * r + q3 * p,
        q0 * r + q1 * q_rate - q2 * p,
    ])


def stability_to_body(coefficients_lift_drag: tuple[float, float], alpha: float) -> tuple[float, float]:
    """(CL, CD) in stability axes to (CX, CZ) in body axes (inverse of thesis eqs 3.15-3.16)."""
    cl, cd = coefficients_lift_drag
    sa, ca = math.sin(alpha), math.cos(alpha)
    return cl * sa - cd * ca, -cl * ca - cd * sa


def body_to_stability_coefficients(body, cos_alpha, sin_alpha) -> list:
    """[CX CY CZ Cl Cm Cn] in body axes -> [CL CD CY Cl Cm Cn] in stability axes (thesis eqs 3.15-3.20).

    ``body`` is any sequence of six floats, or of six arrays (e.g. ``rows.T``); ``cos_alpha`` and
    ``sin_alpha`` are floats or arrays that broadcast against them. Lift and drag are positive
    up and aft of the air-relative velocity; moments are rotated about the y axis by alpha.
    """
    cx, cy, cz, cl, cm, cn = body
    ca, sa = cos_alpha, sin_alpha
    return [cx * sa - cz * ca, -cx * ca - cz * sa, cy, cl * ca + cn * sa, cm, -cl * sa + cn * ca]


def stability_to_body_coefficients(stability, cos_alpha, sin_alpha) -> list:
    """[CL CD CY Cl Cm Cn] in stability axes -> [CX CY CZ Cl Cm Cn] in body axes (inverse of thesis
    eqs 3.15-3.20); floats or arrays as :func:`body_to_stability_coefficients`."""
    lift, drag, cy, cl, cm, cn = stability
    ca, sa = cos_alpha, sin_alpha
    return [lift * sa - drag * ca, cy, -lift * ca - drag * sa, cl * ca - cn * sa, cm, cl * sa + cn * ca]


def body_to_stability_matrix(alpha: float) -> np.ndarray:
    """6x6 matrix M with [CL CD CY Cl Cm Cn] = M @ [CX CY CZ Cl Cm Cn] (thesis eqs 3.15-3.20; alpha rad)."""
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([
        [sa, 0.0, -ca, 0.0, 0.0, 0.0],     # CL = CX sin a - CZ cos a       (3.15)
        [-ca, 0.0, -sa, 0.0, 0.0, 0.0],    # CD = -CX cos a - CZ sin a      (3.16)
        [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],    # CY = CY                        (3.20)
        [0.0, 0.0, 0.0, ca, 0.0, sa],      # Cl_s = Cl cos a + Cn sin a     (3.18)
        [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],    # Cm = Cm                        (3.17)
        [0.0, 0.0, 0.0, -sa, 0.0, ca],     # Cn_s = -Cl sin a + Cn cos a    (3.19)
    ])


def body_to_stability_rates(p, r, cos_alpha, sin_alpha) -> tuple:
    """Body roll and yaw rates p, r -> stability-axis rates (p_s, r_s), same unit (thesis eqs 3.24, 3.26)."""
    return p * cos_alpha + r * sin_alpha, -p * sin_alpha + r * cos_alpha

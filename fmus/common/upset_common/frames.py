"""Axis transforms shared by the units (bundled privately into each FMU): one implementation.

Conventions (docs/icd.md): earth axes NED, body axes x forward / y right / z down, Euler
angles 3-2-1 (psi, theta, phi) in rad, quaternions scalar-first (q0, q1, q2, q3) rotating NED
into body axes, stability axes as thesis eqs 3.15-3.20 (a rotation by alpha about body y),
wind axes with x along the air-relative velocity (alpha, beta).

Everything is plain float math on tuples (a 3x3 numpy product costs more than the rotation
itself in a unit's step); a direction-cosine matrix is a flat row-major 9-tuple. The
``*_matrix`` functions give the same matrices as numpy arrays for array code and tests.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

Vector = tuple[float, float, float]
#: Direction-cosine matrix as a flat row-major tuple (m00, m01, m02, m10, ..., m22).
Dcm = tuple[float, float, float, float, float, float, float, float, float]
Quaternion = tuple[float, float, float, float]


# ---------------------------------------------------------------------- Euler angles
def euler_dcm(phi: float, theta: float, psi: float) -> Dcm:
    """L_BE of 3-2-1 Euler angles [rad]: v_body = L_BE v_ned."""
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    sp, cp = math.sin(psi), math.cos(psi)
    return (ct * cp, ct * sp, -st,
            sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct,
            cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct)


def transpose(m: Dcm) -> Dcm:
    """The transpose (for a rotation: the inverse) of a flat 3x3 matrix."""
    return (m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8])


def rotate(m: Dcm, x: float, y: float, z: float) -> Vector:
    """m @ (x, y, z)."""
    return (m[0] * x + m[1] * y + m[2] * z,
            m[3] * x + m[4] * y + m[5] * z,
            m[6] * x + m[7] * y + m[8] * z)


def rotate_transposed(m: Dcm, x: float, y: float, z: float) -> Vector:
    """m^T @ (x, y, z) (for L_BE: body to NED)."""
    return (m[0] * x + m[3] * y + m[6] * z,
            m[1] * x + m[4] * y + m[7] * z,
            m[2] * x + m[5] * y + m[8] * z)


def ned_to_body_matrix(phi: float, theta: float, psi: float) -> np.ndarray:
    """L_BE as a 3x3 numpy array, v_body = L_BE @ v_ned (3-2-1 Euler angles, rad)."""
    return np.array(euler_dcm(phi, theta, psi)).reshape(3, 3)


def body_to_ned_matrix(phi: float, theta: float, psi: float) -> np.ndarray:
    """L_EB = L_BE^T as a 3x3 numpy array, v_ned = L_EB @ v_body."""
    return ned_to_body_matrix(phi, theta, psi).T


def body_rates(phi: float, theta: float, phi_dot: float, theta_dot: float, psi_dot: float) -> Vector:
    """Body rates (p, q, r) [rad/s] of 3-2-1 Euler angle rates [rad/s] at phi, theta [rad]."""
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    return (phi_dot - st * psi_dot, cf * theta_dot + sf * ct * psi_dot, -sf * theta_dot + cf * ct * psi_dot)


# ---------------------------------------------------------------------- quaternions
def quaternion_from_euler(phi: float, theta: float, psi: float) -> Quaternion:
    """Unit quaternion (scalar first, NED -> body) of 3-2-1 Euler angles [rad]."""
    cf, sf = math.cos(0.5 * phi), math.sin(0.5 * phi)
    ct, st = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cp, sp = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (cf * ct * cp + sf * st * sp,
            sf * ct * cp - cf * st * sp,
            cf * st * cp + sf * ct * sp,
            cf * ct * sp - sf * st * cp)


def quaternion_dcm(q0: float, q1: float, q2: float, q3: float) -> Dcm:
    """L_BE (NED -> body) of a unit quaternion."""
    return (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2.0 * (q1 * q2 + q0 * q3), 2.0 * (q1 * q3 - q0 * q2),
            2.0 * (q1 * q2 - q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2.0 * (q2 * q3 + q0 * q1),
            2.0 * (q1 * q3 + q0 * q2), 2.0 * (q2 * q3 - q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3)


def quaternion_to_matrix(q: Sequence[float]) -> np.ndarray:
    """L_BE of a unit quaternion (scalar first) as a 3x3 numpy array."""
    return np.array(quaternion_dcm(*q)).reshape(3, 3)


def quaternion_to_euler(q: Sequence[float]) -> tuple[float, float, float]:
    """3-2-1 Euler angles (phi, theta, psi) [rad] of a unit quaternion, atan2 only.

    With ct, st = cos, sin(theta/2) the 3-2-1 quaternion gives
    q0 + q2 = (ct + st) cos((phi - psi)/2),  q1 - q3 = (ct + st) sin((phi - psi)/2),
    q0 - q2 = (ct - st) cos((phi + psi)/2),  q1 + q3 = (ct - st) sin((phi + psi)/2),
    so the half sum and half difference of phi and psi, and theta, come from three atan2
    calls (Bernardes & Viollet, PLoS ONE 17(11) 2022). Unlike atan2(l23, l33) and
    atan2(l12, l11) this stays well conditioned through theta = +-90 deg: there only
    phi -/+ psi is defined and it is the one computed accurately, so the DCM rebuilt from the
    angles equals the quaternion's. phi and psi are in [-pi, pi], theta in [-pi/2, pi/2].
    """
    q0, q1, q2, q3 = q
    a_re, a_im = q0 + q2, q1 - q3  # (ct + st) * exp(i (phi - psi)/2)
    b_re, b_im = q0 - q2, q1 + q3  # (ct - st) * exp(i (phi + psi)/2)
    half_diff = math.atan2(a_im, a_re)
    half_sum = math.atan2(b_im, b_re)
    theta = 0.5 * math.pi - 2.0 * math.atan2(math.hypot(b_re, b_im), math.hypot(a_re, a_im))
    return wrap_pi(half_sum + half_diff), theta, wrap_pi(half_sum - half_diff)


def wrap_pi(angle: float) -> float:
    """Angle wrapped into [-pi, pi] (input within (-3 pi, 3 pi))."""
    if angle > math.pi:
        return angle - 2.0 * math.pi
    if angle < -math.pi:
        return angle + 2.0 * math.pi
    return angle


def quaternion_rate(q: Sequence[float], p: float, q_rate: float, r: float) -> Quaternion:
    """Time derivative of the attitude quaternion for body rates p, q, r [rad/s]."""
    q0, q1, q2, q3 = q
    return (0.5 * (-q1 * p - q2 * q_rate - q3 * r),
            0.5 * (q0 * p + q2 * r - q3 * q_rate),
            0.5 * (q0 * q_rate - q1 * r + q3 * p),
            0.5 * (q0 * r + q1 * q_rate - q2 * p))


def ned_to_body(q: Sequence[float], x: float, y: float, z: float) -> Vector:
    """An NED vector in body axes, rotated by the quaternion's L_BE."""
    return rotate(quaternion_dcm(*q), x, y, z)


def body_to_ned(q: Sequence[float], x: float, y: float, z: float) -> Vector:
    """A body vector in NED axes (L_BE^T of the quaternion)."""
    return rotate_transposed(quaternion_dcm(*q), x, y, z)


# ---------------------------------------------------------------------- wind and stability axes
def body_velocity(V: float, alpha: float, beta: float) -> Vector:
    """Body-axis velocity (u, v, w) of an airspeed V [m/s] at alpha, beta [rad] (wind -> body)."""
    cb = math.cos(beta)
    return V * math.cos(alpha) * cb, V * math.sin(beta), V * math.sin(alpha) * cb


def air_data(u: float, v: float, w: float, min_speed: float = 0.0) -> Vector:
    """(V, alpha, beta) of a body-axis air-relative velocity (body -> wind axes):
    alpha = atan2(w, u), beta = asin(v / V); alpha = beta = 0 at V <= ``min_speed`` [m/s]."""
    V = math.sqrt(u * u + w * w + v * v)
    if min_speed >= V:
        return V, 0.0, 0.0
    return V, math.atan2(w, u), math.asin(max(-1.0, min(1.0, v / V)))


def stability_to_body(coefficients_lift_drag: tuple[float, float], alpha: float) -> tuple[float, float]:
    """(CL, CD) in stability axes to (CX, CZ) in body axes (inverse of thesis eqs 3.15-3.16)."""
    cl, cd = coefficients_lift_drag
    sa, ca = math.sin(alpha), math.cos(alpha)
    return cl * sa - cd * ca, -cl * ca - cd * sa


def body_to_stability(cx: float, cz: float, alpha: float) -> tuple[float, float]:
    """(CX, CZ) in body axes to (CL, CD) in stability axes (thesis eqs 3.15-3.16)."""
    sa, ca = math.sin(alpha), math.cos(alpha)
    return cx * sa - cz * ca, -cx * ca - cz * sa


def body_to_stability_moments(cl_body: float, cn_body: float, alpha: float) -> tuple[float, float]:
    """Rolling and yawing moment coefficients, body to stability axes (thesis eqs 3.18-3.19)."""
    sa, ca = math.sin(alpha), math.cos(alpha)
    return cl_body * ca + cn_body * sa, -cl_body * sa + cn_body * ca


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

# cython: annotation_typing=False
"""6-DOF synergistic hexapod: geometry, inverse and forward kinematics (MOTION_ENV_QLC 1.7).

Frames (NED, like docs/icd.md): base frame fixed to the ground with its origin at the centre of
the base joint plane, x forward, y right, z down; the upper-platform frame has its origin at the
centroid of the upper joints.  The neutral pose puts the platform centroid at (0, 0, -h0)
(``neutral_height`` above the base joints).  A pose is the *excursion* from neutral:
(x, y, z) [m] of the centroid in base axes and 3-2-1 Euler angles (phi, theta, psi) [rad] of the
platform, so the neutral pose is all zeros.

Paired-joint layout (parametric, "illustrative geometry" of MOTION_ENV_QLC 1.7; the real UTIAS
FRS joint coordinates are not public): base joints at c +- gamma_b, c = 0, 120, 240 deg, radius
R_b; upper joints at c' +- gamma_p, c' = 60, 180, 300 deg, radius R_p; angles from +x toward +y.
Leg i (1..6) joins base joint i to the nearest upper joint of the *next* pair, so the legs of one
base pair go to two different upper pairs (the synergistic "triangle-hexagon" arrangement):

    leg      1     2     3      4      5      6
    base    -gb    +gb   120-gb 120+gb 240-gb 240+gb
    upper   -60+gp 60-gp 60+gp  180-gp 180+gp 300-gp      [deg]

Leg length l_i = |t + R p_i - b_i| (t centroid position, R = body-to-NED matrix of the platform
attitude); actuator extension e_i = l_i - l_mid, from mid-stroke.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass

import numpy as np

from upset_common.frames import body_to_ned_matrix as body_to_ned

from .constants import DEG, FK_MAX_ITERATIONS, FK_TOLERANCE


class GeometryError(ValueError):
    """The hexapod geometry or its limits cannot work (neutral unreachable, bad numbers)."""


@dataclass(frozen=True)
class HexapodGeometry:
    """Joint layout and actuator stroke (lengths in m, angles in deg as written in the files)."""

    base_radius: float = 1.6
    base_half_angle_deg: float = 10.0
    platform_radius: float = 1.2
    platform_half_angle_deg: float = 10.0
    neutral_height: float = 2.0
    #: Actuator length at mid-stroke [m]; None: the neutral leg length (neutral = mid-stroke).
    mid_stroke_length: float | None = None
    #: Half stroke: travel +- from mid-stroke [m] (UTIAS FRS: 0.457 m, thesis sec. 4.4).
    stroke: float = 0.457

    def base_joints(self) -> list[tuple[float, float, float]]:
        """Base joint centres b_i in base axes [m] (z = 0 plane)."""
        g = self.base_half_angle_deg
        angles = (-g, g, 120 - g, 120 + g, 240 - g, 240 + g)
        r = self.base_radius
        return [(r * math.cos(a * DEG), r * math.sin(a * DEG), 0.0) for a in angles]

    def platform_joints(self) -> list[tuple[float, float, float]]:
        """Upper joint centres p_i in platform axes [m] (z = 0 plane)."""
        g = self.platform_half_angle_deg
        angles = (-60 + g, 60 - g, 60 + g, 180 - g, 180 + g, 300 - g)
        r = self.platform_radius
        return [(r * math.cos(a * DEG), r * math.sin(a * DEG), 0.0) for a in angles]

    def neutral_leg_lengths(self) -> list[float]:
        """Leg lengths at the neutral pose [m]."""
        h = self.neutral_height
        return [math.dist((p[0], p[1], -h), b) for p, b in zip(self.platform_joints(), self.base_joints(),
                                                                strict=True)]

    def validate(self) -> None:
        """Reject impossible numbers (non-positive sizes, degenerate joint angles)."""
        for name in ("base_radius", "platform_radius", "neutral_height", "stroke"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise GeometryError(f"hexapod '{name}' = {value!r} must be a positive finite number")
        for name in ("base_half_angle_deg", "platform_half_angle_deg"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 < value < 60.0):
                raise GeometryError(f"hexapod '{name}' = {value!r} deg must lie in (0, 60)")
        if self.mid_stroke_length is not None and not (
                math.isfinite(self.mid_stroke_length) and self.mid_stroke_length > self.stroke):
            raise GeometryError(f"hexapod 'mid_stroke_length' = {self.mid_stroke_length!r} m must be "
                                f"finite and longer than the stroke {self.stroke} m")


class Hexapod:
    """Kinematics with precomputed joint coordinates, plain-float inverse kinematics."""

    def __init__(self, geometry: HexapodGeometry, usable_extension: float) -> None:
        """``usable_extension``: software limit |e_i| <= e_lim [m] (stroke minus margin)."""
        geometry.validate()
        self.geometry = geometry
        self.base = geometry.base_joints()
        self.upper = geometry.platform_joints()
        self._legs = tuple((p[0], p[1], b[0], b[1]) for p, b in zip(self.upper, self.base, strict=True))
        #: (p_x, p_y, b_x, b_y) of legs 1..6 in one flat float64 buffer (the compiled loop reads it)
        self._joints = array("d", [c for leg in self._legs for c in leg])
        self.h0 = geometry.neutral_height
        neutral = geometry.neutral_leg_lengths()
        self.l_mid = neutral[0] if geometry.mid_stroke_length is None else geometry.mid_stroke_length
        self.e_lim = usable_extension
        if not 0.0 < usable_extension <= geometry.stroke:
            raise GeometryError(f"usable extension {usable_extension!r} m must lie in (0, stroke = "
                                f"{geometry.stroke} m]")
        for i, length in enumerate(neutral, start=1):
            e = length - self.l_mid
            if abs(e) > usable_extension:
                raise GeometryError(
                    f"neutral pose not reachable: leg {i} neutral length {length:.4f} m is "
                    f"{e:+.4f} m from mid-stroke {self.l_mid:.4f} m, beyond the usable travel "
                    f"+-{usable_extension:.4f} m")

    def extensions(self, x: float, y: float, z: float, phi: float, theta: float, psi: float) -> list[float]:
        """Inverse kinematics: actuator extensions e_i from mid-stroke [m] for a pose excursion."""
        sf, cf = math.sin(phi), math.cos(phi)
        st, ct = math.sin(theta), math.cos(theta)
        sp, cp = math.sin(psi), math.cos(psi)
        # First two columns of the body-to-NED matrix (upper joints have z = 0 in platform axes).
        r00, r10, r20 = ct * cp, ct * sp, -st
        r01, r11, r21 = sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct
        tz = z - self.h0
        l_mid = self.l_mid
        joints = self._joints
        out = []
        for i in range(6):
            j = 4 * i
            px, py, bx, by = joints[j], joints[j + 1], joints[j + 2], joints[j + 3]
            dx = x + r00 * px + r01 * py - bx
            dy = y + r10 * px + r11 * py - by
            dz = tz + r20 * px + r21 * py
            out.append(math.sqrt(dx * dx + dy * dy + dz * dz) - l_mid)
        return out

    def leg_vectors(self, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Leg vectors d_i (6x3, base axes) and R p_i (6x3) for a pose (numpy, for FK/Jacobian)."""
        x, y, z, phi, theta, psi = pose
        rot = body_to_ned(phi, theta, psi)
        rp = np.array(self.upper) @ rot.T
        d = np.array([x, y, z - self.h0]) + rp - np.array(self.base)
        return d, rp

    def jacobian(self, pose: np.ndarray) -> np.ndarray:
        """d l_i / d pose (6x6): rows [n_i, ((R p_i) x n_i) . E] with E = Euler rates -> NED rates."""
        d, rp = self.leg_vectors(pose)
        n = d / np.linalg.norm(d, axis=1, keepdims=True)
        angular = np.cross(rp, n)
        phi, theta, psi = pose[3:]
        euler_to_omega_ned = body_to_ned(phi, theta, psi) @ euler_rates_to_body(phi, theta)
        return np.hstack([n, angular @ euler_to_omega_ned])

    def forward(self, extensions: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
        """Forward kinematics: pose excursion for six extensions, Newton-Raphson warm-started."""
        target = np.asarray(extensions, dtype=float) + self.l_mid
        pose = np.zeros(6) if guess is None else np.array(guess, dtype=float)
        for _ in range(FK_MAX_ITERATIONS):
            d, _ = self.leg_vectors(pose)
            residual = np.linalg.norm(d, axis=1) - target
            if np.max(np.abs(residual)) < FK_TOLERANCE:
                return pose
            pose = pose - np.linalg.solve(self.jacobian(pose), residual)
        d, _ = self.leg_vectors(pose)
        residual = np.max(np.abs(np.linalg.norm(d, axis=1) - target))
        if residual > 1e-9:
            raise GeometryError(f"forward kinematics did not converge (residual {residual:.3e} m)")
        return pose

    def max_ratio(self, extensions: list[float]) -> float:
        """max |e_i| / e_lim."""
        return max(abs(e) for e in extensions) / self.e_lim


def euler_rates_to_body(phi: float, theta: float) -> np.ndarray:
    """Matrix mapping Euler-angle rates (phi', theta', psi') to body rates (p, q, r): T_S^-1."""
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    return np.array([[1.0, 0.0, -st], [0.0, cf, sf * ct], [0.0, -sf, cf * ct]])

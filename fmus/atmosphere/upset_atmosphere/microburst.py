"""Robinson's triple-ring microburst (thesis appendix A): three concentric ring vortices and their
ground images, precomputed into (r, zeta) lookup tables at initialisation.

Microburst frame: axis through the placement point (the common centre of the three coplanar
rings, ``height`` above the ground), unit vector ``e_up`` pointing up the axis; r is the distance
from the axis, zeta the distance along it from the ring plane. The axis is tilted by ``tilt`` from
the vertical; going down the axis one moves toward the azimuth ``tilt_azimuth`` (from north,
clockwise), so the downdraft leans toward that azimuth.

Ground images: the image field is the mirror of the primary field in the ground plane
(v_image(x) = M v_primary(M x), M = diag(1, 1, -1) in NED). This is the image ring system of
opposite circulation; it makes the vertical wind exactly zero on the ground for any tilt and keeps
the field divergence-free. The table holds only the primary triple ring (axisymmetric about its
own axis); the run-time wind is two bilinear table look-ups, no elliptic integrals.

Strength: total circulation Gamma = 2 pi r_c V_core * scale, shared between the rings by
``strength_fractions`` (V_core is the swirl speed of a line vortex of that circulation at the core
radius r_c).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from upset_atmosphere.constants import (
    CORE_RADIUS_FRACTION,
    RING_RADIUS_FRACTIONS,
    RING_STRENGTH_FRACTIONS,
    TABLE_AXIAL_EXTENT,
    TABLE_POINTS_AXIAL,
    TABLE_POINTS_RADIAL,
    TABLE_RADIAL_EXTENT,
)
from upset_atmosphere.ring_vortex import ring_velocity


@dataclass(frozen=True)
class MicroburstSettings:
    """Size [m], core velocity [m/s], intensity scale, placement (NED north/east, height AGL) [m],
    tilt and tilt azimuth [rad]; ring geometry as fractions of the radius D/2."""

    enabled: bool = False
    diameter: float = 4000.0
    core_velocity: float = 10.0
    scale: float = 1.0
    north: float = 0.0
    east: float = 0.0
    height: float = 600.0
    tilt: float = 0.0
    tilt_azimuth: float = 0.0
    radius_fractions: tuple[float, float, float] = RING_RADIUS_FRACTIONS
    strength_fractions: tuple[float, float, float] = RING_STRENGTH_FRACTIONS
    core_fraction: float = CORE_RADIUS_FRACTION

    def __post_init__(self) -> None:
        checks = {"diameter": self.diameter > 0, "core_velocity": self.core_velocity >= 0,
                  "scale": self.scale >= 0, "height": self.height > 0,
                  "tilt": abs(self.tilt) < math.radians(60), "core_fraction": self.core_fraction > 0}
        for name, ok in checks.items():
            if not ok or not math.isfinite(getattr(self, name)):
                raise ValueError(f"microburst {name} = {getattr(self, name)} is out of range")
        if any(f <= 0 for f in self.radius_fractions) or any(f < 0 for f in self.strength_fractions):
            raise ValueError("microburst ring radius fractions must be > 0 and strengths >= 0")

    @property
    def radius(self) -> float:
        """Microburst radius D/2 [m]."""
        return 0.5 * self.diameter

    @property
    def core_radius(self) -> float:
        """Vortex core radius r_c [m]."""
        return self.core_fraction * self.radius

    @property
    def total_circulation(self) -> float:
        """Total circulation of the three rings [m2/s], positive for a downburst."""
        return 2.0 * math.pi * self.core_radius * self.core_velocity * self.scale

    def rings(self) -> list[tuple[float, float]]:
        """(radius a_i [m], signed circulation gamma_i [m2/s], negative = down through the ring)."""
        total = self.total_circulation
        return [(f * self.radius, -g * total)
                for f, g in zip(self.radius_fractions, self.strength_fractions, strict=True)]


def triple_ring_velocity(r, zeta, settings: MicroburstSettings) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form (u_r, u_z) [m/s] of the primary rings (no images) in the microburst frame."""
    u_r = np.zeros(np.broadcast(r, zeta).shape)
    u_z = np.zeros_like(u_r)
    for a, gamma in settings.rings():
        ur, uz = ring_velocity(r, zeta, a, gamma, settings.core_radius)
        u_r += ur
        u_z += uz
    return u_r, u_z


@functools.cache
def _zero_table() -> tuple[np.ndarray, list[list[float]]]:
    """The all-zero table of a microburst without flow (read-only array, rows as lists)."""
    zeros = np.zeros((TABLE_POINTS_AXIAL, TABLE_POINTS_RADIAL))
    zeros.flags.writeable = False
    return zeros, zeros.tolist()


class Microburst:
    """Tabulated triple-ring microburst placed in NED (ground at pos_down = 0)."""

    def __init__(self, settings: MicroburstSettings) -> None:
        self.settings = settings
        s = settings
        self.r_max = TABLE_RADIAL_EXTENT * s.diameter
        self.zeta_max = TABLE_AXIAL_EXTENT * s.diameter + 2.0 * s.height
        self.r_grid = np.linspace(0.0, self.r_max, TABLE_POINTS_RADIAL)
        self.zeta_grid = np.linspace(-self.zeta_max, self.zeta_max, TABLE_POINTS_AXIAL)
        self.dr = self.r_grid[1] - self.r_grid[0]
        self.dzeta = self.zeta_grid[1] - self.zeta_grid[0]
        #: Tables indexed [zeta, r]; Python lists of rows for fast scalar access.
        if s.enabled and s.total_circulation > 0:
            R, Z = np.meshgrid(self.r_grid, self.zeta_grid)
            self.table_ur, self.table_uz = triple_ring_velocity(R, Z, s)
            self._ur_rows = self.table_ur.tolist()
            self._uz_rows = self.table_uz.tolist()
        else:   # no flow: one shared zero table (building and listing it cost 20 ms a model)
            self.table_ur, self._ur_rows = _zero_table()
            self.table_uz, self._uz_rows = self.table_ur, self._ur_rows
        st, ct = math.sin(s.tilt), math.cos(s.tilt)
        # Up the axis, in NED: the downflow direction leans toward tilt_azimuth.
        self.e_up = (-st * math.cos(s.tilt_azimuth), -st * math.sin(s.tilt_azimuth), -ct)
        self.centre = (s.north, s.east, -s.height)

    def lookup(self, r: float, zeta: float) -> tuple[float, float]:
        """Bilinear table value (u_r, u_z) [m/s] at (r, zeta); zero outside the table."""
        fi = r / self.dr
        fj = (zeta + self.zeta_max) / self.dzeta
        i = int(fi)
        j = int(fj)
        if i < 0 or j < 0 or i >= TABLE_POINTS_RADIAL - 1 or j >= TABLE_POINTS_AXIAL - 1:
            return 0.0, 0.0
        tr = fi - i
        tz = fj - j
        w00, w01 = (1 - tr) * (1 - tz), tr * (1 - tz)
        w10, w11 = (1 - tr) * tz, tr * tz
        a0, a1 = self._ur_rows[j], self._ur_rows[j + 1]
        b0, b1 = self._uz_rows[j], self._uz_rows[j + 1]
        return (w00 * a0[i] + w01 * a0[i + 1] + w10 * a1[i] + w11 * a1[i + 1],
                w00 * b0[i] + w01 * b0[i + 1] + w10 * b1[i] + w11 * b1[i + 1])

    def _primary(self, north: float, east: float, down: float) -> tuple[float, float, float]:
        ex, ey, ez = self.e_up
        dx, dy, dz = north - self.centre[0], east - self.centre[1], down - self.centre[2]
        zeta = dx * ex + dy * ey + dz * ez
        rx, ry, rz = dx - zeta * ex, dy - zeta * ey, dz - zeta * ez
        r = math.sqrt(rx * rx + ry * ry + rz * rz)
        u_r, u_z = self.lookup(r, zeta)
        if r > 1e-9:
            k = u_r / r
            return k * rx + u_z * ex, k * ry + u_z * ey, k * rz + u_z * ez
        return u_z * ex, u_z * ey, u_z * ez

    def wind_ned(self, north: float, east: float, down: float) -> tuple[float, float, float]:
        """Microburst wind [m/s] in NED at a point (NED, ground at down = 0), primary + image."""
        if not self.settings.enabled:
            return 0.0, 0.0, 0.0
        pn, pe, pd = self._primary(north, east, down)
        qn, qe, qd = self._primary(north, east, -down)
        return pn + qn, pe + qe, pd - qd

    def wind_ned_exact(self, north: float, east: float, down: float) -> tuple[float, float, float]:
        """Same field from the closed form (elliptic integrals): for tests and tables only."""
        s = self.settings
        if not s.enabled:
            return 0.0, 0.0, 0.0
        out = []
        for d in (down, -down):
            e = np.array(self.e_up)
            rel = np.array([north, east, d]) - np.array(self.centre)
            zeta = float(rel @ e)
            radial = rel - zeta * e
            r = float(np.linalg.norm(radial))
            u_r, u_z = (float(v) for v in triple_ring_velocity(r, zeta, s))
            out.append((u_r / r if r > 1e-9 else 0.0) * radial + u_z * e)
        p, q = out
        return float(p[0] + q[0]), float(p[1] + q[1]), float(p[2] - q[2])

# cython: annotation_typing=False
"""The whole atmosphere unit as one plain-Python model: ISA + steady wind + turbulence + microburst.

Frames (docs/icd.md): NED earth axes with the origin on the ground, so the height above ground is
``-pos_down`` and the ISA altitude is ``-pos_down + field_elevation`` (geometric, converted to
geopotential). Wind is the velocity of the air in NED and in body axes (3-2-1 Euler angles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from upset_atmosphere.constants import ISA_H_MAX, ISA_H_MIN
from upset_atmosphere.isa import geopotential_height, isa_values
from upset_atmosphere.microburst import Microburst, MicroburstSettings
from upset_atmosphere.turbulence import Turbulence, TurbulenceSettings
from upset_atmosphere.wind import SHEAR_UNIFORM, SteadyWind

POLICY_ERROR, POLICY_CLAMP = 0, 1
AXES_HEADING, AXES_MEAN_WIND = 0, 1
#: Bits of the ``out_of_range`` flag.
FLAG_ALTITUDE_CLAMPED = 1


class AtmosphereRangeError(ValueError):
    """The position is outside the model's range and the policy is to stop."""


@dataclass(frozen=True)
class AtmosphereSettings:
    """Every parameter of the unit (see the facade for names and units)."""

    temperature_offset: float = 0.0
    field_elevation: float = 0.0
    altitude_policy: int = POLICY_ERROR
    turbulence_axes: int = AXES_HEADING
    wind: SteadyWind = field(default_factory=SteadyWind)
    turbulence: TurbulenceSettings = field(default_factory=TurbulenceSettings)
    microburst: MicroburstSettings = field(default_factory=MicroburstSettings)

    def __post_init__(self) -> None:
        if self.altitude_policy not in (POLICY_ERROR, POLICY_CLAMP):
            raise ValueError(f"altitude_policy {self.altitude_policy} is not 0 (error) or 1 (clamp)")
        if self.turbulence_axes not in (AXES_HEADING, AXES_MEAN_WIND):
            raise ValueError(f"turbulence_axes {self.turbulence_axes} is not 0 (heading) or 1 (mean wind)")


@dataclass
class EnvironmentOutputs:
    """Outputs named as in docs/icd.md (SI units)."""

    rho: float = 0.0
    pressure: float = 0.0
    temperature: float = 0.0
    speed_of_sound: float = 0.0
    wind_north: float = 0.0
    wind_east: float = 0.0
    wind_down: float = 0.0
    wind_u: float = 0.0
    wind_v: float = 0.0
    wind_w: float = 0.0
    wind_steady_north: float = 0.0
    wind_steady_east: float = 0.0
    wind_steady_down: float = 0.0
    wind_turb_north: float = 0.0
    wind_turb_east: float = 0.0
    wind_turb_down: float = 0.0
    wind_mb_north: float = 0.0
    wind_mb_east: float = 0.0
    wind_mb_down: float = 0.0
    gust_p: float = 0.0
    gust_q: float = 0.0
    gust_r: float = 0.0
    out_of_range: int = 0

    @classmethod
    def real_names(cls) -> list[str]:
        """Names of the Real outputs, in declaration order."""
        return [f.name for f in fields(cls) if f.name != "out_of_range"]


#: The Real outputs in declaration order (the order :meth:`AtmosphereModel.evaluate_into` computes).
REAL_OUTPUT_NAMES: tuple[str, ...] = tuple(EnvironmentOutputs.real_names())


class AtmosphereModel:
    """Evaluate air data and wind at a position; advance the turbulence in time.

    ``environment.pxd`` makes it an extension type with C fields when the module is compiled.
    """

    def __init__(self, settings: AtmosphereSettings) -> None:
        self.settings = settings
        self.turbulence = Turbulence(settings.turbulence)
        self.microburst = Microburst(settings.microburst)
        self._field_elevation = settings.field_elevation
        self._temperature_offset = settings.temperature_offset
        self._clamp = settings.altitude_policy == POLICY_CLAMP
        self._mean_wind_axes = settings.turbulence_axes == AXES_MEAN_WIND
        self._turbulence_active = settings.turbulence.active
        self._microburst_enabled = settings.microburst.enabled
        wind = settings.wind
        self._wind_uniform = wind.shear_model == SHEAR_UNIFORM or wind.speed == 0.0
        # the uniform wind of SteadyWind.wind_ned, same arithmetic
        self._uniform_north = -wind.speed * math.cos(wind.from_direction)
        self._uniform_east = -wind.speed * math.sin(wind.from_direction)

    def geopotential(self, pos_down: float) -> float:
        """ISA geopotential height [m] of a NED down position [m]."""
        return geopotential_height(-pos_down + self.settings.field_elevation)

    def turbulence_azimuth(self, height: float, psi: float) -> float:
        """Azimuth [rad] of the turbulence frame's x axis."""
        wind = self.settings.wind
        if self.settings.turbulence_axes == AXES_MEAN_WIND and wind.speed_at(height) > 0.0:
            return wind.downwind_azimuth
        return psi

    def step(self, time: float, dt: float, airspeed: float, pos_down: float) -> None:
        """Advance the turbulence from ``time`` over ``dt`` [s] at true airspeed [m/s]."""
        if self._turbulence_active:
            self.turbulence.advance(time, dt, airspeed, -pos_down)

    def evaluate(self, pos_north: float, pos_east: float, pos_down: float,
                 phi: float, theta: float, psi: float, airspeed: float = 0.0) -> EnvironmentOutputs:
        """All outputs at a position [m, NED] and attitude [rad]."""
        values: dict = {}
        self.evaluate_into(values, pos_north, pos_east, pos_down, phi, theta, psi, airspeed)
        return EnvironmentOutputs(**values)

    def evaluate_into(self, target: dict, pos_north: float, pos_east: float, pos_down: float,
                      phi: float, theta: float, psi: float, airspeed: float) -> None:
        """:meth:`evaluate` into ``target`` (a facade's attribute dictionary): the outputs under
        their names, ``out_of_range`` included."""
        out_of_range = 0
        altitude = -pos_down + self._field_elevation
        h_geo = geopotential_height(altitude)
        if not ISA_H_MIN <= h_geo <= ISA_H_MAX:
            if not self._clamp:
                raise AtmosphereRangeError(
                    f"altitude -pos_down + field_elevation = {altitude:g} m "
                    f"(geopotential {h_geo:g} m) outside the ISA range [{ISA_H_MIN:g}, {ISA_H_MAX:g}] m "
                    f"(pos_down = {pos_down:g} m)")
            h_geo = min(max(h_geo, ISA_H_MIN), ISA_H_MAX)
            out_of_range |= FLAG_ALTITUDE_CLAMPED
        temperature, pressure, density, speed_of_sound = isa_values(h_geo, self._temperature_offset)

        height = -pos_down
        if self._wind_uniform:
            sn, se, sd = self._uniform_north, self._uniform_east, 0.0
        else:
            sn, se, sd = self.settings.wind.wind_ned(height)
        if self._turbulence_active:
            ug, vg, wg, pg, qg, rg = self.turbulence.output(height, airspeed)
        else:
            ug = vg = wg = pg = qg = rg = 0.0
        azimuth = self.turbulence_azimuth(height, psi) if self._mean_wind_axes else psi
        ca, sa = math.cos(azimuth), math.sin(azimuth)
        tn, te, td = ug * ca - vg * sa, ug * sa + vg * ca, wg
        pn, pe, pd = pg * ca - qg * sa, pg * sa + qg * ca, rg
        if self._microburst_enabled:
            mn, me, md = self.microburst.wind_ned(pos_north, pos_east, pos_down)
        else:
            mn = me = md = 0.0
        wn, we, wd = sn + tn + mn, se + te + me, sd + td + md
        # body axes: v_body = L_BE v_ned (upset_common.frames.euler_dcm and rotate, same arithmetic)
        sf, cf = math.sin(phi), math.cos(phi)
        st, ct = math.sin(theta), math.cos(theta)
        sp, cp = math.sin(psi), math.cos(psi)
        l0, l1, l2 = ct * cp, ct * sp, -st
        l3, l4, l5 = sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct
        l6, l7, l8 = cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct
        values = (density, pressure, temperature, speed_of_sound, wn, we, wd,
                  l0 * wn + l1 * we + l2 * wd, l3 * wn + l4 * we + l5 * wd, l6 * wn + l7 * we + l8 * wd,
                  sn, se, sd, tn, te, td, mn, me, md,
                  l0 * pn + l1 * pe + l2 * pd, l3 * pn + l4 * pe + l5 * pd, l6 * pn + l7 * pe + l8 * pd)
        names = REAL_OUTPUT_NAMES
        for i in range(22):
            target[names[i]] = values[i]
        target["out_of_range"] = out_of_range

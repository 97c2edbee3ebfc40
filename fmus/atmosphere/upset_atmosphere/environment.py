"""The whole atmosphere unit as one plain-Python model: ISA + steady wind + turbulence + microburst.

Frames (docs/icd.md): NED earth axes with the origin on the ground, so the height above ground is
``-pos_down`` and the ISA altitude is ``-pos_down + field_elevation`` (geometric, converted to
geopotential). Wind is the velocity of the air in NED and in body axes (3-2-1 Euler angles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from upset_atmosphere.constants import ISA_H_MAX, ISA_H_MIN
from upset_atmosphere.isa import geopotential_height, isa_geopotential
from upset_atmosphere.microburst import Microburst, MicroburstSettings
from upset_atmosphere.turbulence import Turbulence, TurbulenceSettings
from upset_atmosphere.wind import SteadyWind
from upset_common.frames import euler_dcm, rotate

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


class AtmosphereModel:
    """Evaluate air data and wind at a position; advance the turbulence in time."""

    def __init__(self, settings: AtmosphereSettings) -> None:
        self.settings = settings
        self.turbulence = Turbulence(settings.turbulence)
        self.microburst = Microburst(settings.microburst)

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
        self.turbulence.advance(time, dt, airspeed, -pos_down)

    def evaluate(self, pos_north: float, pos_east: float, pos_down: float,
                 phi: float, theta: float, psi: float, airspeed: float = 0.0) -> EnvironmentOutputs:
        """All outputs at a position [m, NED] and attitude [rad]."""
        s = self.settings
        out_of_range = 0
        h_geo = geopotential_height(-pos_down + s.field_elevation)
        if not ISA_H_MIN <= h_geo <= ISA_H_MAX:
            if s.altitude_policy == POLICY_ERROR:
                raise AtmosphereRangeError(
                    f"altitude -pos_down + field_elevation = {-pos_down + s.field_elevation:g} m "
                    f"(geopotential {h_geo:g} m) outside the ISA range [{ISA_H_MIN:g}, {ISA_H_MAX:g}] m "
                    f"(pos_down = {pos_down:g} m)")
            h_geo = min(max(h_geo, ISA_H_MIN), ISA_H_MAX)
            out_of_range |= FLAG_ALTITUDE_CLAMPED
        air = isa_geopotential(h_geo, s.temperature_offset)

        height = -pos_down
        sn, se, sd = s.wind.wind_ned(height)
        ug, vg, wg, pg, qg, rg = self.turbulence.output(height, airspeed)
        azimuth = self.turbulence_azimuth(height, psi)
        ca, sa = math.cos(azimuth), math.sin(azimuth)
        tn, te, td = ug * ca - vg * sa, ug * sa + vg * ca, wg
        pn, pe, pd = pg * ca - qg * sa, pg * sa + qg * ca, rg
        mn, me, md = self.microburst.wind_ned(pos_north, pos_east, pos_down)
        wn, we, wd = sn + tn + mn, se + te + me, sd + td + md
        l_be = euler_dcm(phi, theta, psi)       # body axes: v_body = L_BE v_ned
        return EnvironmentOutputs(
            air.density, air.pressure, air.temperature, air.speed_of_sound,
            wn, we, wd, *rotate(l_be, wn, we, wd),
            sn, se, sd, tn, te, td, mn, me, md,
            *rotate(l_be, pn, pe, pd),
            out_of_range)

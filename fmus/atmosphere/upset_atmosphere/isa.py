# cython: annotation_typing=False
"""International Standard Atmosphere to 20 km geopotential (US 1976 / ICAO, MOTION_ENV_QLC.md 2.1).

A temperature offset ``dT`` shifts the temperature at every height while the pressure stays the
standard pressure of the geopotential height (the usual "ISA + dT" convention: pressure altitude is
unchanged, density follows from the gas law with the offset temperature).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from upset_atmosphere.constants import (
    EARTH_RADIUS,
    G0,
    GAMMA_AIR,
    ISA_H_MAX,
    ISA_H_MIN,
    ISA_LAYERS,
    P0,
    R_AIR,
)


@dataclass(frozen=True)
class IsaState:
    """Air state: temperature [K], pressure [Pa], density [kg/m3], speed of sound [m/s]."""

    temperature: float
    pressure: float
    density: float
    speed_of_sound: float


def geopotential_height(geometric_height: float) -> float:
    """Geopotential height H [m] of a geometric height z [m] above mean sea level."""
    return EARTH_RADIUS * geometric_height / (EARTH_RADIUS + geometric_height)


def _layer_base_pressures() -> tuple[float, ...]:
    pressures = [P0]
    for (h_base, t_base, lapse), (h_next, _, _) in zip(ISA_LAYERS, ISA_LAYERS[1:], strict=False):
        pressures.append(_pressure_in_layer(h_next, h_base, t_base, lapse, pressures[-1]))
    return tuple(pressures)


def _pressure_in_layer(h: float, h_base: float, t_base: float, lapse: float, p_base: float) -> float:
    if lapse == 0.0:
        return p_base * math.exp(-G0 * (h - h_base) / (R_AIR * t_base))
    temperature = t_base + lapse * (h - h_base)
    return p_base * (temperature / t_base) ** (-G0 / (lapse * R_AIR))


_BASE_PRESSURES = _layer_base_pressures()


def in_range(geopotential: float) -> bool:
    """Whether a geopotential height [m] is inside the served range [-500 m, 20 km]."""
    return ISA_H_MIN <= geopotential <= ISA_H_MAX


def isa_geopotential(h: float, temperature_offset: float = 0.0) -> IsaState:
    """ISA at geopotential height ``h`` [m] with temperature offset [K]; ValueError outside range."""
    return IsaState(*isa_values(h, temperature_offset))


def isa_values(h: float, temperature_offset: float) -> tuple[float, float, float, float]:
    """(temperature [K], pressure [Pa], density [kg/m3], speed of sound [m/s]) of
    :func:`isa_geopotential`, as plain floats; ValueError outside the range."""
    if not in_range(h):
        raise ValueError(f"geopotential height {h:g} m outside the ISA range "
                         f"[{ISA_H_MIN:g}, {ISA_H_MAX:g}] m")
    index = 0
    for i in range(len(ISA_LAYERS)):
        if h >= ISA_LAYERS[i][0]:
            index = i
    h_base, t_base, lapse = ISA_LAYERS[index]
    pressure = _pressure_in_layer(h, h_base, t_base, lapse, _BASE_PRESSURES[index])
    temperature = t_base + lapse * (h - h_base) + temperature_offset
    if temperature <= 0.0:
        raise ValueError(f"temperature {temperature:g} K is not positive (offset {temperature_offset:g} K)")
    density = pressure / (R_AIR * temperature)
    return temperature, pressure, density, math.sqrt(GAMMA_AIR * R_AIR * temperature)


def isa(geometric_altitude: float, temperature_offset: float = 0.0) -> IsaState:
    """ISA at a geometric altitude [m] above mean sea level (converted to geopotential)."""
    return isa_geopotential(geopotential_height(geometric_altitude), temperature_offset)

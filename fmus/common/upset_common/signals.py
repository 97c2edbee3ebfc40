"""The signals between the units: SI unit, physical range and start value (one source of truth).

Every facade declares an input that carries one of these signals with this unit, range and
start value (``UnitSlave.add_signal_input``), so a value one unit accepts is accepted by every
unit that reads it. docs/icd.md section "Signal ranges" lists the same table, and
tests/common/test_common_signals.py fails when the two disagree.

Start values are one flight condition, :data:`DEFAULT_FLIGHT_CONDITION`: NASA CR-2144 flight
condition 2, power approach (b747/b747_facts.json ``flight_conditions_CR2144.FC2_power_approach``:
sea level, VT 278 ft/s, alpha 5.7 deg, stabilizer -2.1 deg, flaps 20, gear up, W 564,032 lb),
flown level 300 m above a sea-level field, so every FMU runs alone from its defaults.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from upset_common.physics import DEG, FOOT, STANDARD_GRAVITY

HALF_PI = 0.5 * math.pi


@dataclass(frozen=True)
class FlightCondition:
    """A steady wings-level flight condition (SI, body/NED conventions of docs/icd.md)."""

    height: float           #: m above the field
    V_tas: float            #: m/s true airspeed
    alpha: float            #: rad angle of attack (= pitch attitude in level flight)
    stabilizer: float       #: rad, + trailing edge down
    flaps: float            #: rad
    rho: float              #: kg/m3, ISA at ``height`` above a sea-level field
    speed_of_sound: float   #: m/s, ISA at ``height``


#: CR-2144 FC2 power approach at 300 m: ISA at 300 m gives T = 286.2 K, rho = 1.19011 kg/m3,
#: a = 339.141 m/s (ICAO Doc 7488 troposphere formulas).
DEFAULT_FLIGHT_CONDITION = FlightCondition(
    height=300.0, V_tas=278.0 * FOOT, alpha=5.7 * DEG, stabilizer=-2.1 * DEG, flaps=20.0 * DEG,
    rho=1.19011, speed_of_sound=339.141)


@dataclass(frozen=True)
class Signal:
    """One interface signal: SI unit, accepted range [low, high] and start value."""

    unit: str
    low: float
    high: float
    start: float


_FC = DEFAULT_FLIGHT_CONDITION
#: Largest force per input [N] (about 400 g on the 255 t airplane, far beyond any flight load).
FORCE_LIMIT = 1e9
#: Largest moment per input [N.m].
MOMENT_LIMIT = 1e11
#: Largest wind component [m/s] (severe microbursts and turbulence stay below about 50 m/s).
WIND_LIMIT = 200.0
#: Largest specific force at the pilot station [m/s2] (about 50 g).
SPECIFIC_FORCE_LIMIT = 500.0
#: Largest body rate [rad/s].
RATE_LIMIT = 20.0


def _surface(start: float = 0.0) -> Signal:
    return Signal("rad", -HALF_PI, HALF_PI, start)


SIGNALS: dict[str, Signal] = {
    # aircraft state (eom outputs)
    "pos_north": Signal("m", -1e8, 1e8, 0.0),
    "pos_east": Signal("m", -1e8, 1e8, 0.0),
    "pos_down": Signal("m", -1e5, 1e4, -_FC.height),
    "altitude": Signal("m", -1e4, 1e5, _FC.height),
    "vel_down": Signal("m/s", -1000.0, 1000.0, 0.0),
    "V_tas": Signal("m/s", 0.0, 450.0, _FC.V_tas),
    "alpha": Signal("rad", -math.pi, math.pi, _FC.alpha),
    "beta": Signal("rad", -HALF_PI, HALF_PI, 0.0),
    "alpha_dot": Signal("rad/s", -50.0, 50.0, 0.0),
    "beta_dot": Signal("rad/s", -50.0, 50.0, 0.0),
    "p": Signal("rad/s", -RATE_LIMIT, RATE_LIMIT, 0.0),
    "q": Signal("rad/s", -RATE_LIMIT, RATE_LIMIT, 0.0),
    "r": Signal("rad/s", -RATE_LIMIT, RATE_LIMIT, 0.0),
    "phi": Signal("rad", -2 * math.pi, 2 * math.pi, 0.0),
    "theta": Signal("rad", -HALF_PI, HALF_PI, _FC.alpha),
    "psi": Signal("rad", -2 * math.pi, 2 * math.pi, 0.0),
    "gamma": Signal("rad", -HALF_PI, HALF_PI, 0.0),
    "nz": Signal("1", -50.0, 50.0, 1.0),
    "fx_pilot": Signal("m/s2", -SPECIFIC_FORCE_LIMIT, SPECIFIC_FORCE_LIMIT, 0.0),
    "fy_pilot": Signal("m/s2", -SPECIFIC_FORCE_LIMIT, SPECIFIC_FORCE_LIMIT, 0.0),
    "fz_pilot": Signal("m/s2", -SPECIFIC_FORCE_LIMIT, SPECIFIC_FORCE_LIMIT, -STANDARD_GRAVITY),
    # environment (atmosphere outputs)
    "rho": Signal("kg/m3", 0.01, 2.0, _FC.rho),
    "speed_of_sound": Signal("m/s", 200.0, 400.0, _FC.speed_of_sound),
    **{f"wind_{axis}": Signal("m/s", -WIND_LIMIT, WIND_LIMIT, 0.0) for axis in ("north", "east", "down")},
    # forces and moments into the eom (aero and propulsion outputs, body axes about the CG)
    **{f"{source}_f{axis}": Signal("N", -FORCE_LIMIT, FORCE_LIMIT, 0.0)
       for source in ("aero", "prop") for axis in "xyz"},
    **{f"{source}_m{axis}": Signal("N.m", -MOMENT_LIMIT, MOMENT_LIMIT, 0.0)
       for source in ("aero", "prop") for axis in "xyz"},
    # surface positions (controls outputs)
    "elevator": _surface(),
    "stabilizer": _surface(_FC.stabilizer),
    **{f"aileron_{side}_{part}": _surface()
       for side in ("left", "right") for part in ("inboard", "outboard")},
    **{f"spoiler_{n}": _surface() for n in range(1, 13)},
    "rudder": _surface(),
    "flaps": _surface(_FC.flaps),
    "gear": Signal("1", 0.0, 1.0, 0.0),
    # pilot controls (pilot outputs)
    "column": Signal("1", -1.0, 1.0, 0.0),
    "wheel": Signal("1", -1.0, 1.0, 0.0),
    "pedal": Signal("1", -1.0, 1.0, 0.0),
    "stab_trim_cmd": Signal("1", -1.0, 1.0, 0.0),
    "speedbrake_handle": Signal("1", 0.0, 1.0, 0.0),
    "flap_lever": Signal("rad", 0.0, 30.0 * DEG * (1 + 1e-9), _FC.flaps),
    "gear_lever": Signal("1", 0.0, 1.0, 0.0),
    **{f"throttle_{n}": Signal("1", 0.0, 1.0, 0.0) for n in range(1, 5)},
}

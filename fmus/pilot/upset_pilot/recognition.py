"""Upset recognition from the aircraft state.

Thresholds follow the FAA / Airplane Upset Recovery Training Aid definition of an
upset (pitch > 25 deg nose up, pitch > 10 deg nose down, bank > 45 deg) and the
stall warning (stick-shaker angle of attack). Windshear is recognised near the
ground from a large sink rate together with a loss of airspeed, or (FAA Windshear
Training Aid recognition criteria: vertical speed 500 ft/min off the normal
approach, 15 kt airspeed either way) from a sink rate that much beyond the
approach's own or an airspeed gain above the reference (the values are parameters
of :class:`Thresholds`; these two criteria are off by default).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, fields

from upset_common.settings import setting
from upset_pilot.laws import DEG, RHO_SL


class Upset(enum.IntEnum):
    """Kinds of upset, in order of recovery priority (a stall is recovered first)."""

    NONE = 0
    STALL = 1
    WINDSHEAR = 2
    NOSE_HIGH = 3
    NOSE_LOW_HIGH_BANK = 4
    YAW_ROLL_DIVERGENCE = 5


@dataclass(frozen=True)
class Thresholds:
    """Recognition limits (SI)."""

    stick_shaker_alpha: float = setting(15.0 * DEG, "stick-shaker angle of attack", "rad", 5 * DEG, 40 * DEG)
    pitch_up: float = setting(25.0 * DEG, "upset: pitch above this (AURTA nose high)", "rad", 0.0, 90 * DEG)
    pitch_down: float = setting(-10.0 * DEG, "upset: pitch below this (AURTA nose low)", "rad",
                                -90 * DEG, 0.0)
    bank: float = setting(45.0 * DEG, "upset: bank beyond this (AURTA high bank)", "rad", 0.0, math.pi)
    #: about 1200 ft/min
    windshear_sink_rate: float = setting(6.0, "windshear: sink rate beyond this with an airspeed loss", "m/s",
                                         0.0, 100.0)
    #: about 1500 ft
    windshear_max_altitude: float = setting(450.0, "windshear recognised below this height", "m", 0.0, 5000.0)
    #: 7.5 m/s is about 15 kt
    windshear_airspeed_loss: float = setting(7.5, "windshear: airspeed loss below the reference speed",
                                             "m/s", 0.0, 50.0)
    #: 2.54 m/s = 500 ft/min; the default 1000 m/s leaves the criterion off
    windshear_sink_deviation: float = setting(
        1000.0, "windshear: sink rate beyond the approach's (1000 = criterion off)", "m/s", 0.0, 1000.0)
    #: 7.5 m/s is about 15 kt; the default 1000 m/s leaves the criterion off
    windshear_airspeed_gain: float = setting(
        1000.0, "windshear: airspeed gain above the reference speed (1000 = criterion off)", "m/s",
        0.0, 1000.0)
    yaw_rate: float = setting(5.0 * DEG, "rudder-type upset: yaw rate beyond this with sideslip and bank",
                              "rad/s", 0.0, 45 * DEG)
    sideslip: float = setting(6.0 * DEG, "rudder-type upset: sideslip beyond this", "rad", 0.0, 45 * DEG)


@dataclass(frozen=True)
class AircraftState:
    """What the pilot reads from the instruments (SI, body/NED conventions of docs/icd.md)."""

    alpha: float
    beta: float
    V_tas: float
    p: float
    q: float
    r: float
    phi: float
    theta: float
    gamma: float
    nz: float
    altitude: float
    vel_down: float
    rho: float = RHO_SL             # air density [kg/m3], for the equivalent airspeed

    @property
    def V_eas(self) -> float:
        """Equivalent airspeed [m/s] (what the airspeed indicator shows, compressibility aside)."""
        return self.V_tas * math.sqrt(self.rho / RHO_SL)

    @classmethod
    def from_values(cls, values: tuple) -> AircraftState:
        """The state of its field values in declaration order (:data:`AIRCRAFT_STATE_FIELDS`), built
        without the frozen dataclass's one ``object.__setattr__`` per field: the instance dictionary
        is filled at once (the per-step path of the pilot's facade)."""
        state = object.__new__(cls)
        state.__dict__.update(zip(AIRCRAFT_STATE_FIELDS, values, strict=True))
        return state


#: The fields of :class:`AircraftState` in declaration order.
AIRCRAFT_STATE_FIELDS: tuple[str, ...] = tuple(item.name for item in fields(AircraftState))


def classify_upset(state: AircraftState, reference_airspeed: float,
                   limits: Thresholds = Thresholds(), approach_sink_rate: float = 0.0) -> Upset:
    """The most urgent upset the state shows (thresholds of :class:`Thresholds`).

    ``approach_sink_rate`` [m/s, down positive]: the sink rate of the approach being flown, from
    which ``limits.windshear_sink_deviation`` is measured.
    """
    if state.alpha > limits.stick_shaker_alpha:
        return Upset.STALL
    near_ground = state.altitude < limits.windshear_max_altitude
    sinking = state.vel_down > limits.windshear_sink_rate
    slow = state.V_tas < reference_airspeed - limits.windshear_airspeed_loss
    sinking_off_path = state.vel_down > approach_sink_rate + limits.windshear_sink_deviation
    fast = state.V_tas > reference_airspeed + limits.windshear_airspeed_gain
    if near_ground and ((sinking and slow) or sinking_off_path or fast) and abs(state.phi) < limits.bank:
        return Upset.WINDSHEAR
    yawing = abs(state.beta) > limits.sideslip and abs(state.r) > limits.yaw_rate
    if yawing and abs(state.phi) > limits.bank / 2:
        return Upset.YAW_ROLL_DIVERGENCE
    if abs(state.phi) > limits.bank or state.theta < limits.pitch_down:
        return Upset.NOSE_LOW_HIGH_BANK
    if state.theta > limits.pitch_up:
        return Upset.NOSE_HIGH
    return Upset.NONE

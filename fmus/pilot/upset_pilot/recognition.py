# cython: annotation_typing=False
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
from dataclasses import dataclass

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


#: the :class:`Upset` values as plain ints (C ints of the compiled module, recognition.pxd)
_NONE, _STALL, _WINDSHEAR = int(Upset.NONE), int(Upset.STALL), int(Upset.WINDSHEAR)
_NOSE_HIGH, _NOSE_LOW_HIGH_BANK = int(Upset.NOSE_HIGH), int(Upset.NOSE_LOW_HIGH_BANK)
_YAW_ROLL_DIVERGENCE = int(Upset.YAW_ROLL_DIVERGENCE)
#: the EAS reference density [kg/m3] (a C double of the compiled module)
_RHO_SL = RHO_SL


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
        return equivalent_airspeed(self.V_tas, self.rho)


def classify_upset(state: AircraftState, reference_airspeed: float,
                   limits: Thresholds = Thresholds(), approach_sink_rate: float = 0.0) -> Upset:
    """The most urgent upset the state shows (thresholds of :class:`Thresholds`).

    ``approach_sink_rate`` [m/s, down positive]: the sink rate of the approach being flown, from
    which ``limits.windshear_sink_deviation`` is measured.
    """
    return Upset(classify(state.alpha, state.beta, state.V_tas, state.r, state.phi, state.theta,
                          state.altitude, state.vel_down, reference_airspeed, approach_sink_rate,
                          limits.stick_shaker_alpha, limits.windshear_max_altitude,
                          limits.windshear_sink_rate, limits.windshear_airspeed_loss,
                          limits.windshear_sink_deviation, limits.windshear_airspeed_gain, limits.sideslip,
                          limits.yaw_rate, limits.bank, limits.pitch_down, limits.pitch_up))


def classify(alpha: float, beta: float, V_tas: float, r: float, phi: float, theta: float, altitude: float,
             vel_down: float, reference_airspeed: float, approach_sink_rate: float, stick_shaker_alpha: float,
             windshear_max_altitude: float, windshear_sink_rate: float, windshear_airspeed_loss: float,
             windshear_sink_deviation: float, windshear_airspeed_gain: float, sideslip: float,
             yaw_rate: float, bank: float, pitch_down: float, pitch_up: float) -> int:
    """:func:`classify_upset` of plain floats: the state's readings and the :class:`Thresholds`
    fields of the same names one by one; the :class:`Upset` value as an int."""
    if alpha > stick_shaker_alpha:
        return _STALL
    near_ground = altitude < windshear_max_altitude
    sinking = vel_down > windshear_sink_rate
    slow = V_tas < reference_airspeed - windshear_airspeed_loss
    sinking_off_path = vel_down > approach_sink_rate + windshear_sink_deviation
    fast = V_tas > reference_airspeed + windshear_airspeed_gain
    if near_ground and ((sinking and slow) or sinking_off_path or fast) and abs(phi) < bank:
        return _WINDSHEAR
    yawing = abs(beta) > sideslip and abs(r) > yaw_rate
    if yawing and abs(phi) > bank / 2:
        return _YAW_ROLL_DIVERGENCE
    if abs(phi) > bank or theta < pitch_down:
        return _NOSE_LOW_HIGH_BANK
    if theta > pitch_up:
        return _NOSE_HIGH
    return _NONE


def equivalent_airspeed(V_tas: float, rho: float) -> float:
    """Equivalent airspeed [m/s] of the true airspeed ``V_tas`` [m/s] at the air density ``rho``
    [kg/m3] (what the airspeed indicator shows, compressibility aside)."""
    return V_tas * math.sqrt(rho / _RHO_SL)

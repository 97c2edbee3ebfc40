# cython: annotation_typing=False
"""Control laws of the recovery pilot: rate-command loops with target and limit selection.

The column closes a pitch-rate loop whose command comes from the phase's target
(pitch attitude, angle of attack or load factor) and is bounded by the pilot's
limits (angle of attack below the stick shaker to avoid a secondary stall, load
factor within ``[nz_min, nz_max]``). The wheel closes a roll-rate loop toward
wings level, always rolling the shortest way. With the true airspeed given, the
load-factor and alpha limits include the pitch rate of the flight path itself
(g (nz - 1) / V, wings level), so a pull can be held at the limits rather than
stopping short of them. Signs follow docs/icd.md: column
+1 = full aft (nose up), wheel +1 = right roll, pedal +1 = nose right.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from upset_common.physics import DEG  # noqa: F401 (re-exported)
from upset_common.physics import ISA_SEA_LEVEL_DENSITY as RHO_SL  # noqa: F401 (EAS reference, kg/m3)
from upset_common.physics import STANDARD_GRAVITY as G0  # noqa: F401 (re-exported)

#: the airspeed of the limits without a flight-path rate term [m/s] (the alpha and nz bounds plain)
NO_AIRSPEED = float("inf")
#: standard gravity [m/s2] as the compiled module's C double (laws.pxd)
_GRAVITY = G0


def clamp(x: float, low: float, high: float) -> float:
    """x limited to [low, high]."""
    return low if x < low else high if x > high else x


def wrap_angle(angle: float) -> float:
    """Angle wrapped to (-pi, pi] rad."""
    return math.atan2(math.sin(angle), math.cos(angle))


class PiLoop:
    """PI controller on a rate error with output limits and conditional-integration anti-windup."""

    def __init__(self, kp: float, ki: float, low: float = -1.0, high: float = 1.0,
                 integral: float = 0.0) -> None:
        self.kp = kp
        self.ki = ki
        self.low = low
        self.high = high
        self.integral = integral

    def __repr__(self) -> str:
        return (f"PiLoop(kp={self.kp!r}, ki={self.ki!r}, low={self.low!r}, high={self.high!r}, "
                f"integral={self.integral!r})")

    def hold(self, output: float) -> None:
        """Bumpless transfer: the next output starts from ``output``."""
        self.integral = output

    def update(self, error: float, dt: float) -> float:
        """Output for the rate error (command minus measured) over a step ``dt`` [s]."""
        raw = self.kp * error + self.integral
        saturated_high = raw >= self.high and error > 0
        saturated_low = raw <= self.low and error < 0
        if not (saturated_high or saturated_low):
            self.integral += self.ki * error * dt
            self.integral = clamp(self.integral, self.low, self.high)
        return clamp(self.kp * error + self.integral, self.low, self.high)


@dataclass(frozen=True)
class LawGains:
    """Gains and limits of the recovery control laws (SI; rad, rad/s)."""

    pitch_to_rate: float = 0.8          # q command per rad of pitch-attitude error [1/s]
    alpha_to_rate: float = 1.0          # q command per rad of alpha error [1/s]
    nz_to_rate: float = 0.12            # q command per g of load-factor error [rad/s]
    max_pitch_rate: float = 5.0 * DEG   # |q| command limit at aggressiveness 1
    max_pullout_rate: float = 10.0 * DEG  # |q| command limit pulling out of a nose-low attitude
    column_kp: float = 4.0              # column per rad/s of pitch-rate error
    column_ki: float = 3.0              # column per rad of integrated pitch-rate error
    bank_to_rate: float = 0.6           # p command per rad of bank error [1/s]
    max_roll_rate: float = 20.0 * DEG   # |p| command limit at aggressiveness 1 (thesis 4.3: up to 26)
    wheel_kp: float = 3.0               # wheel per rad/s of roll-rate error
    wheel_ki: float = 2.0
    sideslip_to_pedal: float = 3.0      # pedal per rad of sideslip
    speed_to_throttle: float = 0.04     # throttle per m/s of airspeed error
    gamma_to_rate: float = 0.5          # q command per rad of flight-path-angle error [1/s]
    max_approach_rate: float = 3.0 * DEG  # |q| command limit of the approach (autopilot) hold


def pitch_rate_command(theta_target: float, theta: float, alpha: float, nz: float, *,
                       alpha_limit: float, nz_max: float, nz_min: float, gains: LawGains,
                       aggressiveness: float, V_tas: float = NO_AIRSPEED,
                       max_rate: float | None = None) -> float:
    """Pitch-rate command [rad/s] toward a pitch attitude, bounded by the alpha and nz limits.

    ``max_rate`` [rad/s] replaces ``gains.max_pitch_rate`` (both scaled by ``aggressiveness``).
    """
    q_max = (gains.max_pitch_rate if max_rate is None else max_rate) * aggressiveness
    return pitch_rate(theta_target, theta, alpha, nz, alpha_limit, nz_max, nz_min, gains.pitch_to_rate,
                      gains.alpha_to_rate, gains.nz_to_rate, q_max, V_tas)


def pitch_rate(theta_target: float, theta: float, alpha: float, nz: float, alpha_limit: float,
               nz_max: float, nz_min: float, pitch_to_rate: float, alpha_to_rate: float, nz_to_rate: float,
               q_max: float, V_tas: float) -> float:
    """:func:`pitch_rate_command` of plain floats: the gains given one by one, ``q_max`` [rad/s]
    the rate limit (scaled by the aggressiveness), ``V_tas`` [m/s] (:data:`NO_AIRSPEED`: none)."""
    q_cmd = clamp(pitch_to_rate * (theta_target - theta), -q_max, q_max)
    return bounded_rate(q_cmd, alpha, nz, alpha_limit, nz_max, nz_min, alpha_to_rate, nz_to_rate, V_tas)


def bounded_by_limits(q_cmd: float, alpha: float, nz: float, *, alpha_limit: float,
                      nz_max: float, nz_min: float, gains: LawGains, V_tas: float = NO_AIRSPEED) -> float:
    """Apply the angle-of-attack ceiling and the load-factor band to a pitch-rate command.

    With ``V_tas`` [m/s]: the alpha ceiling allows the flight-path rate g (nz - 1) / V on top of
    the alpha error (alpha stays put when q equals it) and the load-factor band is centred on the
    steady pull-up rates g (nz_max - 1) / V and g (nz_min - 1) / V. Without it (infinite speed)
    the limits are plain proportional bounds.
    """
    return bounded_rate(q_cmd, alpha, nz, alpha_limit, nz_max, nz_min, gains.alpha_to_rate, gains.nz_to_rate,
                        V_tas)


def bounded_rate(q_cmd: float, alpha: float, nz: float, alpha_limit: float, nz_max: float, nz_min: float,
                 alpha_to_rate: float, nz_to_rate: float, V_tas: float) -> float:
    """:func:`bounded_by_limits` of plain floats (the gains given one by one; ``V_tas`` [m/s],
    :data:`NO_AIRSPEED`: none)."""
    g_over_v = _GRAVITY / V_tas if V_tas > 1.0 else 0.0
    q_cmd = min(q_cmd, g_over_v * (nz - 1.0) + alpha_to_rate * (alpha_limit - alpha))
    q_cmd = min(q_cmd, g_over_v * (nz_max - 1.0) + nz_to_rate * (nz_max - nz))
    return max(q_cmd, g_over_v * (nz_min - 1.0) + nz_to_rate * (nz_min - nz))


def roll_rate_command(phi: float, gains: LawGains, aggressiveness: float, phi_target: float = 0.0) -> float:
    """Roll-rate command [rad/s] toward ``phi_target`` the shortest way round."""
    return roll_rate(phi, gains.bank_to_rate, gains.max_roll_rate * aggressiveness, phi_target)


def roll_rate(phi: float, bank_to_rate: float, p_max: float, phi_target: float) -> float:
    """:func:`roll_rate_command` of plain floats: ``p_max`` [rad/s] the rate limit (scaled by the
    aggressiveness)."""
    return clamp(bank_to_rate * wrap_angle(phi_target - phi), -p_max, p_max)


def speed_throttle(reference_airspeed: float, V_tas: float, base_throttle: float, gains: LawGains) -> float:
    """Throttle for an airspeed target: the trim setting plus a proportional correction."""
    return throttle_for_speed(reference_airspeed, V_tas, base_throttle, gains.speed_to_throttle)


def throttle_for_speed(reference_airspeed: float, V_tas: float, base_throttle: float,
                       speed_to_throttle: float) -> float:
    """:func:`speed_throttle` of plain floats (``speed_to_throttle`` [1/(m/s)])."""
    return clamp(base_throttle + speed_to_throttle * (reference_airspeed - V_tas), 0.0, 1.0)


def flight_path_rate_command(gamma_target: float, gamma: float, alpha: float, nz: float, *,
                             alpha_limit: float, nz_max: float, nz_min: float, gains: LawGains,
                             V_tas: float = NO_AIRSPEED) -> float:
    """Pitch-rate command [rad/s] holding the (inertial) flight-path angle ``gamma_target`` [rad].

    An autopilot's glide-path hold: proportional on the flight-path error, limited to
    ``gains.max_approach_rate`` and bounded by the alpha and load-factor limits.
    """
    return flight_path_rate(gamma_target, gamma, alpha, nz, alpha_limit, nz_max, nz_min, gains.gamma_to_rate,
                            gains.alpha_to_rate, gains.nz_to_rate, gains.max_approach_rate, V_tas)


def flight_path_rate(gamma_target: float, gamma: float, alpha: float, nz: float, alpha_limit: float,
                     nz_max: float, nz_min: float, gamma_to_rate: float, alpha_to_rate: float,
                     nz_to_rate: float, q_max: float, V_tas: float) -> float:
    """:func:`flight_path_rate_command` of plain floats (the gains given one by one, ``q_max``
    [rad/s] the approach's rate limit)."""
    q_cmd = clamp(gamma_to_rate * (gamma_target - gamma), -q_max, q_max)
    return bounded_rate(q_cmd, alpha, nz, alpha_limit, nz_max, nz_min, alpha_to_rate, nz_to_rate, V_tas)


def wing_leveler_wheel(phi: float, p: float, integral: float, dt: float, *, bank_gain: float,
                       roll_rate_gain: float, integral_gain: float, authority: float,
                       trim_wheel: float) -> tuple[float, float]:
    """Wheel [-1, 1] of an autopilot roll channel holding the wings level, and its new integral.

    ``wheel = trim - bank_gain phi - roll_rate_gain p + integral`` (phi [rad], p [rad/s], body
    axes; wheel +1 rolls right), the integral accumulating ``-integral_gain phi dt`` so that a
    steady rolling moment is held with zero bank. The wheel is limited to ``trim +- authority``
    (the autopilot's aileron authority); the integral stops while the wheel is at a limit and the
    bank would drive it further (anti-windup).
    """
    low, high = trim_wheel - authority, trim_wheel + authority
    raw = trim_wheel - bank_gain * phi - roll_rate_gain * p + integral
    wheel = clamp(raw, low, high)
    rate = -integral_gain * phi
    winding_up = (raw >= high and rate > 0.0) or (raw <= low and rate < 0.0)
    if not winding_up:
        integral = clamp(integral + rate * dt, -authority, authority)
    return wheel, integral

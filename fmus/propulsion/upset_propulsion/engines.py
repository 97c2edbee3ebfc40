"""Four JT9D engines: throttle -> thrust with spool lag and lapse, forces and moments at the CG.

Per engine i (1 = left outboard .. 4 = right outboard, docs/icd.md):

* power setting command  c_i = idle + (1 - idle) * throttle_i  (0 for a failed engine);
* spool state  s_i  follows c_i with a first-order lag, time constant ``spool_up`` when
  rising and ``spool_down`` when falling, integrated exactly over a step with the
  command held (zero-order hold): s(t+h) = c + (s(t) - c) exp(-h / tau);
* thrust  T_i = s_i * T_rated * r * lapse(M, rho, a)  (:mod:`.lapse`: Mattingly at low Mach, the
  JT9D deck at cruise Mach),
  r the fraction of the take-off rating that the selected ``thrust_rating`` gives at full
  throttle (take-off 1, max-continuous 0.871, max-cruise 0.80: constants.RATING_FRACTIONS).

A failed engine (fuel cut / flame-out) commands zero: it spins down with the
spool-down lag from its failure time (``engine_failure_time``, or the step at which its flag
is raised during a run) and then gives zero thrust (windmilling drag is not modelled).
An engine failed from the start has zero thrust from the start.

Thrust acts along the thrust line, inclined ``thrust_line_angle``
nose-up to the body x axis: F_i = T_i (cos e, 0, -sin e) in body axes. Moments about
the CG are r_i x F_i with r_i the engine position from the CG (body axes, m):

    L = -sum y_i T_i sin e,   M = sum T_i (z_i cos e + x_i sin e),   N = -sum y_i T_i cos e
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from upset_common.settings import setting

from .constants import (
    DEG,
    IDLE_THRUST_FRACTION,
    N_ENGINES,
    RATED_THRUST_N,
    RATING_FRACTIONS,
    SPOOL_DOWN_TIME_CONSTANT,
    SPOOL_UP_TIME_CONSTANT,
    THROTTLE_RATIO,
    THRUST_LINE_ANGLE_DEG,
    default_engine_positions_m,
)
from .lapse import thrust_lapse

#: The inputs ``PropulsionModel.step_from`` reads and the outputs it writes (ICD names).
INPUT_NAMES = tuple(f"throttle_{n}" for n in range(1, N_ENGINES + 1)) + ("V_tas", "rho", "speed_of_sound")
OUTPUT_NAMES = tuple(f"thrust_{n}" for n in range(1, N_ENGINES + 1)) + ("fx", "fy", "fz", "mx", "my", "mz")


@dataclass
class PropulsionParameters:
    """Everything that defines the engine installation (SI units, angles in rad)."""

    rated_thrust: float = setting(
        RATED_THRUST_N, "sea-level static take-off thrust per engine (JT9D-7, TCDS E20EA)", "N", 1.0, 1.0e6)
    thrust_rating: str = setting(
        "takeoff", "rating reached at full throttle: takeoff, max_continuous or max_cruise")
    idle_fraction: float = setting(
        IDLE_THRUST_FRACTION, "idle thrust as a fraction of the lapsed maximum", "1", 0.0, 0.5)
    throttle_ratio: float = setting(THROTTLE_RATIO, "Mattingly throttle ratio TR of the low-Mach lapse", "1",
                                    0.5, 1.5)
    spool_time_constant: float = setting(SPOOL_UP_TIME_CONSTANT, "first-order spool-up time constant", "s",
                                         0.01, 60.0)
    spool_down_time_constant: float = setting(
        SPOOL_DOWN_TIME_CONSTANT, "first-order spool-down time constant", "s", 0.01, 60.0)
    thrust_line_angle: float = setting(THRUST_LINE_ANGLE_DEG * DEG,
                                       "thrust-line inclination to the body x axis, positive nose up", "rad",
                                       -10 * DEG, 10 * DEG)
    positions: tuple[tuple[float, float, float], ...] = field(default_factory=default_engine_positions_m)
    failed: tuple[bool, ...] = (False,) * N_ENGINES
    engine_failure_time: float = setting(
        0.0, "time the engines flagged engine_failed_n fail (0: failed from the start)", "s", 0.0, 1.0e6)

    def validate(self) -> None:
        """Raise ValueError naming the parameter when a value is not physical."""
        checks = {
            "rated_thrust": self.rated_thrust > 0.0,
            "idle_fraction": 0.0 <= self.idle_fraction < 1.0,
            "spool_time_constant": self.spool_time_constant > 0.0,
            "spool_down_time_constant": self.spool_down_time_constant > 0.0,
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"parameter '{name}' = {getattr(self, name)} "
                                 "is not physical")
        if self.thrust_rating not in RATING_FRACTIONS:
            raise ValueError(f"parameter 'thrust_rating' = '{self.thrust_rating}' is not one of "
                             f"{', '.join(RATING_FRACTIONS)}")
        if len(self.positions) != N_ENGINES or len(self.failed) != N_ENGINES:
            raise ValueError(f"need {N_ENGINES} engine positions and failure flags")


@dataclass
class PropulsionOutputs:
    """Thrust per engine [N] and total force [N] / moment [N.m] about the CG in body axes."""

    thrust: np.ndarray
    force: np.ndarray
    moment: np.ndarray


def thrust_direction(thrust_line_angle: float) -> np.ndarray:
    """Unit thrust vector in body axes for a thrust line inclined nose-up by the angle [rad]."""
    return np.array([math.cos(thrust_line_angle), 0.0, -math.sin(thrust_line_angle)])


def forces_and_moments(thrust: np.ndarray, positions: np.ndarray,
                       thrust_line_angle: float) -> tuple[np.ndarray, np.ndarray]:
    """Sum of T_i * e and r_i x (T_i * e) over the engines (body axes, about the CG)."""
    direction = thrust_direction(thrust_line_angle)
    engine_forces = np.outer(thrust, direction)
    return engine_forces.sum(axis=0), np.cross(positions, engine_forces).sum(axis=0)


def lag_update(state: float, command: float, dt: float, tau_up: float, tau_down: float) -> float:
    """Exact first-order lag over dt with the command held; tau_up when rising, tau_down falling."""
    tau = tau_up if command > state else tau_down
    return command + (state - command) * math.exp(-dt / tau)


class PropulsionModel:
    """State and step of the four-engine installation (plain Python, no FMI).

    The per-step path is float math over the four engines (no numpy: for four values
    the array calls cost more than the arithmetic); :meth:`outputs` returns arrays.
    """

    def __init__(self, parameters: PropulsionParameters | None = None) -> None:
        self.parameters = parameters or PropulsionParameters()
        self.parameters.validate()
        self._positions = np.array(self.parameters.positions, dtype=float)
        self._position_floats = tuple(tuple(float(c) for c in r) for r in self.parameters.positions)
        #: Sea-level static thrust per engine at full throttle in the selected rating [N].
        rating = RATING_FRACTIONS[self.parameters.thrust_rating]
        self._full_throttle_sls = self.parameters.rated_thrust * rating
        #: Spool state per engine (fraction of the lapsed maximum thrust), floats.
        self.spool: list[float] = [0.0] * N_ENGINES

    def set_failed(self, failed) -> None:
        """Update the failure flags (engines 1..4) between steps, e.g. from a tunable parameter."""
        if len(failed) != N_ENGINES:
            raise ValueError(f"need {N_ENGINES} engine failure flags")
        self.parameters.failed = tuple(bool(flag) for flag in failed)

    def failed_at(self, time: float) -> list[bool]:
        """Which engines are failed at this time [s]."""
        active = time >= self.parameters.engine_failure_time - 1e-12
        return [bool(flag) and active for flag in self.parameters.failed]

    def commanded_setting(self, throttles, time: float) -> np.ndarray:
        """Power-setting command per engine (fraction of lapsed max thrust)."""
        return np.array(self._commands(throttles, time))

    def _commands(self, throttles, time: float) -> list[float]:
        idle = self.parameters.idle_fraction
        failed = self.failed_at(time)
        return [0.0 if failed[i] else idle + (1.0 - idle) * float(throttles[i]) for i in range(N_ENGINES)]

    def initialize(self, throttles, time: float = 0.0) -> None:
        """Start each spool in equilibrium with its throttle (a trimmed start has no transient)."""
        self.spool = self._commands(throttles, time)

    def step(self, time: float, dt: float, throttles) -> None:
        """Advance the spool states from time to time + dt with the throttles held."""
        command = self._commands(throttles, time)
        p = self.parameters
        up, down = p.spool_time_constant, p.spool_down_time_constant
        spool = self.spool
        self.spool = [lag_update(spool[i], command[i], dt, up, down) for i in range(N_ENGINES)]

    def step_from(self, time: float, dt: float, values: dict) -> None:
        """:meth:`step` and :meth:`output_values` over the dict ``values``: the inputs read from it
        and the outputs written into it by their ICD names (:data:`INPUT_NAMES`,
        :data:`OUTPUT_NAMES`)."""
        self.step(time, dt, (values["throttle_1"], values["throttle_2"], values["throttle_3"],
                             values["throttle_4"]))
        self.write_outputs(values)

    def write_outputs(self, values: dict) -> None:
        """:meth:`output_values` at the flight condition in ``values`` (V_tas, rho,
        speed_of_sound), written into it: thrust_1..4 [N], fx, fy, fz [N], mx, my, mz [N.m]."""
        thrust, forces = self.output_values(values["V_tas"], values["rho"], values["speed_of_sound"])
        values["thrust_1"] = thrust[0]
        values["thrust_2"] = thrust[1]
        values["thrust_3"] = thrust[2]
        values["thrust_4"] = thrust[3]
        values["fx"] = forces[0]
        values["fy"] = forces[1]
        values["fz"] = forces[2]
        values["mx"] = forces[3]
        values["my"] = forces[4]
        values["mz"] = forces[5]

    def output_values(self, V_tas: float, rho: float,
                      speed_of_sound: float) -> tuple[list[float], tuple[float, ...]]:
        """(thrust per engine [N], (fx, fy, fz [N], mx, my, mz [N.m])) body axes about the CG.

        The same arithmetic as :func:`forces_and_moments` (numpy's outer product, cross
        product and row sums, in the same order), in floats.
        """
        p = self.parameters
        lapse = thrust_lapse(V_tas / speed_of_sound, rho, speed_of_sound, p.throttle_ratio)
        available = self._full_throttle_sls * lapse
        thrust = [s * available for s in self.spool]
        ex, ey, ez = math.cos(p.thrust_line_angle), 0.0, -math.sin(p.thrust_line_angle)
        fx = fy = fz = mx = my = mz = 0.0
        for i, (x, y, z) in enumerate(self._position_floats):
            t = thrust[i]
            gx, gy, gz = t * ex, t * ey, t * ez
            if i == 0:
                fx, fy, fz = gx, gy, gz
                mx, my, mz = y * gz - z * gy, z * gx - x * gz, x * gy - y * gx
            else:
                fx, fy, fz = fx + gx, fy + gy, fz + gz
                mx, my, mz = mx + (y * gz - z * gy), my + (z * gx - x * gz), mz + (x * gy - y * gx)
        return thrust, (fx, fy, fz, mx, my, mz)

    def outputs(self, V_tas: float, rho: float, speed_of_sound: float) -> PropulsionOutputs:
        """Thrust and CG forces/moments for the current spool states and flight condition."""
        thrust, fm = self.output_values(V_tas, rho, speed_of_sound)
        return PropulsionOutputs(np.array(thrust), np.array(fm[:3]), np.array(fm[3:]))

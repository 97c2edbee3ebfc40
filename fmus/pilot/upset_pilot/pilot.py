# cython: annotation_typing=False
"""The recovery pilot: scripted entry, recognition, reaction delay, recovery phases.

Recovery techniques (SCENARIOS.md section 1.2):

* stall (FAA AC 120-109): push to unload until the stall warning stops (never pull
  while the angle of attack, led by its rate, is above the stall warning), trim
  nose down while the stall warning is on,
  briefly reduce thrust on the under-wing engines (not below the windshear
  recognition height), wings level, then recover the
  flight path within the alpha limit (no secondary stall) at climb thrust
  (``climb_throttle``, less when fast), as in a go-around;
* nose high (AURTA 2.6.3.2): nose-down pitch rate, reduce thrust, then level;
* nose low / high bank (AURTA 2.6.3.4): unload, roll the shortest way to wings
  level, then pull within the load-factor limit (nose low, the pull starts within
  60 deg of wings level); thrust and drag adjusted: idle when fast, speed brakes
  out while nose low above ``speedbrake_airspeed`` (EAS, near VMO) and in again
  10 m/s below it, once the nose is above the horizon in the roll-out, or, after
  the pull-out, once the load factor is below ``speedbrake_retract_nz``;
* yaw/roll divergence (rudder hardover, thesis scenario 4): as nose-low/high
  bank, plus asymmetric thrust once full wheel cannot stop the roll (thesis 4.1:
  below the crossover speed); while full wheel is held and the bank still grows
  the pilot unloads to ``unload_nz`` for roll authority (thesis 4.3, fig 4.4
  example 1); once used, the thrust differential follows the wheel for the rest
  of the flight (the rudder stays jammed);
* windshear: maximum thrust, wings level, pitch toward 15 deg, hold near the
  stick shaker.

Approach mode (``approach_mode``, off by default): until an upset is acted on, the
column holds the flight-path angle ``approach_flight_path`` and the throttle the
reference airspeed, as an autopilot / autothrottle ILS approach does (also over a
scripted part, whose column and throttle it replaces); with ``approach_flight_path`` 0 it holds
level flight, the pitch and autothrottle channels of a cruise autopilot.

Wing-leveler mode (``wing_leveler_mode``, off by default): an autopilot roll channel holds the
wings level with the wheel (aileron) only, never the rudder, within ``wing_leveler_authority`` of
the trimmed wheel (:func:`upset_pilot.laws.wing_leveler_wheel`; it replaces a scripted wheel and the
approach mode's). It disconnects once its wheel has been at the authority limit for
``wing_leveler_disconnect_delay`` s, or at ``wing_leveler_disconnect_time``; a disconnect ends the
approach mode too (the whole autopilot), the wheel returns to its trimmed position and the column
and throttles stay where they were. An upset acted on (a recovery phase) ends it as well.

Trim: the pilot trims to relieve the column force, as a pilot does: while the
column is held forward of the trimmed column by more than ``trim_relief_column``
(stall, nose-high, pull-out and stabilised phases) the stabilizer is trimmed nose
down, and, once stabilised, nose up when the column is held aft by as much. The
trim stops when the column is back within half that band. In a stall the pilot
also trims nose down while the stabilizer reading is nose-up of
``stab_recovery_target``.
"""

from __future__ import annotations

import enum
import math
import operator
from dataclasses import dataclass, field

from upset_common.settings import setting
from upset_common.signals import DEFAULT_FLIGHT_CONDITION
from upset_pilot.laws import (
    DEG,
    G0,
    NO_AIRSPEED,
    LawGains,
    PiLoop,
    bounded_rate,
    clamp,
    flight_path_rate,
    pitch_rate,
    roll_rate,
    throttle_for_speed,
    wing_leveler_wheel,
)
from upset_pilot.recognition import AircraftState, Thresholds, Upset, classify, equivalent_airspeed
from upset_pilot.script import ControlScript, TimeTable


class Phase(enum.IntEnum):
    """What the pilot is doing (the ``phase`` output)."""

    SCRIPT = 0
    MONITOR = 1
    REACTING = 2
    STALL_UNLOAD = 3
    NOSE_HIGH_UNLOAD = 4
    ROLL_TO_LEVEL = 5
    WINDSHEAR_ESCAPE = 6
    PULL_OUT = 7
    STABILISED = 8
    HUMAN = 9          # a person flies (the facade's manual_control input; upset_pilot.human)


#: the :class:`Phase` and :class:`Upset` values as plain ints (C ints of the compiled module, pilot.pxd)
_SCRIPT, _MONITOR, _REACTING = int(Phase.SCRIPT), int(Phase.MONITOR), int(Phase.REACTING)
_STALL_UNLOAD, _NOSE_HIGH_UNLOAD = int(Phase.STALL_UNLOAD), int(Phase.NOSE_HIGH_UNLOAD)
_ROLL_TO_LEVEL, _WINDSHEAR_ESCAPE = int(Phase.ROLL_TO_LEVEL), int(Phase.WINDSHEAR_ESCAPE)
_PULL_OUT, _STABILISED = int(Phase.PULL_OUT), int(Phase.STABILISED)
_NO_UPSET, _STALL, _WINDSHEAR = int(Upset.NONE), int(Upset.STALL), int(Upset.WINDSHEAR)
_YAW_ROLL_DIVERGENCE = int(Upset.YAW_ROLL_DIVERGENCE)
#: C doubles of the compiled module: standard gravity [m/s2], no airspeed, "not yet" of the timers
_GRAVITY = G0
_NO_AIRSPEED = NO_AIRSPEED
_NOT_YET = float("nan")
#: Python's float power, also compiled (Cython's ``x ** 2`` of a C double is ``x * x``, which may round
#: differently from the C library's ``pow`` that Python's float power calls)
_float_power = operator.pow

RECOVERY_PHASE = {
    Upset.STALL: Phase.STALL_UNLOAD,
    Upset.NOSE_HIGH: Phase.NOSE_HIGH_UNLOAD,
    Upset.NOSE_LOW_HIGH_BANK: Phase.ROLL_TO_LEVEL,
    Upset.YAW_ROLL_DIVERGENCE: Phase.ROLL_TO_LEVEL,
    Upset.WINDSHEAR: Phase.WINDSHEAR_ESCAPE,
}


@dataclass(frozen=True)
class PilotSettings:
    """Everything a campaign may vary about the pilot (SI units); each field is an FMU parameter."""

    script_end_time: float = setting(0.0, "scripted part ends, recognition starts", "s", 0.0)
    #: a pilot tracking a flight director abandons the task once the airplane rolls off; AURTA's
    #: high-bank upset is 45 deg
    script_abort_bank: float = setting(math.pi, "a bank beyond this ends the scripted part early (pi: never)",
                                       "rad", 0.0, math.pi)
    reaction_delay: float = setting(1.0, "recognition to action", "s", 0.0, 30.0)
    reference_airspeed: float = setting(DEFAULT_FLIGHT_CONDITION.V_tas, "airspeed to recover to", "m/s",
                                        30.0, 300.0)
    recovery_enabled: bool = setting(True, "1: recover after the script, 0: hold", low=0, high=1)
    aggressiveness: float = setting(1.0, "scales commanded rates", "1", 0.1, 3.0)
    #: AURTA: 2.0 flaps extended, 2.5 clean
    nz_max: float = setting(2.0, "pull load-factor limit [g]", "1", 1.0, 4.0)
    nz_min: float = setting(0.0, "push load-factor limit [g]", "1", -1.0, 1.0)
    unload_nz: float = setting(0.5, "load factor while rolling [g]", "1", -1.0, 1.5)
    alpha_margin: float = setting(2.0 * DEG, "alpha limit below the shaker", "rad", 0.0, 10 * DEG)
    climb_pitch: float = setting(10.0 * DEG, "recovered climb pitch", "rad", 0.0, 20 * DEG)
    windshear_pitch: float = setting(15.0 * DEG, "windshear escape pitch", "rad", 0.0, 25 * DEG)
    stab_recovery_target: float = setting(-4.0 * DEG, "trim nose-down to this stabilizer angle", "rad",
                                          -12 * DEG, 3 * DEG)
    thrust_reduction_time: float = setting(4.0, "idle thrust at the start of a stall recovery", "s",
                                           0.0, 30.0)
    asymmetric_thrust_delay: float = setting(
        2.0, "full wheel held this long before asymmetric thrust (rudder upset)", "s", 0.0, 30.0)
    #: VMO is 192.9 m/s EAS
    speedbrake_airspeed: float = setting(180.0, "EAS above which a nose-low recovery uses the speed brakes",
                                         "m/s", 30.0, 400.0)
    speedbrake_retract_nz: float = setting(
        1.5, "after a nose-low pull-out the speed brakes come in once the load factor is below this",
        "1", 1.0, 4.0)
    #: a go-around: climb thrust, less when fast; the trim throttle when it is higher
    climb_throttle: float = setting(0.9, "throttle base of the climb after a stall or windshear recovery",
                                    "1", 0.0, 1.0)
    trim_relief_column: float = setting(0.2, "column off trim that makes the pilot trim to relieve it",
                                        "1", 0.02, 1.0)
    alpha_lead_time: float = setting(1.5, "alpha judged by alpha + lead x alpha rate (no pull while stalled)",
                                     "s", 0.0, 5.0)
    alpha_rate_filter_time: float = setting(0.3, "time constant of the filtered alpha-rate reading",
                                            "s", 0.01, 5.0)
    level_bank: float = setting(10.0 * DEG, "roll to wings level done: bank within this", "rad",
                                0.0, 45 * DEG)
    level_roll_rate: float = setting(5.0 * DEG, "roll to wings level done: roll rate within this",
                                     "rad/s", 0.0, 45 * DEG)
    windshear_exit_climb_rate: float = setting(2.0, "windshear escape done: climbing faster than this",
                                               "m/s", 0.0, 50.0)
    pullout_pitch_tolerance: float = setting(3.0 * DEG, "pull-out done: pitch within this of climb_pitch",
                                             "rad", 0.0, 20 * DEG)
    stall_recovery_min_time: float = setting(2.0, "stall unload lasts at least this long", "s", 0.0, 30.0)
    windshear_escape_min_time: float = setting(10.0, "windshear escape lasts at least this long", "s",
                                               0.0, 60.0)
    windshear_alpha_margin: float = setting(1.0 * DEG, "windshear escape: alpha limit below the shaker",
                                            "rad", 0.0, 10 * DEG)
    airspeed_rate_filter_time: float = setting(
        1.0, "time constant of the filtered airspeed-rate reading (energy rate)", "s", 0.01, 10.0)
    #: AURTA 2.6.3.4: beyond 90 deg unload and roll; nose low the pull starts nearer wings level
    rolling_unload_bank: float = setting(90.0 * DEG, "roll to level: unload beyond this bank", "rad",
                                         0.0, math.pi)
    rolling_pull_bank: float = setting(
        60.0 * DEG, "roll to level, nose low: the pull starts within this bank", "rad", 0.0, math.pi / 2)
    full_wheel: float = setting(0.95, "wheel beyond this counts as full (rudder upset: unload, asymmetric "
                                "thrust)", "1", 0.5, 1.0)
    overspeed_margin: float = setting(15.0, "roll to level: idle thrust above the reference airspeed by this",
                                      "m/s", 0.0, 100.0)
    speedbrake_hysteresis: float = setting(10.0, "speed brakes in this far below speedbrake_airspeed", "m/s",
                                           0.0, 100.0)
    approach_mode: bool = setting(False, "1: autopilot approach (flight path, airspeed) until an upset",
                                  low=0, high=1)
    approach_flight_path: float = setting(-3.0 * DEG, "flight-path angle the approach holds", "rad",
                                          -10 * DEG, 0.0)
    wing_leveler_mode: bool = setting(
        False, "1: autopilot wing leveler (wheel only, limited authority) until it disconnects or an upset",
        low=0, high=1)
    wing_leveler_bank_gain: float = setting(2.0, "wing leveler: wheel per rad of bank", "1/rad", 0.0, 20.0)
    wing_leveler_roll_rate_gain: float = setting(2.0, "wing leveler: wheel per rad/s of roll rate", "s/rad",
                                                 0.0, 20.0)
    wing_leveler_integral_gain: float = setting(0.5, "wing leveler: wheel per rad s of integrated bank",
                                                "1/(rad.s)", 0.0, 20.0)
    #: not published for the 747's autopilot; a servo limit well inside the full wheel
    wing_leveler_authority: float = setting(0.3, "wing leveler: wheel authority about the trimmed wheel",
                                            "1", 0.0, 1.0)
    wing_leveler_disconnect_delay: float = setting(
        5.0, "wing leveler disconnects after its wheel has been at the authority limit this long", "s",
        0.0, 600.0)
    wing_leveler_disconnect_time: float = setting(
        1.0e6, "wing leveler disconnects at this time at the latest (1e6: never)", "s", 0.0, 1.0e6)
    trim_column: float = setting(0.0, "column at the trimmed start", "1", -1.0, 1.0)
    trim_wheel: float = setting(0.0, "wheel at the trimmed start", "1", -1.0, 1.0)
    trim_pedal: float = setting(0.0, "pedal at the trimmed start", "1", -1.0, 1.0)
    trim_throttle: float = setting(0.5, "throttle at the trimmed start", "1", 0.0, 1.0)
    init_flap_lever: float = setting(DEFAULT_FLIGHT_CONDITION.flaps, "flap lever at the start", "rad",
                                     0.0, 30 * DEG)
    init_gear_lever: float = setting(0.0, "gear lever at the start", "1", 0.0, 1.0)
    thresholds: Thresholds = field(default_factory=Thresholds)
    gains: LawGains = field(default_factory=LawGains)


class Controls:
    """The pilot's control positions (docs/icd.md signs and ranges); ``throttle`` the four engines'
    throttles as a list, ``throttle_1`` .. ``throttle_4`` each."""

    def __init__(self, column: float = 0.0, wheel: float = 0.0, pedal: float = 0.0,
                 stab_trim_cmd: float = 0.0, speedbrake_handle: float = 0.0, flap_lever: float = 0.0,
                 gear_lever: float = 0.0, throttle: list[float] | None = None) -> None:
        self.column = column
        self.wheel = wheel
        self.pedal = pedal
        self.stab_trim_cmd = stab_trim_cmd
        self.speedbrake_handle = speedbrake_handle
        self.flap_lever = flap_lever
        self.gear_lever = gear_lever
        self.throttle = [0.5, 0.5, 0.5, 0.5] if throttle is None else throttle

    @property
    def throttle(self) -> list[float]:
        """The four throttles, engines 1 to 4, as a new list."""
        return [self.throttle_1, self.throttle_2, self.throttle_3, self.throttle_4]

    @throttle.setter
    def throttle(self, values: list[float]) -> None:
        self.throttle_1, self.throttle_2, self.throttle_3, self.throttle_4 = values

    def set_throttles(self, value: float) -> None:
        """All four throttles to ``value``."""
        self.throttle_1 = value
        self.throttle_2 = value
        self.throttle_3 = value
        self.throttle_4 = value

    def __repr__(self) -> str:
        return (f"Controls(column={self.column!r}, wheel={self.wheel!r}, pedal={self.pedal!r}, "
                f"stab_trim_cmd={self.stab_trim_cmd!r}, speedbrake_handle={self.speedbrake_handle!r}, "
                f"flap_lever={self.flap_lever!r}, gear_lever={self.gear_lever!r}, "
                f"throttle={self.throttle!r})")


class PilotCore:
    """Scripted entry, then recognition and recovery; call :meth:`step` (an :class:`AircraftState`)
    or :meth:`step_from` (a dict of readings) once per communication step.

    The settings the step uses are copied into the core when it is built (C doubles when compiled);
    the last instrument reading is held in the core (:meth:`read_instruments`).
    """

    def __init__(self, settings: PilotSettings, script: ControlScript) -> None:
        self.settings = settings
        self.script = script
        self._copy_settings(settings)
        self._copy_script(script)
        gains = settings.gains
        self.column_loop = PiLoop(gains.column_kp, gains.column_ki)
        self.wheel_loop = PiLoop(gains.wheel_kp, gains.wheel_ki)
        self.controls = Controls(
            column=settings.trim_column, wheel=settings.trim_wheel, pedal=settings.trim_pedal,
            flap_lever=settings.init_flap_lever, gear_lever=settings.init_gear_lever,
            throttle=[settings.trim_throttle] * 4)
        self.column_loop.hold(settings.trim_column)
        self.wheel_loop.hold(settings.trim_wheel)
        self.phase = _SCRIPT if script.tables or settings.script_end_time > 0 else _MONITOR
        self.upset = _NO_UPSET
        self.phase_start = 0.0
        self.recognised_at = _NOT_YET
        self.wheel_saturated_since = _NOT_YET
        self.asymmetric_thrust_on = False     # latched once full wheel could not stop the roll
        self.stick_shaker = False
        self.relief_trim = 0.0                # -1 nose down, +1 nose up, 0 not trimming
        self.alpha_previous = _NOT_YET
        self.alpha_rate = 0.0                 # rad/s, filtered difference of the alpha reading
        self.approach_engaged = settings.approach_mode   # cleared once a recovery phase is flown
        self.wing_leveler_engaged = settings.wing_leveler_mode   # cleared at its disconnect
        self.wing_leveler_integral = 0.0      # wheel, the roll channel's integrated bank
        self.wing_leveler_saturated_since = _NOT_YET
        self.autopilot_disconnected_at = _NOT_YET
        self.speedbrakes_out = False          # nose-low recovery: drag to stop the speed build-up
        self.airspeed_previous = _NOT_YET
        self.airspeed_rate = 0.0              # m/s2, filtered difference of the airspeed reading
        self.energy_rate = 0.0                # m/s: rate of the energy height h + V^2 / 2 g0
        self.read_instruments(AircraftState(alpha=0.0, beta=0.0, V_tas=0.0, p=0.0, q=0.0, r=0.0, phi=0.0,
                                            theta=0.0, gamma=0.0, nz=0.0, altitude=0.0, vel_down=0.0))

    def _copy_settings(self, s: PilotSettings) -> None:
        """The settings and thresholds the step reads, and the limits derived from them."""
        limits, g = s.thresholds, s.gains
        self._script_end_time, self._script_abort_bank = s.script_end_time, s.script_abort_bank
        self._reaction_delay, self._reference_airspeed = s.reaction_delay, s.reference_airspeed
        self._recovery_enabled = s.recovery_enabled
        self._nz_max, self._nz_min, self._unload_nz = s.nz_max, s.nz_min, s.unload_nz
        self._alpha_margin, self._climb_pitch, self._windshear_pitch = s.alpha_margin, s.climb_pitch, \
            s.windshear_pitch
        self._stab_recovery_target, self._thrust_reduction_time = s.stab_recovery_target, \
            s.thrust_reduction_time
        self._asymmetric_thrust_delay = s.asymmetric_thrust_delay
        self._speedbrake_airspeed = s.speedbrake_airspeed
        self._speedbrake_retract_nz = s.speedbrake_retract_nz
        self._speedbrake_hysteresis = s.speedbrake_hysteresis
        self._climb_throttle, self._trim_relief_column = s.climb_throttle, s.trim_relief_column
        self._alpha_lead_time, self._alpha_rate_filter_time = s.alpha_lead_time, s.alpha_rate_filter_time
        self._airspeed_rate_filter_time = s.airspeed_rate_filter_time
        self._level_bank, self._level_roll_rate = s.level_bank, s.level_roll_rate
        self._windshear_exit_climb_rate = s.windshear_exit_climb_rate
        self._pullout_pitch_tolerance = s.pullout_pitch_tolerance
        self._stall_recovery_min_time = s.stall_recovery_min_time
        self._windshear_escape_min_time = s.windshear_escape_min_time
        self._rolling_unload_bank, self._rolling_pull_bank = s.rolling_unload_bank, s.rolling_pull_bank
        self._full_wheel, self._overspeed_margin = s.full_wheel, s.overspeed_margin
        self._approach_flight_path = s.approach_flight_path
        self._wing_leveler_bank_gain = s.wing_leveler_bank_gain
        self._wing_leveler_roll_rate_gain = s.wing_leveler_roll_rate_gain
        self._wing_leveler_integral_gain = s.wing_leveler_integral_gain
        self._wing_leveler_authority = s.wing_leveler_authority
        self._wing_leveler_disconnect_delay = s.wing_leveler_disconnect_delay
        self._wing_leveler_disconnect_time = s.wing_leveler_disconnect_time
        self._trim_column, self._trim_wheel, self._trim_pedal = s.trim_column, s.trim_wheel, s.trim_pedal
        self._trim_throttle = s.trim_throttle
        self._init_flap_lever, self._init_gear_lever = s.init_flap_lever, s.init_gear_lever
        self._stick_shaker_alpha, self._pitch_up, self._pitch_down = limits.stick_shaker_alpha, \
            limits.pitch_up, limits.pitch_down
        self._bank, self._windshear_sink_rate = limits.bank, limits.windshear_sink_rate
        self._windshear_max_altitude = limits.windshear_max_altitude
        self._windshear_airspeed_loss = limits.windshear_airspeed_loss
        self._windshear_sink_deviation = limits.windshear_sink_deviation
        self._windshear_airspeed_gain = limits.windshear_airspeed_gain
        self._yaw_rate, self._sideslip = limits.yaw_rate, limits.sideslip
        self._pitch_to_rate, self._alpha_to_rate, self._nz_to_rate = g.pitch_to_rate, g.alpha_to_rate, \
            g.nz_to_rate
        self._gamma_to_rate, self._max_approach_rate = g.gamma_to_rate, g.max_approach_rate
        self._bank_to_rate, self._sideslip_to_pedal = g.bank_to_rate, g.sideslip_to_pedal
        self._speed_to_throttle = g.speed_to_throttle
        self._alpha_limit = limits.stick_shaker_alpha - s.alpha_margin
        self._windshear_alpha_limit = limits.stick_shaker_alpha - s.windshear_alpha_margin
        self._pitch_rate_limit = g.max_pitch_rate * s.aggressiveness
        self._pullout_rate_limit = g.max_pullout_rate * s.aggressiveness
        self._roll_rate_limit = g.max_roll_rate * s.aggressiveness
        self._approach_sink_rate = -s.reference_airspeed * math.sin(s.approach_flight_path) \
            if s.approach_mode else 0.0

    def _copy_script(self, script: ControlScript) -> None:
        """The script's time table of each control (None: the control holds its trimmed value)."""
        self._column_table, self._wheel_table = script.table("column"), script.table("wheel")
        self._pedal_table, self._stab_trim_table = script.table("pedal"), script.table("stab_trim_cmd")
        self._speedbrake_table = script.table("speedbrake_handle")
        self._flap_table, self._gear_table = script.table("flap_lever"), script.table("gear_lever")
        self._throttle_1_table = script.table("throttle_1")
        self._throttle_2_table = script.table("throttle_2")
        self._throttle_3_table = script.table("throttle_3")
        self._throttle_4_table = script.table("throttle_4")
        self._pitch_target_table, self._bank_target_table = script.table("pitch_target"), \
            script.table("bank_target")

    # ------------------------------------------------------------------ step
    def step(self, t: float, dt: float, state: AircraftState, stabilizer: float) -> Controls:
        """Advance the pilot to time ``t`` and return the control positions to apply (the core's own
        :class:`Controls`, updated in place)."""
        self.read_instruments(state, stabilizer)
        self._advance(t, dt)
        return self.controls

    def step_from(self, t: float, dt: float, values: dict) -> None:
        """:meth:`step` reading the instruments from the dict ``values`` by their ICD names (the
        :class:`AircraftState` fields and ``stabilizer``) and writing the controls into it by the
        pilot unit's output names, with ``phase``, ``upset_kind`` and ``stick_shaker`` as ints."""
        self._alpha, self._beta, self._V_tas = values["alpha"], values["beta"], values["V_tas"]
        self._p, self._q, self._r = values["p"], values["q"], values["r"]
        self._phi, self._theta, self._gamma = values["phi"], values["theta"], values["gamma"]
        self._nz, self._altitude, self._vel_down = values["nz"], values["altitude"], values["vel_down"]
        self._rho, self._stabilizer = values["rho"], values["stabilizer"]
        self._advance(t, dt)
        c = self.controls
        values["column"], values["wheel"], values["pedal"] = c.column, c.wheel, c.pedal
        values["stab_trim_cmd"], values["speedbrake_handle"] = c.stab_trim_cmd, c.speedbrake_handle
        values["flap_lever"], values["gear_lever"] = c.flap_lever, c.gear_lever
        values["throttle_1"], values["throttle_2"] = c.throttle_1, c.throttle_2
        values["throttle_3"], values["throttle_4"] = c.throttle_3, c.throttle_4
        values["phase"], values["upset_kind"] = self.phase, self.upset
        values["stick_shaker"] = 1 if self.stick_shaker else 0

    def read_instruments(self, state: AircraftState, stabilizer: float = 0.0) -> None:
        """Hold the reading ``state`` and the stabilizer angle [rad] for the next decisions."""
        self._alpha, self._beta, self._V_tas = state.alpha, state.beta, state.V_tas
        self._p, self._q, self._r = state.p, state.q, state.r
        self._phi, self._theta, self._gamma = state.phi, state.theta, state.gamma
        self._nz, self._altitude, self._vel_down = state.nz, state.altitude, state.vel_down
        self._rho, self._stabilizer = state.rho, stabilizer

    def _advance(self, t: float, dt: float) -> None:
        """The step of the held reading: rates, then the script or the recognition and recovery."""
        self.stick_shaker = self._alpha > self._stick_shaker_alpha
        self._update_alpha_rate(self._alpha, dt)
        self._update_energy_rate(dt)
        if self.phase == _SCRIPT:
            self._play_script(t, dt)
            self._fly_autopilot(t, dt)
            if t >= self._script_end_time or abs(self._phi) > self._script_abort_bank:
                self.controls.stab_trim_cmd = 0.0     # the scripted (autopilot) trim ends with the script
                self._enter(_MONITOR, t)
            return
        if not self._recovery_enabled:
            return
        self._advance_phase(t)
        self._fly_phase(t, dt)

    @property
    def approach_sink_rate(self) -> float:
        """Sink rate [m/s, down positive] of the approach flown (0 without approach mode)."""
        return self._approach_sink_rate

    def _fly_autopilot(self, t: float, dt: float) -> None:
        """The engaged autopilot modes: approach (column, throttle, wheel), then the wing leveler."""
        if self.approach_engaged:
            self._fly_approach(dt)
        if self.wing_leveler_engaged:
            self._fly_wing_leveler(t, dt)

    def _fly_wing_leveler(self, t: float, dt: float) -> None:
        """Wheel from the wing leveler (aileron only); disconnect once out of authority long enough
        or at the scripted time."""
        wheel, self.wing_leveler_integral = wing_leveler_wheel(
            self._phi, self._p, self.wing_leveler_integral, dt, bank_gain=self._wing_leveler_bank_gain,
            roll_rate_gain=self._wing_leveler_roll_rate_gain, integral_gain=self._wing_leveler_integral_gain,
            authority=self._wing_leveler_authority, trim_wheel=self._trim_wheel)
        if abs(wheel - self._trim_wheel) < self._wing_leveler_authority - 1e-9:
            self.wing_leveler_saturated_since = _NOT_YET
        elif math.isnan(self.wing_leveler_saturated_since):
            self.wing_leveler_saturated_since = t
        out_of_authority = t - self.wing_leveler_saturated_since >= self._wing_leveler_disconnect_delay
        if out_of_authority or t >= self._wing_leveler_disconnect_time:
            self._disconnect_autopilot(t)
        else:
            self.controls.wheel = wheel

    def _disconnect_autopilot(self, t: float) -> None:
        """The autopilot lets go: the wheel back to trim, column and throttles held where they are."""
        self.wing_leveler_engaged = False
        self.approach_engaged = False
        self.autopilot_disconnected_at = t
        self.controls.wheel = self._trim_wheel
        self.column_loop.hold(self.controls.column)
        self.wheel_loop.hold(self.controls.wheel)

    def _fly_approach(self, dt: float) -> None:
        """Autopilot/autothrottle approach: column holds the flight path, throttle the reference
        airspeed, wheel wings level; the alpha limit is the pull-out's (shaker - margin)."""
        c = self.controls
        q_cmd = flight_path_rate(self._approach_flight_path, self._gamma, self._alpha, self._nz,
                                 self._alpha_limit, self._nz_max, self._nz_min, self._gamma_to_rate,
                                 self._alpha_to_rate, self._nz_to_rate, self._max_approach_rate, self._V_tas)
        c.column = self.column_loop.update(q_cmd - self._q, dt)
        c.wheel = self.wheel_loop.update(self._wings_level_roll_rate() - self._p, dt)
        c.set_throttles(throttle_for_speed(self._reference_airspeed, self._V_tas, self._trim_throttle,
                                           self._speed_to_throttle))

    def _wings_level_roll_rate(self) -> float:
        """Roll-rate command [rad/s] toward wings level (:func:`upset_pilot.laws.roll_rate_command`)."""
        return roll_rate(self._phi, self._bank_to_rate, self._roll_rate_limit, 0.0)

    def _update_alpha_rate(self, alpha: float, dt: float) -> None:
        """First-order filtered (``alpha_rate_filter_time``) difference of the alpha reading [rad/s]."""
        if dt > 0.0 and not math.isnan(self.alpha_previous):
            raw = (alpha - self.alpha_previous) / dt
            self.alpha_rate += (raw - self.alpha_rate) * min(1.0, dt / self._alpha_rate_filter_time)
        self.alpha_previous = alpha

    def _update_energy_rate(self, dt: float) -> None:
        """Energy-height rate -vel_down + V dV/dt / g0 [m/s], dV/dt a filtered difference
        (``airspeed_rate_filter_time``)."""
        V_tas = self._V_tas
        if dt > 0.0 and not math.isnan(self.airspeed_previous):
            raw = (V_tas - self.airspeed_previous) / dt
            lag = self._airspeed_rate_filter_time
            self.airspeed_rate += (raw - self.airspeed_rate) * min(1.0, dt / lag)
        self.airspeed_previous = V_tas
        self.energy_rate = -self._vel_down + V_tas * self.airspeed_rate / _GRAVITY

    # ------------------------------------------------------------------ phases
    def _enter(self, phase: int, t: float) -> None:
        self.phase = phase
        if phase not in (_SCRIPT, _MONITOR, _REACTING):
            self.approach_engaged = False
            self.wing_leveler_engaged = False
        self.phase_start = t
        self.column_loop.hold(self.controls.column)
        self.wheel_loop.hold(self.controls.wheel)

    def _advance_phase(self, t: float) -> None:
        upset = classify(self._alpha, self._beta, self._V_tas, self._r, self._phi, self._theta,
                         self._altitude, self._vel_down, self._reference_airspeed, self._approach_sink_rate,
                         self._stick_shaker_alpha, self._windshear_max_altitude, self._windshear_sink_rate,
                         self._windshear_airspeed_loss, self._windshear_sink_deviation,
                         self._windshear_airspeed_gain, self._sideslip, self._yaw_rate, self._bank,
                         self._pitch_down, self._pitch_up)
        phase = self.phase
        if phase in (_MONITOR, _STABILISED) and upset != _NO_UPSET:
            self.upset = upset
            self.recognised_at = t
            self._enter(_REACTING, t)
        elif phase == _REACTING and t - self.recognised_at >= self._reaction_delay:
            self._enter(RECOVERY_PHASE[Upset(self.upset)], t)
        elif phase in (_PULL_OUT, _NOSE_HIGH_UNLOAD, _ROLL_TO_LEVEL, _WINDSHEAR_ESCAPE) and upset == _STALL \
                and self._alpha > self._stick_shaker_alpha + self._alpha_margin:
            # a stall is recovered first, whatever else; a brief shaker in a pull is left to
            # the pull's own alpha limit
            self.upset = _STALL
            self._enter(_STALL_UNLOAD, t)
        elif self._phase_complete(t):
            self._enter(_STABILISED if phase == _PULL_OUT else _PULL_OUT, t)

    def _phase_complete(self, t: float) -> bool:
        """Whether the current recovery phase has reached its exit condition (held reading)."""
        phase = self.phase
        if phase == _STALL_UNLOAD:
            return self._stall_recovered(t)
        if phase == _NOSE_HIGH_UNLOAD:
            return self._theta < self._climb_pitch
        if phase == _ROLL_TO_LEVEL:
            return abs(self._phi) < self._level_bank and abs(self._p) < self._level_roll_rate
        if phase == _WINDSHEAR_ESCAPE:     # climbing, out of the shear: energy rising,
            # airspeed back within the recognition's gain of the reference
            out_of_shear = self.energy_rate > 0.0 and \
                self._V_tas < self._reference_airspeed + self._windshear_airspeed_gain
            climbing = -self._vel_down > self._windshear_exit_climb_rate
            return climbing and out_of_shear and t - self.phase_start > self._windshear_escape_min_time
        if phase == _PULL_OUT:
            return self._gamma > 0 and abs(self._theta - self._climb_pitch) < self._pullout_pitch_tolerance
        return False

    def _stall_recovered(self, t: float) -> bool:
        unloaded = self._alpha < self._stick_shaker_alpha - self._alpha_margin
        return unloaded and not self.stick_shaker and t - self.phase_start > self._stall_recovery_min_time

    def _fly_phase(self, t: float, dt: float) -> None:
        c, phase = self.controls, self.phase
        alpha_limit = self._alpha_limit
        if phase in (_MONITOR, _REACTING):
            self._fly_autopilot(t, dt)        # the autopilot flies until the pilot acts,
            return                            # otherwise the controls hold where they are
        c.speedbrake_handle = 0.0             # AC 120-109: speed brakes retracted
        c.stab_trim_cmd = 0.0
        alpha_led = self._alpha + self._alpha_lead_time * self.alpha_rate
        if phase == _STALL_UNLOAD:
            q_cmd = self._alpha_to_rate * (alpha_limit - self._alpha_margin - alpha_led)
            q_cmd = bounded_rate(q_cmd, alpha_led, self._nz, alpha_limit, self._nz_max, self._nz_min,
                                 self._alpha_to_rate, self._nz_to_rate, self._V_tas)
            near_ground = self._altitude < self._windshear_max_altitude
            # brief idle thrust (under-wing engines), but not near the ground or in a windshear
            idle = t - self.phase_start < self._thrust_reduction_time and not near_ground
            c.set_throttles(0.0 if idle else 1.0)
        elif phase == _NOSE_HIGH_UNLOAD:
            q_cmd = self._pitch_rate_to(0.0, self._alpha, alpha_limit, self._pitch_rate_limit)
            c.set_throttles(0.0)
        elif phase == _ROLL_TO_LEVEL:
            nz_target = self._rolling_nz_target()
            q_cmd = bounded_rate(self._nz_to_rate * (nz_target - self._nz), self._alpha, self._nz,
                                 alpha_limit, self._nz_max, self._nz_min, self._alpha_to_rate,
                                 self._nz_to_rate, self._V_tas)
            self._overspeed_throttle()
        elif phase == _WINDSHEAR_ESCAPE:
            q_cmd = self._pitch_rate_to(self._windshear_pitch, alpha_led, self._windshear_alpha_limit,
                                        self._pitch_rate_limit)
            c.set_throttles(1.0)
        else:                                 # PULL_OUT, STABILISED
            nose_low = phase == _PULL_OUT and self._theta < 0.0
            q_cmd = self._pitch_rate_to(self._climb_pitch, self._alpha, alpha_limit,
                                        self._pullout_rate_limit if nose_low else self._pitch_rate_limit)
            # proportional about a base setting: continuous through the reference speed (a switch
            # of the base to full thrust below it made the throttle chatter at the reference); after
            # a stall or a windshear the base is climb thrust, so the recovered flight path climbs
            go_around = self.upset == _STALL or self.upset == _WINDSHEAR
            base = max(self._trim_throttle, self._climb_throttle) if go_around else self._trim_throttle
            c.set_throttles(throttle_for_speed(self._reference_airspeed, self._V_tas, base,
                                               self._speed_to_throttle))
        c.column = self.column_loop.update(q_cmd - self._q, dt)
        if phase == _STALL_UNLOAD and alpha_led > alpha_limit and c.column > self._trim_column:
            c.column = self._trim_column      # no pull while stalled: at most relax to trim
            self.column_loop.hold(c.column)
        c.stab_trim_cmd = self._trim_command(self._stabilizer)
        if phase == _STALL_UNLOAD and self.stick_shaker:
            c.stab_trim_cmd = -1.0            # thesis 4.1: reduce the nose-up trim at once
        c.wheel = self.wheel_loop.update(self._wings_level_roll_rate() - self._p, dt)
        c.pedal = clamp(self._sideslip_to_pedal * self._beta, -1.0, 1.0)
        if self._dive_drag():
            c.speedbrake_handle = 1.0
            c.set_throttles(0.0)
        if self.upset == _YAW_ROLL_DIVERGENCE:
            self._asymmetric_thrust(t)

    def _pitch_rate_to(self, theta_target: float, alpha: float, alpha_limit: float, q_max: float) -> float:
        """Pitch-rate command [rad/s] toward ``theta_target`` [rad] at the held airspeed
        (:func:`upset_pilot.laws.pitch_rate_command`), judging the alpha limit by ``alpha`` [rad]."""
        return pitch_rate(theta_target, self._theta, alpha, self._nz, alpha_limit, self._nz_max, self._nz_min,
                          self._pitch_to_rate, self._alpha_to_rate, self._nz_to_rate, q_max, self._V_tas)

    def _dive_drag(self) -> bool:
        """Speed brakes (and idle) in a nose-low roll-out or pull-out near VMO (AURTA 2.6.3.4:
        adjust thrust and drag); in again ``speedbrake_hysteresis`` below ``speedbrake_airspeed``,
        nose up in the roll-out, or, after a pull-out, once the load factor is below ``speedbrake_retract_nz``
        (retracting them in the pull at high dynamic pressure adds lift at once, a load-factor step
        the pull's limit cannot catch)."""
        phase = self.phase
        nose_low = self._theta < 0.0
        diving = phase in (_ROLL_TO_LEVEL, _PULL_OUT) and nose_low
        still_pulling = phase in (_PULL_OUT, _STABILISED) and self._nz > self._speedbrake_retract_nz
        V_eas = equivalent_airspeed(self._V_tas, self._rho)
        if V_eas < self._speedbrake_airspeed - self._speedbrake_hysteresis or not (diving or still_pulling):
            self.speedbrakes_out = False
        elif diving and V_eas > self._speedbrake_airspeed:
            self.speedbrakes_out = True
        return self.speedbrakes_out

    def _rolling_nz_target(self) -> float:
        """Load factor while rolling to wings level (held reading): unloaded past
        ``rolling_unload_bank`` (90 deg); nose low and within ``rolling_pull_bank`` (60 deg) of wings
        level, the pull-out starts, growing as cos^2(bank) toward nz_max."""
        bank = abs(self._phi)
        if bank > self._rolling_unload_bank:
            return self._unload_nz
        losing_roll = (self.upset == _YAW_ROLL_DIVERGENCE and abs(self.controls.wheel) > self._full_wheel
                       and self._phi * self._p > 0.0)
        if losing_roll:                              # full wheel and the bank still grows: unload
            return self._unload_nz
        if self._theta < 0.0 and bank < self._rolling_pull_bank:
            return 1.0 + (self._nz_max - 1.0) * _float_power(math.cos(bank), 2)
        return 1.0

    def _trim_command(self, stabilizer: float) -> float:
        """Stabilizer trim command [-1, 1] (+1 nose up): relieve the column force, with hysteresis."""
        phase = self.phase
        off_trim = self.controls.column - self._trim_column
        band = self._trim_relief_column
        if phase not in (_STALL_UNLOAD, _NOSE_HIGH_UNLOAD, _PULL_OUT, _STABILISED):
            self.relief_trim = 0.0
        elif off_trim < -band:
            self.relief_trim = -1.0
        elif off_trim > band and phase == _STABILISED:
            self.relief_trim = 1.0
        elif abs(off_trim) < 0.5 * band or (self.relief_trim > 0 and phase != _STABILISED):
            self.relief_trim = 0.0
        if phase == _STALL_UNLOAD and stabilizer < self._stab_recovery_target:
            return -1.0                              # reduce the nose-up trim
        return self.relief_trim

    def _overspeed_throttle(self) -> None:
        overspeed = self._V_tas > self._reference_airspeed + self._overspeed_margin
        self.controls.set_throttles(0.0 if overspeed else self._trim_throttle)

    def _asymmetric_thrust(self, t: float) -> None:
        """Rudder-type upset: after ``asymmetric_thrust_delay`` s of full wheel, thrust on the side
        that yaws the nose the wheel's way; from then on the differential follows the wheel
        (engines 1-2 at ``base + wheel``, 3-4 at ``base - wheel``, ``base`` the phase's mean throttle)."""
        c = self.controls
        if not self.asymmetric_thrust_on:
            if abs(c.wheel) < self._full_wheel:
                self.wheel_saturated_since = _NOT_YET
                return
            if math.isnan(self.wheel_saturated_since):
                self.wheel_saturated_since = t
            if t - self.wheel_saturated_since < self._asymmetric_thrust_delay:
                return
            self.asymmetric_thrust_on = True
        # the mean as Python's sum of the four (from 0, engine order)
        base = (0.0 + c.throttle_1 + c.throttle_2 + c.throttle_3 + c.throttle_4) / 4.0
        left, right = clamp(base + c.wheel, 0.0, 1.0), clamp(base - c.wheel, 0.0, 1.0)
        c.throttle_1 = left                          # right wheel: left engines up, nose right
        c.throttle_2 = left
        c.throttle_3 = right
        c.throttle_4 = right

    # ------------------------------------------------------------------ script
    def _play_script(self, t: float, dt: float) -> None:
        c = self.controls
        c.column = _scripted(self._column_table, t, self._trim_column)
        c.wheel = _scripted(self._wheel_table, t, self._trim_wheel)
        c.pedal = _scripted(self._pedal_table, t, self._trim_pedal)
        c.stab_trim_cmd = _scripted(self._stab_trim_table, t, 0.0)
        c.speedbrake_handle = _scripted(self._speedbrake_table, t, 0.0)
        c.flap_lever = _scripted(self._flap_table, t, self._init_flap_lever)
        c.gear_lever = _scripted(self._gear_table, t, self._init_gear_lever)
        c.throttle_1 = _scripted(self._throttle_1_table, t, self._trim_throttle)
        c.throttle_2 = _scripted(self._throttle_2_table, t, self._trim_throttle)
        c.throttle_3 = _scripted(self._throttle_3_table, t, self._trim_throttle)
        c.throttle_4 = _scripted(self._throttle_4_table, t, self._trim_throttle)
        if self._pitch_target_table is not None:  # flight director: track the pitch profile
            q_cmd = pitch_rate(self._pitch_target_table.at(t), self._theta, self._alpha, self._nz,
                               math.pi / 2, self._nz_max, self._nz_min, self._pitch_to_rate,
                               self._alpha_to_rate, self._nz_to_rate, self._pitch_rate_limit, _NO_AIRSPEED)
            c.column = self.column_loop.update(q_cmd - self._q, dt)
        else:
            self.column_loop.hold(c.column)
        if self._bank_target_table is not None:   # flight director roll bar: the wheel holds the bank
            p_cmd = roll_rate(self._phi, self._bank_to_rate, self._roll_rate_limit,
                              self._bank_target_table.at(t))
            c.wheel = self.wheel_loop.update(p_cmd - self._p, dt)


def _scripted(table: TimeTable | None, t: float, default: float) -> float:
    """The scripted value at ``t`` [s], ``default`` where the control is not scripted."""
    return default if table is None else table.at(t)

"""The flight-control system: pilot controls -> rate-limited surface positions, with failures.

Every surface is an actuator that moves toward its command at its rate limit and
stays inside the thesis Table 3.1 limits. Commands come from :mod:`.schedules`.
The stabilizer integrates the trim command at the trim rate (D6-30643 graph 8.3-2,
a function of calibrated airspeed, approximated here by the equivalent airspeed
V_tas sqrt(rho / rho_SL); without airspeed input the low-speed rate applies).

Failure injection (each takes effect at the first communication point at or after
its time; a negative time disables it):

* **jam** (``jam_surface``, ``jam_time``, ``jam_value``, ``jam_hold_current``): from
  ``jam_time`` the named surface ignores its command and goes, at its own rate limit,
  to ``jam_value`` (or stays where it is with ``jam_hold_current``), then stays there.
  ``aileron`` jams all four ailerons antisymmetrically: right ailerons at ``jam_value``,
  left ailerons at ``-jam_value`` (each clipped to its limits). A jam has priority over
  the other failures.
* **rudder hardover** (``rudder_hardover_time``, ``_rate``, ``_target``): from its time
  the rudder runs to the target at the given rate; pedal inputs are then ignored
  (thesis scenario 4: "the rudder ... remained at the jammed position, so the pedal
  inputs were inactive").
* **stabilizer runaway** (``stab_runaway_time``, ``stab_runaway_direction`` +1 nose up /
  -1 nose down, ``stab_runaway_rate`` with 0 = the trim-rate schedule): the stabilizer
  runs to its stop (-12 deg nose up, +3 deg nose down); trim commands are then ignored until
  ``stab_runaway_end_time`` (negative: never), when the crew's stabilizer trim cutout stops the
  runaway where it is and trim commands move the stabilizer again (the alternate trim).
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass

from upset_common.settings import setting

from .actuators import clip, flap_traverse, rate_limited
from .constants import (
    AILERON_RATE_DEG_S,
    DEG,
    ELEVATOR_LIMITS_DEG,
    ELEVATOR_RATE_DEG_S,
    FAILURE_JAM,
    FAILURE_RUDDER_HARDOVER,
    FAILURE_STAB_RUNAWAY,
    FLAP_LIMITS_DEG,
    GEAR_TRANSIT_TIME_S,
    INBOARD_AILERON_LIMITS_DEG,
    INBOARD_SPOILER_LIMITS_DEG,
    INBOARD_SPOILER_PANELS,
    JAM_SURFACES,
    KT_TO_MS,
    N_SPOILERS,
    OUTBOARD_AILERON_LIMITS_DEG,
    OUTBOARD_AILERON_UNLOCK_FLAP_DEG,
    OUTBOARD_SPOILER_LIMITS_DEG,
    RHO_SL,
    RUDDER_HARDOVER_RATE_DEG_S,
    RUDDER_HARDOVER_TARGET_DEG,
    RUDDER_LIMITS_DEG,
    RUDDER_RATE_DEG_S,
    STAB_RATE_BREAK_HIGH_KT,
    STAB_RATE_BREAK_LOW_KT,
    STAB_RATE_HIGH_SPEED_DEG_S,
    STAB_RATE_LOW_SPEED_DEG_S,
    STABILIZER_LIMITS_DEG,
)
from .schedules import (
    FcsTables,
    aileron_command_values,
    elevator_command,
    outboard_aileron_gain,
    rudder_command,
    spoiler_command_buffer,
)

AILERONS = ("aileron_left_inboard", "aileron_left_outboard",
            "aileron_right_inboard", "aileron_right_outboard")
SPOILERS = tuple(f"spoiler_{n}" for n in range(1, N_SPOILERS + 1))
#: Output names in docs/icd.md order.
SURFACES = ("elevator", "stabilizer", *AILERONS, *SPOILERS, "rudder", "flaps", "gear")
#: The surfaces moved toward a command of the pilot controls, in the order of ``commands``.
COMMANDED = ("elevator", *AILERONS, *SPOILERS, "rudder")
#: The inputs ``ControlsModel.step_from`` reads (ICD names, the fields of ``ControlInputs``).
INPUT_NAMES = ("column", "wheel", "pedal", "stab_trim_cmd", "speedbrake_handle", "flap_lever", "gear_lever",
               "V_tas", "rho")


#: ``_update_failures`` without a jam: no jammed surface (never written to)
_NO_JAM: dict[str, float] = {}


def _rad(limits_deg: tuple[float, float]) -> tuple[float, float]:
    return limits_deg[0] * DEG, limits_deg[1] * DEG


#: Range of the failure times [s] (negative: never).
TIME_RANGE = (-1.0e6, 1.0e6)
LIMITS: dict[str, tuple[float, float]] = {
    "elevator": _rad(ELEVATOR_LIMITS_DEG),
    "stabilizer": _rad(STABILIZER_LIMITS_DEG),
    "aileron_left_inboard": _rad(INBOARD_AILERON_LIMITS_DEG),
    "aileron_right_inboard": _rad(INBOARD_AILERON_LIMITS_DEG),
    "aileron_left_outboard": _rad(OUTBOARD_AILERON_LIMITS_DEG),
    "aileron_right_outboard": _rad(OUTBOARD_AILERON_LIMITS_DEG),
    "rudder": _rad(RUDDER_LIMITS_DEG),
    "flaps": _rad(FLAP_LIMITS_DEG),
    "gear": (0.0, 1.0),
    **{f"spoiler_{n}": _rad(INBOARD_SPOILER_LIMITS_DEG if n in INBOARD_SPOILER_PANELS
                            else OUTBOARD_SPOILER_LIMITS_DEG) for n in range(1, N_SPOILERS + 1)},
}


@dataclass
class ControlInputs:
    """Pilot controls (normalised, docs/icd.md) and the airspeed for the trim-rate schedule."""

    column: float = 0.0
    wheel: float = 0.0
    pedal: float = 0.0
    stab_trim_cmd: float = 0.0
    speedbrake_handle: float = 0.0
    flap_lever: float = 0.0   # commanded flap angle [rad]
    gear_lever: float = 0.0
    V_tas: float = 0.0        # [m/s]; 0 selects the low-speed trim rate
    rho: float = RHO_SL       # [kg/m3]


@dataclass
class ControlsParameters:
    """Rates [rad/s], times [s], angles [rad]; failure settings as in the module docstring."""

    elevator_rate: float = setting(ELEVATOR_RATE_DEG_S * DEG, "elevator actuator rate limit", "rad/s",
                                   1e-3, 10.0)
    aileron_rate: float = setting(
        AILERON_RATE_DEG_S * DEG, "aileron actuator rate limit", "rad/s", 1e-3, 10.0)
    rudder_rate: float = setting(RUDDER_RATE_DEG_S * DEG, "rudder actuator rate limit", "rad/s", 1e-3, 10.0)
    stab_trim_rate: float = setting(STAB_RATE_LOW_SPEED_DEG_S * DEG,
                                    "stabilizer trim rate up to 180 kt (D6-30643 graph 8.3-2)", "rad/s",
                                    1e-5, 1.0)
    stab_trim_rate_high_speed: float = setting(
        STAB_RATE_HIGH_SPEED_DEG_S * DEG, "stabilizer trim rate from 250 kt", "rad/s", 1e-5, 1.0)
    gear_transit_time: float = setting(GEAR_TRANSIT_TIME_S, "gear up <-> down time", "s", 0.1, 120.0)
    outboard_aileron_unlock_flap: float = setting(
        OUTBOARD_AILERON_UNLOCK_FLAP_DEG * DEG,
        "flap angle at which the outboard ailerons are fully unlocked",
        "rad", 0.0, 30 * DEG)
    init_elevator: float = setting(0.0, "elevator at the start", "rad", *LIMITS["elevator"])
    init_column: float = setting(0.0, "column at a trimmed start: the elevator starts at its command", "1",
                                 -1.0, 1.0)
    init_stabilizer: float = setting(0.0, "stabilizer at the start", "rad", *LIMITS["stabilizer"])
    init_flaps: float = setting(0.0, "flaps at the start", "rad", *LIMITS["flaps"])
    init_gear: float = setting(0.0, "gear at the start (0 up, 1 down)", "1", 0.0, 1.0)
    jam_surface: str = setting(
        "", "jammed surface: '' (none), elevator, stabilizer, rudder, aileron (all four), "
        "aileron_left_inboard, ... _right_outboard")
    jam_time: float = setting(0.0, "time of the jam (negative: never)", "s", *TIME_RANGE)
    jam_value: float = setting(0.0, "jammed position (aileron: right wing)", "rad", -30 * DEG, 30 * DEG)
    jam_hold_current: bool = setting(False, "1: jam where the surface is at jam_time", low=0, high=1)
    rudder_hardover_time: float = setting(
        -1.0, "time of the rudder hardover (negative: never)", "s", *TIME_RANGE)
    rudder_hardover_rate: float = setting(
        RUDDER_HARDOVER_RATE_DEG_S * DEG, "hardover rate", "rad/s", 1e-4, 10.0)
    rudder_hardover_target: float = setting(RUDDER_HARDOVER_TARGET_DEG * DEG,
                                            "hardover end position (+ = trailing edge left, nose left)",
                                            "rad", *LIMITS["rudder"])
    stab_runaway_time: float = setting(
        -1.0, "time of the stabilizer runaway (negative: never)", "s", *TIME_RANGE)
    stab_runaway_direction: int = setting(
        1, "+1 nose up (to -12 deg), -1 nose down (to +3 deg)", low=-1, high=1)
    stab_runaway_rate: float = setting(0.0, "runaway rate (0: the trim-rate schedule)", "rad/s", 0.0, 1.0)
    stab_runaway_end_time: float = setting(
        -1.0, "stabilizer trim cutout: the runaway stops, trim works again (negative: never)", "s",
        *TIME_RANGE)

    def validate(self) -> None:
        """Raise ValueError naming the parameter when a value is not usable."""
        for name in ("elevator_rate", "aileron_rate", "rudder_rate", "stab_trim_rate",
                     "stab_trim_rate_high_speed", "gear_transit_time", "rudder_hardover_rate"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"parameter '{name}' = {getattr(self, name)} must be positive")
        if self.stab_runaway_rate < 0.0:
            raise ValueError(f"parameter 'stab_runaway_rate' = {self.stab_runaway_rate} must be >= 0")
        if self.jam_surface not in JAM_SURFACES:
            raise ValueError(f"parameter 'jam_surface' = '{self.jam_surface}' is not one of "
                             + ", ".join(repr(s) for s in JAM_SURFACES))
        if 0.0 <= self.stab_runaway_end_time <= self.stab_runaway_time:
            raise ValueError(f"parameter 'stab_runaway_end_time' = {self.stab_runaway_end_time:g} must be "
                             f"after stab_runaway_time = {self.stab_runaway_time:g} (or negative: never)")
        if self.stab_runaway_direction not in (-1, 1):
            raise ValueError(f"parameter 'stab_runaway_direction' = {self.stab_runaway_direction} "
                             "must be +1 (nose up) or -1 (nose down)")
        for name, surface in (("init_elevator", "elevator"), ("init_stabilizer", "stabilizer"),
                              ("init_flaps", "flaps"), ("init_gear", "gear"),
                              ("rudder_hardover_target", "rudder")):
            _check_within(name, getattr(self, name), LIMITS[surface])
        if not -1.0 <= self.init_column <= 1.0:
            raise ValueError(f"parameter 'init_column' = {self.init_column:g} outside [-1, 1]")
        if (self.init_column != 0.0 and self.init_elevator != 0.0
                and abs(elevator_command(self.init_column) - self.init_elevator) > 1e-9):
            raise ValueError(f"parameters 'init_elevator' = {self.init_elevator:g} rad and 'init_column' = "
                             f"{self.init_column:g} disagree; set one of them")
        if self.jam_surface and self.jam_surface != "aileron" and not self.jam_hold_current:
            _check_within("jam_value", self.jam_value, LIMITS[self.jam_surface])


def _check_within(name: str, value: float, limits: tuple[float, float]) -> None:
    if not limits[0] - 1e-12 <= value <= limits[1] + 1e-12:
        raise ValueError(f"parameter '{name}' = {value:g} outside the surface limits "
                         f"[{limits[0]:g}, {limits[1]:g}]")


def _active(start_time: float, time: float) -> bool:
    return start_time >= 0.0 and time >= start_time - 1e-9


class ControlsModel:
    """State and step of the flight-control system (plain Python, no FMI)."""

    def __init__(self, tables: FcsTables, parameters: ControlsParameters | None = None,
                 position: dict | None = None) -> None:
        """``position``: the dict the surface positions [rad; gear 0-1] are kept in, by their ICD
        names (a facade passes its attribute dict); a new one if None."""
        self.tables = tables
        self.parameters = parameters or ControlsParameters()
        self.parameters.validate()
        self.position = {} if position is None else position
        self.position.update(dict.fromkeys(SURFACES, 0.0))
        self._jam_targets: dict[str, float] | None = None
        self.failure_active = 0
        p = self.parameters
        #: Unfailed actuator rate limits [rad/s] (tables and parameters are fixed for a model).
        self._rates: dict[str, float] = {
            "elevator": p.elevator_rate, "rudder": p.rudder_rate, **dict.fromkeys(AILERONS, p.aileron_rate),
            **{name: float(rate) for name, rate in zip(SPOILERS, tables.spoiler_rates, strict=True)}}
        self._flap_positions = array("d", [float(v) for v in tables.flap_positions])
        self._flap_rates = array("d", [float(v) for v in tables.flap_rates])
        #: per surface of COMMANDED: unfailed rate limit [rad/s] and position limits [rad]
        self._command_rates = array("d", [self._rates[name] for name in COMMANDED])
        self._command_lows = array("d", [LIMITS[name][0] for name in COMMANDED])
        self._command_highs = array("d", [LIMITS[name][1] for name in COMMANDED])
        self._flap_low, self._flap_high = LIMITS["flaps"]
        self._stab_low, self._stab_high = LIMITS["stabilizer"]
        #: the parameters the step reads (fixed for a model)
        self._gear_rate = 1.0 / p.gear_transit_time
        self._stab_trim_rate = p.stab_trim_rate
        self._stab_trim_rate_high_speed = p.stab_trim_rate_high_speed
        self._outboard_aileron_unlock_flap = p.outboard_aileron_unlock_flap
        self._jam_configured = bool(p.jam_surface)
        self._jam_time = p.jam_time
        self._rudder_hardover_time = p.rudder_hardover_time
        self._stab_runaway_time = p.stab_runaway_time
        self._stab_runaway_end_time = p.stab_runaway_end_time
        self._stab_runaway_rate = p.stab_runaway_rate
        self._stab_runaway_stop = self._stab_low if p.stab_runaway_direction > 0 else self._stab_high
        #: the spoiler schedule's lookups and the last (handle, wheel) and its panel commands [rad]
        self._spoiler_schedule = tables.spoiler_schedule()
        self._handle_full_deg = tables.handle_full_deg
        self._wheel_full_deg = tables.wheel_full_deg
        self._spoilers_known = False
        self._last_handle = 0.0
        self._last_wheel = 0.0
        self._spoiler_command = spoiler_command_buffer()

    # ------------------------------------------------------------------ commands
    def stab_trim_rate(self, inputs: ControlInputs) -> float:
        """Trim rate [rad/s] at the equivalent airspeed (D6-30643 graph 8.3-2 schedule)."""
        return self._trim_rate(inputs.V_tas, inputs.rho)

    def _trim_rate(self, V_tas: float, rho: float) -> float:
        """:meth:`stab_trim_rate` at true airspeed ``V_tas`` [m/s] and density ``rho`` [kg/m3]."""
        root_density_ratio = math.sqrt(rho / RHO_SL)
        eas_kt = V_tas * root_density_ratio / KT_TO_MS
        # numpy.interp over the two breaks, written out (same formula and clamping)
        if eas_kt <= STAB_RATE_BREAK_LOW_KT:
            return self._stab_trim_rate
        if eas_kt >= STAB_RATE_BREAK_HIGH_KT:
            return self._stab_trim_rate_high_speed
        slope = ((self._stab_trim_rate_high_speed - self._stab_trim_rate)
                 / (STAB_RATE_BREAK_HIGH_KT - STAB_RATE_BREAK_LOW_KT))
        return slope * (eas_kt - STAB_RATE_BREAK_LOW_KT) + self._stab_trim_rate

    def commands(self, inputs: ControlInputs, flaps: float) -> dict[str, float]:
        """Unfailed surface commands [rad] from the pilot controls at this flap position."""
        return self._commands(inputs.column, inputs.wheel, inputs.pedal, inputs.speedbrake_handle, flaps)

    def _commands(self, column: float, wheel: float, pedal: float, speedbrake_handle: float,
                  flaps: float) -> dict[str, float]:
        gain = outboard_aileron_gain(flaps, self._outboard_aileron_unlock_flap)
        left_in, left_out, right_in, right_out = aileron_command_values(wheel, gain)
        self._update_spoiler_commands(speedbrake_handle, wheel)
        spoilers = self._spoiler_command
        return {
            "elevator": elevator_command(column),
            "aileron_left_inboard": left_in,
            "aileron_left_outboard": left_out,
            "aileron_right_inboard": right_in,
            "aileron_right_outboard": right_out,
            **dict(zip(SPOILERS, spoilers, strict=True)),
            "rudder": rudder_command(pedal),
        }

    def _update_spoiler_commands(self, speedbrake_handle: float, wheel: float) -> None:
        """``_spoiler_command``: the panel 1..12 commands [rad] (:meth:`FcsTables.spoiler_command_values`)
        at this handle and wheel, computed again only when either moved."""
        if self._spoilers_known and speedbrake_handle == self._last_handle and wheel == self._last_wheel:
            return
        self._spoiler_schedule.commands_into(speedbrake_handle * self._handle_full_deg,
                                             wheel * self._wheel_full_deg, self._spoiler_command)
        self._last_handle = speedbrake_handle
        self._last_wheel = wheel
        self._spoilers_known = True

    def _jam_target_values(self) -> dict[str, float]:
        p = self.parameters
        surfaces = AILERONS if p.jam_surface == "aileron" else (p.jam_surface,)
        if p.jam_hold_current:
            return {s: self.position[s] for s in surfaces}
        if p.jam_surface == "aileron":
            return {s: clip(p.jam_value if "right" in s else -p.jam_value, LIMITS[s]) for s in surfaces}
        return {p.jam_surface: clip(p.jam_value, LIMITS[p.jam_surface])}

    def _update_failures(self, time: float) -> dict[str, float]:
        self.failure_active = 0
        if self._jam_configured and _active(self._jam_time, time):
            if self._jam_targets is None:
                self._jam_targets = self._jam_target_values()
            self.failure_active |= FAILURE_JAM
        if _active(self._rudder_hardover_time, time):
            self.failure_active |= FAILURE_RUDDER_HARDOVER
        if _active(self._stab_runaway_time, time) and not _active(self._stab_runaway_end_time, time):
            self.failure_active |= FAILURE_STAB_RUNAWAY
        return self._jam_targets if self.failure_active & FAILURE_JAM else _NO_JAM

    # ------------------------------------------------------------------ life cycle
    def initialize(self, inputs: ControlInputs, time: float = 0.0) -> None:
        """Start from the init_* parameters; the other surfaces at their commanded positions.

        The elevator starts at ``init_elevator``, or at the command of ``init_column`` when
        that is set (the column of a trimmed start, so the first step has no transient).

        Failures active at the start time start in their failed position.
        """
        p = self.parameters
        elevator = elevator_command(p.init_column) if p.init_column != 0.0 else p.init_elevator
        self.position.update(elevator=elevator, stabilizer=p.init_stabilizer,
                             flaps=p.init_flaps, gear=p.init_gear)
        commands = self.commands(inputs, p.init_flaps)
        commands.pop("elevator")
        for name, value in commands.items():
            self.position[name] = clip(value, LIMITS[name])
        self._jam_targets = None
        jammed = self._update_failures(time)
        for name, value in jammed.items():
            self.position[name] = value
        if self.failure_active & FAILURE_RUDDER_HARDOVER and "rudder" not in jammed:
            self.position["rudder"] = p.rudder_hardover_target

    def step(self, time: float, dt: float, inputs: ControlInputs) -> None:
        """Advance every actuator from time to time + dt with the inputs held."""
        self.advance(time, dt, inputs.column, inputs.wheel, inputs.pedal, inputs.stab_trim_cmd,
                     inputs.speedbrake_handle, inputs.flap_lever, inputs.gear_lever, inputs.V_tas, inputs.rho)

    def step_from(self, time: float, dt: float, inputs: dict) -> None:
        """:meth:`step` with the inputs read from the dict ``inputs`` by their names
        (:data:`INPUT_NAMES`); writes ``failure_active`` into it (the positions are in ``position``)."""
        self.advance(time, dt, inputs["column"], inputs["wheel"], inputs["pedal"], inputs["stab_trim_cmd"],
                     inputs["speedbrake_handle"], inputs["flap_lever"], inputs["gear_lever"],
                     inputs["V_tas"], inputs["rho"])
        inputs["failure_active"] = self.failure_active

    def advance(self, time: float, dt: float, column: float, wheel: float, pedal: float,
                stab_trim_cmd: float, speedbrake_handle: float, flap_lever: float, gear_lever: float,
                V_tas: float, rho: float) -> None:
        """:meth:`step` with the inputs as floats (the fields of ``ControlInputs``)."""
        pos = self.position
        jammed = self._update_failures(time)

        flaps = flap_traverse(pos["flaps"], flap_lever, dt, self._flap_positions, self._flap_rates)
        flaps = min(max(flaps, self._flap_low), self._flap_high)    # clip(flaps, LIMITS["flaps"])
        pos["flaps"] = flaps
        gear_command = 1.0 if gear_lever >= 0.5 else 0.0
        pos["gear"] = rate_limited(pos["gear"], gear_command, self._gear_rate, dt)
        self._step_stabilizer(dt, stab_trim_cmd, self._trim_rate(V_tas, rho), jammed)

        if jammed or self.failure_active & FAILURE_RUDDER_HARDOVER:
            self._actuate_failed(dt, self._commands(column, wheel, pedal, speedbrake_handle, flaps), jammed)
            return
        # the unfailed commands (as _commands), each surface moved at once
        gain = outboard_aileron_gain(flaps, self._outboard_aileron_unlock_flap)
        left_in, left_out, right_in, right_out = aileron_command_values(wheel, gain)
        self._update_spoiler_commands(speedbrake_handle, wheel)
        spoilers = self._spoiler_command
        rates, lows, highs = self._command_rates, self._command_lows, self._command_highs
        _actuate(pos, "elevator", elevator_command(column), rates[0], lows[0], highs[0], dt)
        _actuate(pos, "aileron_left_inboard", left_in, rates[1], lows[1], highs[1], dt)
        _actuate(pos, "aileron_left_outboard", left_out, rates[2], lows[2], highs[2], dt)
        _actuate(pos, "aileron_right_inboard", right_in, rates[3], lows[3], highs[3], dt)
        _actuate(pos, "aileron_right_outboard", right_out, rates[4], lows[4], highs[4], dt)
        for k in range(N_SPOILERS):
            _actuate(pos, SPOILERS[k], spoilers[k], rates[5 + k], lows[5 + k], highs[5 + k], dt)
        last = 5 + N_SPOILERS
        _actuate(pos, "rudder", rudder_command(pedal), rates[last], lows[last], highs[last], dt)

    def _actuate_failed(self, dt: float, commands: dict, jammed: dict) -> None:
        """Move the commanded surfaces with a jam or a rudder hardover active."""
        p = self.parameters
        rates = dict(self._rates)  # failures change some rates: a copy, the unfailed ones stay
        if self.failure_active & FAILURE_RUDDER_HARDOVER:
            commands["rudder"] = p.rudder_hardover_target
            rates["rudder"] = p.rudder_hardover_rate
        for name, value in jammed.items():
            if name in commands:
                commands[name] = value
                rates[name] = p.rudder_rate if name == "rudder" else rates[name]
        pos = self.position
        for name, command in commands.items():
            low, high = LIMITS[name]
            _actuate(pos, name, command, rates[name], low, high, dt)

    def _step_stabilizer(self, dt: float, stab_trim_cmd: float, rate: float, jammed: dict) -> None:
        """The stabilizer over dt: trim at ``rate`` [rad/s], or its failure (jam, runaway)."""
        stab = self.position["stabilizer"]
        if "stabilizer" in jammed:
            stab = rate_limited(stab, jammed["stabilizer"], rate, dt)
        elif self.failure_active & FAILURE_STAB_RUNAWAY:
            # to the stop of its direction (nose up = trailing edge up = the low stop)
            stab = rate_limited(stab, self._stab_runaway_stop, self._stab_runaway_rate or rate, dt)
        else:
            stab -= stab_trim_cmd * rate * dt                       # +1 = nose-up trim = negative
        self.position["stabilizer"] = min(max(stab, self._stab_low), self._stab_high)  # clip(stab, limits)


def _actuate(pos: dict, name: str, command: float, rate: float, low: float, high: float, dt: float) -> None:
    """pos[name] = clip(rate_limited(pos[name], command, rate, dt), (low, high)), written out (twenty
    surfaces a step: the two calls cost more than the arithmetic)."""
    position = pos[name]
    travel = rate * dt
    delta = command - position
    if abs(delta) <= travel:
        position = command
    else:
        position += travel if delta > 0.0 else -travel
    pos[name] = min(max(position, low), high)

"""FMU facade of the recovery pilot (variables and do_step only; physics in upset_pilot)."""

from __future__ import annotations

import math
import operator

from upset_common.facade import UnitSlave
from upset_pilot.human import HUMAN_INPUTS, MANUAL_ON, human_controls
from upset_pilot.laws import DEG, RHO_SL
from upset_pilot.pilot import Phase, PilotCore, PilotSettings
from upset_pilot.recognition import AircraftState, Thresholds
from upset_pilot.script import ControlScript, ScriptError

STATE_INPUTS: tuple[tuple[str, str, float], ...] = (
    ("alpha", "rad", 0.0), ("beta", "rad", 0.0), ("V_tas", "m/s", 80.0), ("p", "rad/s", 0.0),
    ("q", "rad/s", 0.0), ("r", "rad/s", 0.0), ("phi", "rad", 0.0), ("theta", "rad", 0.0),
    ("psi", "rad", 0.0), ("gamma", "rad", 0.0), ("nz", "1", 1.0), ("altitude", "m", 300.0),
    ("vel_down", "m/s", 0.0), ("stabilizer", "rad", 0.0),
)
CONTROL_OUTPUTS: tuple[str, ...] = (
    "column", "wheel", "pedal", "stab_trim_cmd", "speedbrake_handle", "flap_lever", "gear_lever",
)
THROTTLE_OUTPUTS: tuple[str, ...] = tuple(f"throttle_{n}" for n in range(1, 5))
_read_controls = operator.attrgetter(*CONTROL_OUTPUTS)


class Pilot(UnitSlave):
    """Automated upset-recovery pilot (scripted entry, recognition, recovery)."""

    unit_name = "pilot"
    description = "Recovery pilot: scripted upset entry, upset recognition and AURTA/AC 120-109 recovery"

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        for name, unit, start in STATE_INPUTS:
            self.add_input(name, start, unit, f"aircraft state: {name}")
        self.add_input("rho", RHO_SL, "kg/m3", "air density, for the equivalent airspeed", 0.01, 2.0)
        self.add_string_parameter("script", "", "JSON time tables of the scripted controls")
        defaults = PilotSettings()
        thresholds = Thresholds()
        self.add_parameter("script_end_time", defaults.script_end_time, "s", "scripted part ends", 0.0)
        self.add_parameter("script_abort_bank", defaults.script_abort_bank, "rad",
                           "a bank beyond this ends the scripted part early (pi: never)", 0.0, math.pi)
        self.add_parameter("reaction_delay", defaults.reaction_delay, "s", "recognition to action", 0.0, 30.0)
        self.add_parameter("reference_airspeed", defaults.reference_airspeed, "m/s",
                           "airspeed to recover to", 30.0, 300.0)
        self.add_integer_parameter("recovery_enabled", 1, "1: recover after the script, 0: hold", 0, 1)
        self.add_parameter("aggressiveness", defaults.aggressiveness, "1", "scales commanded rates", 0.1, 3.0)
        self.add_parameter("nz_max", defaults.nz_max, "1", "pull load-factor limit [g]", 1.0, 4.0)
        self.add_parameter("nz_min", defaults.nz_min, "1", "push load-factor limit [g]", -1.0, 1.0)
        self.add_parameter("unload_nz", defaults.unload_nz, "1", "load factor while rolling [g]", -1.0, 1.5)
        self.add_parameter("stick_shaker_alpha", thresholds.stick_shaker_alpha, "rad",
                           "stick-shaker angle of attack", 5 * DEG, 40 * DEG)
        self.add_parameter("alpha_margin", defaults.alpha_margin, "rad", "alpha limit below the shaker",
                           0.0, 10 * DEG)
        self.add_parameter("climb_pitch", defaults.climb_pitch, "rad", "recovered climb pitch", 0.0, 20 * DEG)
        self.add_parameter("windshear_pitch", defaults.windshear_pitch, "rad", "windshear escape pitch",
                           0.0, 25 * DEG)
        self.add_parameter("stab_recovery_target", defaults.stab_recovery_target, "rad",
                           "trim nose-down to this stabilizer angle", -12 * DEG, 3 * DEG)
        self.add_parameter("thrust_reduction_time", defaults.thrust_reduction_time, "s",
                           "idle thrust at the start of a stall recovery", 0.0, 30.0)
        self.add_parameter("speedbrake_airspeed", defaults.speedbrake_airspeed, "m/s",
                           "EAS above which a nose-low recovery uses the speed brakes", 30.0, 400.0)
        self.add_parameter("climb_throttle", defaults.climb_throttle, "1",
                           "throttle base of the climb after a stall or windshear recovery", 0.0, 1.0)
        self.add_parameter("asymmetric_thrust_delay", defaults.asymmetric_thrust_delay, "s",
                           "full wheel held this long before asymmetric thrust (rudder upset)", 0.0, 30.0)
        self.add_parameter("trim_relief_column", defaults.trim_relief_column, "1",
                           "column off trim that makes the pilot trim to relieve it", 0.02, 1.0)
        self.add_parameter("alpha_lead_time", defaults.alpha_lead_time, "s",
                           "alpha judged by alpha + lead x alpha rate (no pull while stalled)", 0.0, 5.0)
        self.add_integer_parameter("approach_mode", 0,
                                   "1: autopilot approach (flight path, airspeed) until an upset", 0, 1)
        self.add_parameter("approach_flight_path", defaults.approach_flight_path, "rad",
                           "flight-path angle the approach holds", -10 * DEG, 0.0)
        self.add_parameter("windshear_airspeed_loss", thresholds.windshear_airspeed_loss, "m/s",
                           "windshear: airspeed loss below the reference speed", 0.0, 50.0)
        self.add_parameter("windshear_sink_deviation", 1000.0, "m/s",
                           "windshear: sink rate beyond the approach's (1000 = criterion off)", 0.0, 1000.0)
        self.add_parameter("windshear_airspeed_gain", 1000.0, "m/s",
                           "windshear: airspeed gain above the reference speed (1000 = criterion off)",
                           0.0, 1000.0)
        for name in ("trim_column", "trim_wheel", "trim_pedal"):
            self.add_parameter(name, 0.0, "1", f"{name[5:]} at the trimmed start", -1.0, 1.0)
        self.add_parameter("trim_throttle", defaults.trim_throttle, "1", "throttle at the trimmed start",
                           0.0, 1.0)
        self.add_parameter("init_flap_lever", 0.0, "rad", "flap lever at the start", 0.0, 30 * DEG)
        self.add_parameter("init_gear_lever", 0.0, "1", "gear lever at the start", 0.0, 1.0)
        for name in CONTROL_OUTPUTS:
            self.add_output(name, 0.0, "rad" if name == "flap_lever" else "1", f"pilot control {name}")
        for n in range(1, 5):
            self.add_output(f"throttle_{n}", defaults.trim_throttle, "1", f"throttle of engine {n}")
        self.add_integer_output("phase", 0, "recovery phase (upset_pilot.pilot.Phase)")
        self.add_integer_output("upset_kind", 0, "recognised upset (upset_pilot.recognition.Upset)")
        self.add_integer_output("stick_shaker", 0, "1 while alpha exceeds the stick-shaker alpha")
        self._add_human_inputs()
        self.core: PilotCore | None = None

    def _add_human_inputs(self) -> None:
        """``manual_control`` (>= 0.5: a human flies) and the human's controls ``manual_<control>``."""
        self.add_input("manual_control", 0.0, "1", "0: the unit's own pilot flies, 1: a human flies "
                       "(the outputs are the manual_* inputs)", 0.0, 1.0)
        for name, (low, high, unit) in HUMAN_INPUTS.items():
            self.add_input(f"manual_{name}", max(low, 0.0), unit, f"human pilot's {name}", low, high)

    def enter_initialization_mode(self) -> None:
        """Parameters are final: publish the trimmed controls so the master can propagate them."""
        self._start_core()

    def exit_initialization_mode(self) -> None:
        """Inputs may have changed during initialization: start again from them."""
        self._start_core()

    def _start_core(self) -> None:
        try:
            script = ControlScript.from_json(self.script, {
                "column": self.trim_column, "wheel": self.trim_wheel, "pedal": self.trim_pedal,
                "throttle": self.trim_throttle, "flap_lever": self.init_flap_lever,
                "gear_lever": self.init_gear_lever, "stab_trim_cmd": 0.0, "speedbrake_handle": 0.0})
        except ScriptError as exc:
            self.fail(f"parameter 'script': {exc}")
        settings = PilotSettings(
            script_end_time=self.script_end_time, script_abort_bank=self.script_abort_bank,
            reaction_delay=self.reaction_delay,
            reference_airspeed=self.reference_airspeed, recovery_enabled=bool(self.recovery_enabled),
            aggressiveness=self.aggressiveness, nz_max=self.nz_max, nz_min=self.nz_min,
            unload_nz=self.unload_nz, alpha_margin=self.alpha_margin, climb_pitch=self.climb_pitch,
            windshear_pitch=self.windshear_pitch, stab_recovery_target=self.stab_recovery_target,
            thrust_reduction_time=self.thrust_reduction_time, speedbrake_airspeed=self.speedbrake_airspeed,
            climb_throttle=self.climb_throttle,
            asymmetric_thrust_delay=self.asymmetric_thrust_delay,
            trim_relief_column=self.trim_relief_column, alpha_lead_time=self.alpha_lead_time,
            approach_mode=bool(self.approach_mode), approach_flight_path=self.approach_flight_path,
            trim_column=self.trim_column,
            trim_wheel=self.trim_wheel, trim_pedal=self.trim_pedal, trim_throttle=self.trim_throttle,
            init_flap_lever=self.init_flap_lever, init_gear_lever=self.init_gear_lever,
            thresholds=Thresholds(stick_shaker_alpha=self.stick_shaker_alpha,
                                  windshear_airspeed_loss=self.windshear_airspeed_loss,
                                  windshear_sink_deviation=self.windshear_sink_deviation,
                                  windshear_airspeed_gain=self.windshear_airspeed_gain))
        self.core = PilotCore(settings, script)
        self._publish(self.core.step(0.0, 0.0, self._state(), self.stabilizer))

    def do_step(self, current_time: float, step_size: float) -> bool:
        controls = self.core.step(current_time + step_size, step_size, self._state(), self.stabilizer)
        if self.manual_control >= MANUAL_ON:
            controls = human_controls({name: getattr(self, f"manual_{name}") for name in HUMAN_INPUTS})
        self._publish(controls)
        return True

    def _state(self) -> AircraftState:
        return AircraftState(self.alpha, self.beta, self.V_tas, self.p, self.q, self.r, self.phi,
                             self.theta, self.gamma, self.nz, self.altitude, self.vel_down, self.rho)

    def _publish(self, controls) -> None:
        values = _read_controls(controls)
        attributes = self.__dict__
        attributes.update(zip(CONTROL_OUTPUTS, values, strict=True))
        attributes.update(zip(THROTTLE_OUTPUTS, controls.throttle))  # noqa: B905 (1..4 as before)
        core = self.core
        self.phase = int(Phase.HUMAN if self.manual_control >= MANUAL_ON else core.phase)
        self.upset_kind = int(core.upset)
        self.stick_shaker = int(core.stick_shaker)
        if not math.isfinite(sum(values)):  # a NaN or infinity in any of them
            self.fail("a control output became non-finite")

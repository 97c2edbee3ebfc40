"""FMU facade of the recovery pilot (variables and do_step only; physics in upset_pilot)."""

from __future__ import annotations

from upset_common.facade import UnitSlave
from upset_pilot.human import HUMAN_INPUTS, MANUAL_ON, human_controls
from upset_pilot.pilot import Phase, PilotCore, PilotSettings
from upset_pilot.recognition import Thresholds
from upset_pilot.script import ControlScript, ScriptError

#: Inputs (unit, range and start value from upset_common.signals).
STATE_INPUTS: tuple[str, ...] = ("alpha", "beta", "V_tas", "p", "q", "r", "phi", "theta", "psi", "gamma",
                                 "nz", "altitude", "vel_down", "stabilizer")
CONTROL_OUTPUTS: tuple[str, ...] = (
    "column", "wheel", "pedal", "stab_trim_cmd", "speedbrake_handle", "flap_lever", "gear_lever",
)
THROTTLE_OUTPUTS: tuple[str, ...] = tuple(f"throttle_{n}" for n in range(1, 5))


class Pilot(UnitSlave):
    """Automated upset-recovery pilot (scripted entry, recognition, recovery)."""

    unit_name = "pilot"
    description = "Recovery pilot: scripted upset entry, upset recognition and AURTA/AC 120-109 recovery"

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        for name in STATE_INPUTS:
            self.add_signal_input(name, f"aircraft state: {name}")
        self.add_signal_input("rho", "air density, for the equivalent airspeed")
        self.add_string_parameter("script", "", "JSON time tables of the scripted controls")
        self.add_parameters_from(PilotSettings)
        self.add_parameters_from(Thresholds)
        defaults = PilotSettings()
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

    def start(self) -> None:
        """Start the core from the parameters and publish the controls at the start time."""
        thresholds = Thresholds(**self.settings_values(Thresholds))
        settings = PilotSettings(**self.settings_values(PilotSettings), thresholds=thresholds)
        try:
            script = ControlScript.from_json(self.script, {
                "column": self.trim_column, "wheel": self.trim_wheel, "pedal": self.trim_pedal,
                "throttle": self.trim_throttle, "flap_lever": self.init_flap_lever,
                "gear_lever": self.init_gear_lever, "stab_trim_cmd": 0.0, "speedbrake_handle": 0.0})
        except ScriptError as exc:
            self.fail(f"parameter 'script': {exc}")
        self.core = PilotCore(settings, script)
        self.core.step_from(0.0, 0.0, self.__dict__)     # the controls at the start time
        if self.manual_control >= MANUAL_ON:
            self._publish_human()

    def step(self, current_time: float, step_size: float) -> None:
        # the core reads its inputs from the attributes of the same names and writes the outputs there
        self.core.step_from(current_time + step_size, step_size, self.__dict__)
        if self.manual_control >= MANUAL_ON:
            self._publish_human()

    def _publish_human(self) -> None:
        """The human's controls (the ``manual_*`` inputs) as the outputs, the phase ``HUMAN``."""
        controls = human_controls({name: getattr(self, f"manual_{name}") for name in HUMAN_INPUTS})
        attributes = self.__dict__
        attributes.update({name: getattr(controls, name) for name in CONTROL_OUTPUTS})
        attributes.update(zip(THROTTLE_OUTPUTS, controls.throttle, strict=True))
        self.phase = int(Phase.HUMAN)

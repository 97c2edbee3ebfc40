"""FMU facade of the flight-control unit (variables and do_step only; logic in upset_controls)."""

from __future__ import annotations

import functools
from pathlib import Path

from upset_common.facade import UnitSlave
from upset_common.signals import SIGNALS
from upset_controls.constants import TABLES_FILE_NAME
from upset_controls.fcs import SURFACES, ControlInputs, ControlsModel, ControlsParameters
from upset_controls.schedules import FcsTables

#: name, description (unit, range and start value from upset_common.signals).
PILOT_INPUTS: tuple[tuple[str, str], ...] = (
    ("column", "+1 full aft (nose up)"),
    ("wheel", "+1 full right roll"),
    ("pedal", "+1 full right pedal (nose right)"),
    ("stab_trim_cmd", "+1 nose-up trim at the full trim rate"),
    ("speedbrake_handle", "speed-brake handle, 0 down .. 1 up (77 deg of handle)"),
    ("flap_lever", "commanded flap angle"),
    ("gear_lever", "0 up, 1 down (>= 0.5 selects down)"),
)


@functools.lru_cache(maxsize=4)
def _fcs_tables(path: str) -> FcsTables:
    """The FCS tables of an unpacked FMU, read once per process (the master's initialization
    sweep rebuilds the core each time an input changes; a trim instantiates the unit ~25 times)."""
    return FcsTables.load(Path(path))


class Controls(UnitSlave):
    """Boeing 747-100 flight controls: gearings, rate-limited actuators, failure injection."""

    unit_name = "controls"
    description = ("Boeing 747-100 flight-control system: column/wheel/pedal/trim/speed brake/flaps/gear "
                   "to surface positions (thesis Table 3.1 limits, D6-30643 spoiler schedule graph 19.0-10), "
                   "with jam, rudder hardover and stabilizer runaway injection")

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        for name, text in PILOT_INPUTS:
            self.add_signal_input(name, text)
        self.add_signal_input("V_tas", "true airspeed for the trim-rate schedule (0: low-speed rate)")
        self.add_signal_input("rho", "air density for the trim-rate schedule")

        # start values: the default flight condition (upset_common.signals)
        self.add_parameters_from(ControlsParameters, starts={"init_stabilizer": SIGNALS["stabilizer"].start,
                                                             "init_flaps": SIGNALS["flaps"].start})

        for name in SURFACES:
            self.add_output(name, 0.0, "1" if name == "gear" else "rad",
                            "gear position (0 up, 1 down)" if name == "gear" else f"{name} position")
        self.add_integer_output("failure_active", 0, "bit mask: 1 jam, 2 rudder hardover, 4 stab runaway")
        self.core: ControlsModel | None = None
        self._core_step = self._not_started

    def _not_started(self, current_time: float, step_size: float, inputs: dict) -> None:
        self.fail("do_step called before exit_initialization_mode")

    def start(self) -> None:
        """Build the core from the parameters and start it from the current inputs."""
        try:
            tables = _fcs_tables(str(Path(self.resources or ".") / TABLES_FILE_NAME))
            # the core keeps the surface positions in this object's attributes (the outputs)
            self.core = ControlsModel(tables, ControlsParameters(**self.settings_values(ControlsParameters)),
                                      position=self.__dict__)
        except ValueError as exc:
            self.fail(str(exc).removeprefix("controls: "))
        self.core.initialize(self._inputs(), 0.0)
        self.failure_active = int(self.core.failure_active)
        self._core_step = self.core.step_from

    def step(self, current_time: float, step_size: float) -> None:
        """The core steps from the inputs (attributes) and moves the outputs (attributes)."""
        self._core_step(current_time, step_size, self.__dict__)

    def _inputs(self) -> ControlInputs:
        return ControlInputs(self.column, self.wheel, self.pedal, self.stab_trim_cmd, self.speedbrake_handle,
                             self.flap_lever, self.gear_lever, self.V_tas, self.rho)

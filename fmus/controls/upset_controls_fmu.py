"""FMU facade of the flight-control unit (variables and do_step only; logic in upset_controls)."""

from __future__ import annotations

import functools
from pathlib import Path

from upset_common.facade import UnitSlave
from upset_common.signals import SIGNALS
from upset_controls.constants import DEG, TABLES_FILE_NAME
from upset_controls.fcs import LIMITS, SURFACES, ControlInputs, ControlsModel, ControlsParameters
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
TIME_RANGE = (-1.0e6, 1.0e6)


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
        d = ControlsParameters()
        for name, text in PILOT_INPUTS:
            self.add_signal_input(name, text)
        self.add_signal_input("V_tas", "true airspeed for the trim-rate schedule (0: low-speed rate)")
        self.add_signal_input("rho", "air density for the trim-rate schedule")

        for surface in ("elevator", "aileron", "rudder"):
            self.add_parameter(f"{surface}_rate", getattr(d, f"{surface}_rate"), "rad/s",
                               f"{surface} actuator rate limit", 1e-3, 10.0)
        self.add_parameter("stab_trim_rate", d.stab_trim_rate, "rad/s",
                           "stabilizer trim rate up to 180 kt (D6-30643 graph 8.3-2)", 1e-5, 1.0)
        self.add_parameter("stab_trim_rate_high_speed", d.stab_trim_rate_high_speed, "rad/s",
                           "stabilizer trim rate from 250 kt", 1e-5, 1.0)
        self.add_parameter("gear_transit_time", d.gear_transit_time, "s", "gear up <-> down time", 0.1, 120.0)
        self.add_parameter("outboard_aileron_unlock_flap", d.outboard_aileron_unlock_flap, "rad",
                           "flap angle at which the outboard ailerons are fully unlocked", 0.0, 30 * DEG)
        for name, surface, text in (("init_elevator", "elevator", "elevator at the start"),
                                    ("init_stabilizer", "stabilizer", "stabilizer at the start"),
                                    ("init_flaps", "flaps", "flaps at the start")):
            self.add_parameter(name, SIGNALS[surface].start, "rad", text, *LIMITS[surface])
        self.add_parameter("init_gear", 0.0, "1", "gear at the start (0 up, 1 down)", 0.0, 1.0)
        self.add_parameter("init_column", 0.0, "1",
                           "column at a trimmed start: the elevator starts at its command", -1.0, 1.0)

        self.add_string_parameter("jam_surface", "", "jammed surface: '' (none), elevator, stabilizer, "
                                  "rudder, aileron (all four), aileron_left_inboard, ... _right_outboard")
        self.add_parameter("jam_time", d.jam_time, "s", "time of the jam (negative: never)", *TIME_RANGE)
        self.add_parameter("jam_value", d.jam_value, "rad", "jammed position (aileron: right wing)",
                           -30 * DEG, 30 * DEG)
        self.add_integer_parameter("jam_hold_current", 0, "1: jam where the surface is at jam_time", 0, 1)
        self.add_parameter("rudder_hardover_time", d.rudder_hardover_time, "s",
                           "time of the rudder hardover (negative: never)", *TIME_RANGE)
        self.add_parameter("rudder_hardover_rate", d.rudder_hardover_rate, "rad/s", "hardover rate",
                           1e-4, 10.0)
        self.add_parameter("rudder_hardover_target", d.rudder_hardover_target, "rad",
                           "hardover end position (+ = trailing edge left, nose left)", *LIMITS["rudder"])
        self.add_parameter("stab_runaway_time", d.stab_runaway_time, "s",
                           "time of the stabilizer runaway (negative: never)", *TIME_RANGE)
        self.add_integer_parameter("stab_runaway_direction", d.stab_runaway_direction,
                                   "+1 nose up (to -12 deg), -1 nose down (to +3 deg)", -1, 1)
        self.add_parameter("stab_runaway_rate", d.stab_runaway_rate, "rad/s",
                           "runaway rate (0: the trim-rate schedule)", 0.0, 1.0)
        self.add_parameter("stab_runaway_end_time", d.stab_runaway_end_time, "s",
                           "stabilizer trim cutout: the runaway stops, trim works again (negative: never)",
                           *TIME_RANGE)

        for name in SURFACES:
            self.add_output(name, 0.0, "1" if name == "gear" else "rad",
                            "gear position (0 up, 1 down)" if name == "gear" else f"{name} position")
        self.add_integer_output("failure_active", 0, "bit mask: 1 jam, 2 rudder hardover, 4 stab runaway")
        self.core: ControlsModel | None = None

    def start(self) -> None:
        """Build the core from the parameters and start it from the current inputs."""
        names = [f for f in ControlsParameters.__dataclass_fields__]
        values = {name: getattr(self, name) for name in names}
        values["jam_hold_current"] = bool(values["jam_hold_current"])
        try:
            tables = _fcs_tables(str(Path(self.resources or ".") / TABLES_FILE_NAME))
            self.core = ControlsModel(tables, ControlsParameters(**values))
        except ValueError as exc:
            self.fail(str(exc).removeprefix("controls: "))
        self.core.initialize(self._inputs(), 0.0)
        self._publish()

    def step(self, current_time: float, step_size: float) -> None:
        self.core.step(current_time, step_size, self._inputs())
        self._publish()

    def _inputs(self) -> ControlInputs:
        return ControlInputs(self.column, self.wheel, self.pedal, self.stab_trim_cmd, self.speedbrake_handle,
                             self.flap_lever, self.gear_lever, self.V_tas, self.rho)

    def _publish(self) -> None:
        self.__dict__.update(self.core.position)  # the outputs are plain attributes named like the surfaces
        self.failure_active = int(self.core.failure_active)

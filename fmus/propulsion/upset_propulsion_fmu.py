"""FMU facade of the four-engine propulsion unit (variables and do_step only; physics in upset_propulsion)."""

from __future__ import annotations

from pythonfmu import Fmi2Causality, Fmi2Variability, Integer

from upset_common.facade import UnitSlave, VariableMeta
from upset_propulsion.constants import N_ENGINES, default_engine_positions_m
from upset_propulsion.engines import PropulsionModel, PropulsionParameters

ENGINES = range(1, N_ENGINES + 1)
FORCE_OUTPUTS = (("fx", "N"), ("fy", "N"), ("fz", "N"), ("mx", "N.m"), ("my", "N.m"), ("mz", "N.m"))
THROTTLE_NAMES = tuple(f"throttle_{n}" for n in ENGINES)
FAILED_NAMES = tuple(f"engine_failed_{n}" for n in ENGINES)


class Propulsion(UnitSlave):
    """Four JT9D turbofans: spool lag, thrust lapse and ratings, forces and moments about the CG."""

    unit_name = "propulsion"
    description = ("Boeing 747-100 propulsion: 4 x JT9D-7, first-order spool lag, high-bypass thrust "
                   "lapse (Mattingly eq. 2.53 at low Mach, JSBSim JT9D-3 deck fit at cruise Mach), "
                   "take-off / max-continuous / max-cruise ratings, thrust-line geometry -> body "
                   "forces/moments at the CG")

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        for n in ENGINES:
            self.add_signal_input(f"throttle_{n}", f"throttle of engine {n} (0 idle .. 1 max)")
        self.add_signal_input("V_tas", "true airspeed")
        self.add_signal_input("rho", "air density")
        self.add_signal_input("speed_of_sound", "speed of sound")

        self.add_parameters_from(PropulsionParameters)
        for n, position in zip(ENGINES, default_engine_positions_m(), strict=True):
            for axis, value, bound in zip("xyz", position, (50.0, 50.0, 20.0), strict=True):
                self.add_parameter(f"engine_{axis}_{n}", value, "m",
                                   f"engine {n} thrust point from the CG, body {axis}", -bound, bound)
        for n in ENGINES:
            self._add_tunable_flag(f"engine_failed_{n}",
                                   f"1: engine {n} fails (zero thrust); tunable, may be set during a run")
        self.add_parameter("init_throttle", -1.0, "1",
                           "throttle the engines are spooled to at the start (all four); negative: "
                           "in equilibrium with the throttle inputs at initialization", -1.0, 1.0)

        for n in ENGINES:
            self.add_output(f"thrust_{n}", 0.0, "N", f"thrust of engine {n}")
        for name, unit in FORCE_OUTPUTS:
            self.add_output(name, 0.0, unit, f"propulsive {name} in body axes about the CG")
        self.core: PropulsionModel | None = None

    def _add_tunable_flag(self, name: str, description: str) -> None:
        """A tunable 0/1 Integer parameter (the base's add_integer_parameter declares fixed ones)."""
        setattr(self, name, 0)
        self.register_variable(Integer(name, causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.tunable, description=description,
                                       setter=self._integer_setter(name, 0, 1)))
        self._meta[name] = VariableMeta(name, "parameter")

    def start(self) -> None:
        """Build the core from the parameters and start it from the current inputs."""
        parameters = PropulsionParameters(
            **self.settings_values(PropulsionParameters),
            positions=tuple((getattr(self, f"engine_x_{n}"), getattr(self, f"engine_y_{n}"),
                             getattr(self, f"engine_z_{n}")) for n in ENGINES),
            failed=self._failed_flags())
        try:
            self.core = PropulsionModel(parameters)
        except ValueError as exc:
            self.fail(str(exc))
        self._failed_version = self.parameter_version
        start = self._throttles() if self.init_throttle < 0.0 else [self.init_throttle] * N_ENGINES
        self.core.initialize(start, 0.0)
        self.core.write_outputs(self.__dict__)

    def step(self, current_time: float, step_size: float) -> None:
        """The core steps from the inputs (attributes) and writes the outputs into the attributes."""
        if self._failed_version != self.parameter_version:  # a failure flag may have been set
            self.core.set_failed(self._failed_flags())
            self._failed_version = self.parameter_version
        self.core.step_from(current_time, step_size, self.__dict__)

    def _failed_flags(self) -> tuple[bool, ...]:
        return tuple(bool(getattr(self, name)) for name in FAILED_NAMES)

    def _throttles(self) -> list[float]:
        attributes = self.__dict__
        return [attributes[name] for name in THROTTLE_NAMES]

"""FMI 2.0 co-simulation facade of the eom unit (6-DOF rigid body, thesis section 3.2).

Variables as in docs/icd.md section Eom. No direct feedthrough: every output is
computed at the end of ``do_step`` (or at ``exit_initialization_mode``) from the
state and the inputs held over the step. Errors (bad parameters, non-finite
inputs, a non-finite state) raise with a message naming the unit and variable;
pythonfmu reports them as fmi2Fatal with the message in the FMU log.
"""

from __future__ import annotations

from upset_common.facade import UnitSlave
from upset_eom.rigid_body import FORCE_INPUTS, MOMENT_INPUTS, WIND_INPUTS, EomError, EomOutputs, RigidBodyEom
from upset_eom.settings import EomSettings

_OUTPUTS: tuple[tuple[str, str, str], ...] = (
    ("pos_north", "m", "position north of the origin"),
    ("pos_east", "m", "position east of the origin"),
    ("pos_down", "m", "position down (negative above ground)"),
    ("altitude", "m", "height above the flat ground, -pos_down (negative: below ground)"),
    ("vel_north", "m/s", "ground velocity, north"),
    ("vel_east", "m/s", "ground velocity, east"),
    ("vel_down", "m/s", "ground velocity, down"),
    ("u", "m/s", "air-relative velocity, body x"),
    ("v", "m/s", "air-relative velocity, body y"),
    ("w", "m/s", "air-relative velocity, body z"),
    ("V_tas", "m/s", "true airspeed"),
    ("alpha", "rad", "angle of attack atan2(w, u)"),
    ("beta", "rad", "sideslip asin(v / V_tas)"),
    ("alpha_dot", "rad/s", "rate of alpha (inputs held over the step)"),
    ("beta_dot", "rad/s", "rate of beta (inputs held over the step)"),
    ("p", "rad/s", "body roll rate"),
    ("q", "rad/s", "body pitch rate"),
    ("r", "rad/s", "body yaw rate"),
    ("p_dot", "rad/s2", "roll acceleration (eq. 3.4)"),
    ("q_dot", "rad/s2", "pitch acceleration (eq. 3.5)"),
    ("r_dot", "rad/s2", "yaw acceleration (eq. 3.6)"),
    ("phi", "rad", "Euler roll angle (3-2-1)"),
    ("theta", "rad", "Euler pitch angle (3-2-1)"),
    ("psi", "rad", "Euler heading angle (3-2-1)"),
    ("gamma", "rad", "flight-path angle of the ground velocity"),
    ("nx", "1", "load factor Fx/(m g), aero + propulsion"),
    ("ny", "1", "load factor Fy/(m g), aero + propulsion"),
    ("nz", "1", "load factor -Fz/(m g), aero + propulsion (1 in level flight)"),
    ("fx_cg", "m/s2", "specific force at the CG, body x"),
    ("fy_cg", "m/s2", "specific force at the CG, body y"),
    ("fz_cg", "m/s2", "specific force at the CG, body z"),
    ("fx_pilot", "m/s2", "specific force at the pilot station, body x"),
    ("fy_pilot", "m/s2", "specific force at the pilot station, body y"),
    ("fz_pilot", "m/s2", "specific force at the pilot station, body z"),
    ("quat_0", "1", "attitude quaternion, scalar part (NED to body)"),
    ("quat_1", "1", "attitude quaternion, x"),
    ("quat_2", "1", "attitude quaternion, y"),
    ("quat_3", "1", "attitude quaternion, z"),
)



class Eom(UnitSlave):
    """Six-degree-of-freedom rigid-body airplane on a flat, non-rotating earth (NED)."""

    unit_name = "eom"
    description = ("6-DOF rigid-body equations of motion (Liu 2011 eqs 3.1-3.6, A.1-A.3), "
                   "quaternion attitude, fixed-step RK4, flat non-rotating earth")

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        for name in FORCE_INPUTS:
            self.add_signal_input(name, f"{name[:4]} force, body axes")
        for name in MOMENT_INPUTS:
            self.add_signal_input(name, f"{name[:4]} moment about the CG, body axes")
        for name in WIND_INPUTS:
            self.add_signal_input(name, "total wind velocity, NED")

        self.add_parameters_from(EomSettings)   # mass, inertia, pilot station, substeps, init_*

        for name, unit, text in _OUTPUTS:
            self.add_output(name, 0.0, unit, text, depends_on=())
        self.add_integer_output("below_ground", 0, "1 when altitude < 0 (reported, not an error)",
                                depends_on=())

        assert {name for name, _, _ in _OUTPUTS} <= set(EomOutputs.NAMES)
        self._core: RigidBodyEom | None = None
        #: the core's step_from once it is built (it writes the outputs into this object's attributes)
        self._core_step = self._not_started
        self._start_time = 0.0

    # ------------------------------------------------------------------ FMI life cycle
    def setup_experiment(self, start_time: float, stop_time, tolerance) -> None:
        super().setup_experiment(start_time, stop_time, tolerance)
        self._start_time = float(start_time)

    def start(self) -> None:
        self._build_core()

    def step(self, current_time: float, step_size: float) -> None:
        """The core steps from the inputs (attributes) and writes the outputs into the attributes."""
        try:
            self._core_step(current_time, step_size, self.__dict__)
        except EomError as exc:
            self.fail(str(exc))

    # ------------------------------------------------------------------ helpers
    def _build_core(self) -> None:
        settings = EomSettings(**self.settings_values(EomSettings))
        try:
            core = RigidBodyEom(settings.mass_properties(), settings.initial_condition(),
                                wind_ned=(self.wind_north, self.wind_east, self.wind_down),
                                pilot_position=settings.pilot_position(),
                                substeps=settings.substeps, start_time=self._start_time,
                                force=self._total_force(), moment=self._total_moment(),
                                values=self.__dict__)
        except EomError as exc:
            self.fail(str(exc))
        self._core = core
        self._core_step = core.step_from

    def _not_started(self, current_time: float, step_size: float, inputs: dict) -> None:
        self.fail("do_step called before exit_initialization_mode")

    def _total_force(self) -> tuple[float, float, float]:
        """Aero + propulsion force, body axes [N]."""
        return (self.aero_fx + self.prop_fx, self.aero_fy + self.prop_fy, self.aero_fz + self.prop_fz)

    def _total_moment(self) -> tuple[float, float, float]:
        """Aero + propulsion moment about the CG, body axes [N.m]."""
        return (self.aero_mx + self.prop_mx, self.aero_my + self.prop_my, self.aero_mz + self.prop_mz)

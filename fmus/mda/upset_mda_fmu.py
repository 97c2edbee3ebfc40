"""FMI 2.0 co-simulation facade of the mda unit (classical washout MDA, thesis sec. 2.4 and 4.4).

Variables as in docs/icd.md section Mda (plus ``limit_scale`` and the optional ``scale`` and
``parameter_file`` parameters). No direct feedthrough: every output is computed in ``do_step``
from the inputs held over the step. Errors (an unknown parameter set, a hexapod whose neutral
pose is unreachable, non-finite inputs) raise with a message naming the unit and the variable or
file; pythonfmu reports them as fmi2Fatal with the message in the FMU log.
"""

from __future__ import annotations

from upset_common.facade import UnitSlave
from upset_mda.constants import G
from upset_mda.hexapod import GeometryError
from upset_mda.parameters import ParameterSetError, load_parameter_set
from upset_mda.settings import MdaSettings
from upset_mda.washout import OUTPUT_NAMES, MotionDriveAlgorithm

#: name, description (unit, range and start value from upset_common.signals).
_INPUTS: tuple[tuple[str, str], ...] = (
    ("fx_pilot", "specific force at the pilot station, body x"),
    ("fy_pilot", "specific force at the pilot station, body y"),
    ("fz_pilot", "specific force at the pilot station, body z (rest: -g)"),
    ("p", "aircraft body roll rate"),
    ("q", "aircraft body pitch rate"),
    ("r", "aircraft body yaw rate"),
    ("phi", "aircraft roll angle (recorded; the classical MDA does not use it)"),
    ("theta", "aircraft pitch angle (recorded; not used by the classical MDA)"),
    ("psi", "aircraft heading (recorded; not used by the classical MDA)"),
)

#: Start values of the outputs that are not zero at the neutral pose.
_OUTPUT_STARTS = {"felt_fz": -G, "limit_scale": 1.0}

_OUTPUTS: dict[str, tuple[str, str]] = {
    "plat_x": ("m", "platform (upper-joint centroid) excursion from neutral, base x (NED)"),
    "plat_y": ("m", "platform excursion from neutral, base y"),
    "plat_z": ("m", "platform excursion from neutral, base z (down)"),
    "plat_phi": ("rad", "platform roll (high-pass + tilt)"),
    "plat_theta": ("rad", "platform pitch (high-pass + tilt)"),
    "plat_psi": ("rad", "platform yaw"),
    **{f"leg_{i}": ("m", f"actuator {i} extension from mid-stroke (thesis fig 4.8d)") for i in range(1, 7)},
    "felt_fx": ("m/s2", "specific force felt at the pilot's head, platform x (tilt gravity included)"),
    "felt_fy": ("m/s2", "specific force felt at the pilot's head, platform y"),
    "felt_fz": ("m/s2", "specific force felt at the pilot's head, platform z (rest: -g)"),
    "felt_p": ("rad/s", "platform body roll rate"),
    "felt_q": ("rad/s", "platform body pitch rate"),
    "felt_r": ("rad/s", "platform body yaw rate"),
    "pitch_hp": ("rad", "high-pass part of the platform pitch (thesis fig 4.8c)"),
    "pitch_tilt": ("rad", "tilt-coordination part of the platform pitch (fig 4.8c)"),
    "roll_hp": ("rad", "high-pass part of the platform roll (fig 4.8c)"),
    "roll_tilt": ("rad", "tilt-coordination part of the platform roll (fig 4.8c)"),
    "limit_scale": ("1", "pose-scaling factor of the actuator limiter (1: not limiting)"),
}


class Mda(UnitSlave):
    """Classical washout motion drive algorithm for a 6-DOF hexapod with software limiting."""

    unit_name = "mda"
    description = ("Classical washout MDA (Reid & Nahon structure, UTIAS CW2-like set), tilt "
                   "coordination, hexapod kinematics, pose-scaling actuator limiter")

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        for name, text in _INPUTS:
            self.add_signal_input(name, text)
        self.add_parameters_from(MdaSettings)
        assert tuple(_OUTPUTS) == OUTPUT_NAMES
        for name, (unit, text) in _OUTPUTS.items():
            self.add_output(name, _OUTPUT_STARTS.get(name, 0.0), unit, text, depends_on=())
        self.add_integer_output("limiting_active", 0,
                                "0 free, 1 the limiter scaled the high-pass pose, 2 the tilt was held too",
                                depends_on=())
        self._core: MotionDriveAlgorithm | None = None
        self._core_key: MdaSettings | None = None
        self._input_names = tuple(name for name, _ in _INPUTS)

    # ------------------------------------------------------------------ FMI life cycle
    def start(self) -> None:
        self._build_core()

    def step(self, current_time: float, step_size: float) -> None:
        core = self._core
        if core is None:
            self.fail("do_step called before exit_initialization_mode")
        if not step_size > 0.0:
            self.fail(f"communication step size {step_size!r} s must be positive")
        core.step(step_size, self.fx_pilot, self.fy_pilot, self.fz_pilot, self.p, self.q, self.r,
                  self.phi, self.theta, self.psi)
        self._publish()

    # ------------------------------------------------------------------ helpers
    def _build_core(self) -> None:
        """Build the core for the current parameters (once per parameter choice) and put it at
        the steady state of the current inputs."""
        settings = MdaSettings(**self.settings_values(MdaSettings))
        source = settings.source
        core = self._core
        if core is None or settings != self._core_key:
            what = "parameter_file" if settings.parameter_file else "parameter_set"
            try:
                params = load_parameter_set(source)
                if settings.scale > 0.0:
                    params = params.with_scale(settings.scale)
                core = MotionDriveAlgorithm(params)
            except (ParameterSetError, GeometryError, ValueError) as exc:
                self.fail(f"{what} '{source}' rejected at initialization: {exc}")
            self._core_key = settings
        core.initialise(*(getattr(self, name) for name in self._input_names))
        self._core = core
        self._publish()

    def _publish(self) -> None:
        self._core.write_outputs(self.__dict__)   # every output a plain attribute (the base's protocol)

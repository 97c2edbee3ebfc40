"""FMI 2.0 facade of the atmosphere unit (variables and do_step only; physics in upset_atmosphere).

Direct feedthrough: every output is a function of the current position (and attitude for the
body-axis wind and gust rates, heading for the turbulence frame), evaluated lazily in
``evaluate()``. The turbulence filter state advances in ``do_step`` with ``V_tas``.
"""

from __future__ import annotations

from upset_atmosphere.environment import AtmosphereModel, AtmosphereRangeError, EnvironmentOutputs
from upset_atmosphere.parameters import AtmosphereParameters
from upset_common.facade import UnitSlave

POSITION = ("pos_north", "pos_east", "pos_down")
ATTITUDE = ("phi", "theta", "psi")
OUTPUT_UNITS = {"rho": "kg/m3", "pressure": "Pa", "temperature": "K", "speed_of_sound": "m/s",
                "gust_p": "rad/s", "gust_q": "rad/s", "gust_r": "rad/s"}
BODY_OUTPUTS = ("wind_u", "wind_v", "wind_w", "gust_p", "gust_q", "gust_r")


def output_dependencies(name: str) -> tuple[str, ...]:
    """Inputs with direct feedthrough to an output (ModelStructure dependencies)."""
    if name in BODY_OUTPUTS:
        return POSITION + ATTITUDE
    if name.startswith("wind_mb_"):
        return POSITION
    if name.startswith("wind_turb_"):
        return ("pos_down", "psi")  # sigma(h), turbulence frame follows the heading
    if name.startswith("wind_steady_") or name in OUTPUT_UNITS:
        return ("pos_down",)
    return POSITION + ("psi",)  # total NED wind


class Atmosphere(UnitSlave):
    """ISA, steady wind and shear, Dryden / von Karman turbulence, Robinson triple-ring microburst."""

    unit_name = "atmosphere"
    description = ("Atmosphere: ISA to 20 km, steady wind + shear, MIL-F-8785C turbulence, "
                   "Robinson triple-ring microburst (thesis appendix A)")

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        for name in POSITION:
            self.add_signal_input(name, f"aircraft CG {name}, NED")
        for name in ATTITUDE:
            self.add_signal_input(name, f"Euler angle {name} (3-2-1)")
        self.add_signal_input("V_tas", "true airspeed (turbulence frozen-field speed)")
        self.add_parameters_from(AtmosphereParameters)
        for name in EnvironmentOutputs.real_names():
            self.add_output(name, 0.0, OUTPUT_UNITS.get(name, "m/s"), name.replace("_", " "),
                            output_dependencies(name))
        self.add_integer_output("out_of_range", 0, "bit 0: altitude clamped to the ISA range",
                                ("pos_down",))
        self._model: AtmosphereModel | None = None
        self._model_key: tuple | None = None
        self._model_version = -1  # parameter_version the model was checked at

    # ------------------------------------------------------------------ model
    def _parameter_key(self) -> tuple:
        return tuple(self.settings_values(AtmosphereParameters).values())

    def _ensure_model(self) -> AtmosphereModel:
        if self._model_version == self.parameter_version:  # no parameter set since the last check
            return self._model
        key = self._parameter_key()
        if self._model is None or key != self._model_key:
            try:
                parameters = AtmosphereParameters(**self.settings_values(AtmosphereParameters))
                self._model = AtmosphereModel(parameters.settings())
            except ValueError as error:
                self.fail(f"bad parameters: {error}")
            self._model_key = key
        self._model_version = self.parameter_version
        return self._model

    def start(self) -> None:
        self._ensure_model()

    # ------------------------------------------------------------------ FMI
    def evaluate(self) -> None:
        model = self._ensure_model()
        try:   # every output a plain attribute (the base's protocol), out_of_range included
            model.evaluate_into(self.__dict__, self.pos_north, self.pos_east, self.pos_down,
                                self.phi, self.theta, self.psi, self.V_tas)
        except AtmosphereRangeError as error:
            self.fail(str(error))

    def step(self, current_time: float, step_size: float) -> None:
        self._ensure_model().step(current_time, step_size, self.V_tas, self.pos_down)
        self._dirty = True

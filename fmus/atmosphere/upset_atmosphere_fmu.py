"""FMI 2.0 facade of the atmosphere unit (variables and do_step only; physics in upset_atmosphere).

Direct feedthrough: every output is a function of the current position (and attitude for the
body-axis wind and gust rates, heading for the turbulence frame), evaluated lazily in
``evaluate()``. The turbulence filter state advances in ``do_step`` with ``V_tas``.
"""

from __future__ import annotations

import math

from upset_atmosphere.constants import B747_WINGSPAN
from upset_atmosphere.environment import (
    AtmosphereModel,
    AtmosphereRangeError,
    AtmosphereSettings,
    EnvironmentOutputs,
)
from upset_atmosphere.microburst import MicroburstSettings
from upset_atmosphere.turbulence import TurbulenceSettings
from upset_atmosphere.wind import SteadyWind
from upset_common.facade import UnitSlave

POSITION = ("pos_north", "pos_east", "pos_down")
ATTITUDE = ("phi", "theta", "psi")
REAL_PARAMETERS: tuple[tuple[str, float, str, float, float, str], ...] = (
    # name, start, unit, low, high, description
    ("temperature_offset", 0.0, "K", -100.0, 100.0, "ISA temperature offset (ISA + dT)"),
    ("field_elevation", 0.0, "m", -400.0, 5000.0, "elevation of the NED origin above mean sea level"),
    ("wind_speed", 0.0, "m/s", 0.0, 100.0, "steady wind speed at wind_reference_height"),
    ("wind_from", 0.0, "rad", -2 * math.pi, 2 * math.pi, "direction the wind blows FROM (0 = north)"),
    ("wind_reference_height", 10.0, "m", 0.1, 1000.0, "height above ground of wind_speed"),
    ("wind_shear_exponent", 1.0 / 7.0, "1", 0.0, 1.0, "power-law shear exponent"),
    ("wind_roughness_length", 0.03, "m", 1e-5, 10.0, "log-law roughness length z0"),
    ("wind_shear_top", 600.0, "m", 1.0, 20000.0, "height above which the sheared speed is constant"),
    ("turbulence_sigma", 0.0, "m/s", 0.0, 30.0, "explicit sigma_w (> 0 overrides turbulence_intensity)"),
    ("turbulence_scale", 1.0, "1", 0.0, 10.0, "turbulence intensity scale factor (thesis fn. 7)"),
    ("turbulence_onset_time", 0.0, "s", 0.0, math.inf, "time at which the turbulence starts (from rest)"),
    ("wingspan", B747_WINGSPAN, "m", 1.0, 200.0, "wing span b of the rotational-gust filters"),
    ("microburst_diameter", 4000.0, "m", 100.0, 20000.0, "microburst diameter D (outer ring 2 x D/2)"),
    ("microburst_core_velocity", 10.0, "m/s", 0.0, 100.0, "vortex core velocity (thesis A: 10 m/s)"),
    ("microburst_scale", 1.0, "1", 0.0, 20.0, "microburst intensity scale (thesis fig. A.1: 2.75)"),
    ("microburst_north", 0.0, "m", -1e6, 1e6, "ring centre, NED north"),
    ("microburst_east", 0.0, "m", -1e6, 1e6, "ring centre, NED east"),
    ("microburst_height", 600.0, "m", 1.0, 5000.0, "ring centre height above ground"),
    ("microburst_tilt", 0.0, "rad", -1.0, 1.0, "tilt of the microburst axis from the vertical"),
    ("microburst_tilt_azimuth", 0.0, "rad", -2 * math.pi, 2 * math.pi,
     "azimuth toward which the downflow leans (0 = north)"),
)
INTEGER_PARAMETERS: tuple[tuple[str, int, int, int, str], ...] = (
    ("altitude_policy", 0, 0, 1, "outside [-500 m, 20 km] geopotential: 0 error, 1 clamp + out_of_range"),
    ("wind_shear_model", 0, 0, 2, "0 uniform, 1 power law, 2 logarithmic"),
    ("turbulence_model", 1, 0, 2, "0 none, 1 Dryden, 2 von Karman (MIL-F-8785C)"),
    ("turbulence_intensity", 0, 0, 3, "0 none, 1 light, 2 moderate, 3 severe"),
    ("turbulence_direction", 1, -1, 1, "+1 / -1: sign of the lateral disturbance (v_g, p_g, r_g)"),
    ("turbulence_axes", 0, 0, 1, "turbulence frame x axis: 0 aircraft heading, 1 mean wind"),
    ("seed", 0, 0, 2 ** 31 - 1, "turbulence random seed (numpy PCG64)"),
    ("microburst_enabled", 0, 0, 1, "1 = Robinson triple-ring microburst on"),
)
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
        for name, start, unit, low, high, text in REAL_PARAMETERS:
            self.add_parameter(name, start, unit, text, low, high)
        for name, start, low, high, text in INTEGER_PARAMETERS:
            self.add_integer_parameter(name, start, text, low, high)
        for name in EnvironmentOutputs.real_names():
            self.add_output(name, 0.0, OUTPUT_UNITS.get(name, "m/s"), name.replace("_", " "),
                            output_dependencies(name))
        self.add_integer_output("out_of_range", 0, "bit 0: altitude clamped to the ISA range",
                                ("pos_down",))
        self._model: AtmosphereModel | None = None
        self._model_key: tuple | None = None
        self._model_version = -1  # parameter_version the model was checked at

    # ------------------------------------------------------------------ model
    def _settings(self) -> AtmosphereSettings:
        wind = SteadyWind(self.wind_speed, self.wind_from, self.wind_shear_model,
                          self.wind_reference_height, self.wind_shear_exponent,
                          self.wind_roughness_length, self.wind_shear_top)
        turbulence = TurbulenceSettings(self.turbulence_model, self.turbulence_intensity,
                                        self.turbulence_sigma, self.turbulence_scale,
                                        self.turbulence_onset_time, self.turbulence_direction,
                                        self.seed, self.wingspan)
        microburst = MicroburstSettings(
            bool(self.microburst_enabled), self.microburst_diameter, self.microburst_core_velocity,
            self.microburst_scale, self.microburst_north, self.microburst_east,
            self.microburst_height, self.microburst_tilt, self.microburst_tilt_azimuth)
        return AtmosphereSettings(self.temperature_offset, self.field_elevation, self.altitude_policy,
                                  self.turbulence_axes, wind, turbulence, microburst)

    def _parameter_key(self) -> tuple:
        names = [p[0] for p in REAL_PARAMETERS] + [p[0] for p in INTEGER_PARAMETERS]
        return tuple(getattr(self, n) for n in names)

    def _ensure_model(self) -> AtmosphereModel:
        if self._model_version == self.parameter_version:  # no parameter set since the last check
            return self._model
        key = self._parameter_key()
        if self._model is None or key != self._model_key:
            try:
                self._model = AtmosphereModel(self._settings())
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
        try:
            out = model.evaluate(self.pos_north, self.pos_east, self.pos_down,
                                 self.phi, self.theta, self.psi, self.V_tas)
        except AtmosphereRangeError as error:
            self.fail(str(error))
        self.__dict__.update(out.__dict__)  # every output (plain attributes), out_of_range included

    def step(self, current_time: float, step_size: float) -> None:
        self._ensure_model().step(current_time, step_size, self.V_tas, self.pos_down)
        self._dirty = True

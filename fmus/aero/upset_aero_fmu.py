"""FMI 2.0 facade of the aero unit (variables and evaluation only; physics in upset_aero).

Direct feedthrough: every output is a function of the current inputs, evaluated
lazily in ``evaluate()`` (docs/icd.md, Aero). Bad input - NaN/inf, values outside
the signal ranges of upset_common.signals (from the first doStep), ``V_tas <= 0`` or
``rho <= 0`` (in initialization mode such inputs leave the outputs as they are) -
raises an error naming the unit and the variable, which pythonfmu reports as
fmi2Fatal with the message in the FMU log. Deflections beyond the data are
extrapolated or held per variant and raise bit 32 (CONTROL) of
``out_of_database``; see docs/aero_t2.md for all bits.
"""

from __future__ import annotations

import dataclasses
import functools
import operator
from pathlib import Path

from upset_aero.model import GROUPS, VARIANTS, AeroModel
from upset_aero.state import COEFFICIENTS, AeroState, StateValues
from upset_aero.variants import BODY_AT, BREAKDOWN_AT, COEFFICIENTS_AT, FORCES_AT, MOMENTS_AT
from upset_common.facade import HoldingUnitSlave

#: name, description (ICD Aero inputs; unit, range and start value from upset_common.signals).
INPUTS: tuple[tuple[str, str], ...] = (
    ("alpha", "angle of attack"),
    ("beta", "sideslip angle"),
    ("V_tas", "true airspeed (must be > 0)"),
    ("p", "body roll rate"),
    ("q", "body pitch rate"),
    ("r", "body yaw rate"),
    ("alpha_dot", "rate of change of alpha"),
    ("beta_dot", "rate of change of beta"),
    ("rho", "air density"),
    ("speed_of_sound", "speed of sound"),
    ("altitude", "CG height above ground (ground effect)"),
    ("nz", "normal load factor"),
    ("elevator", "elevator, + trailing edge down"),
    ("stabilizer", "stabilizer, + trailing edge down"),
    ("aileron_left_inboard", "left inboard aileron, + TE down"),
    ("aileron_left_outboard", "left outboard aileron, + TE down"),
    ("aileron_right_inboard", "right inboard aileron, + TE down"),
    ("aileron_right_outboard", "right outboard aileron, + TE down"),
) + tuple((f"spoiler_{i}", f"spoiler panel {i} (1 = left tip), + up") for i in range(1, 13)) + (
    ("rudder", "rudder, + trailing edge left"),
    ("flaps", "flaps, + down"),
    ("gear", "landing gear 0 up .. 1 down"),
)
INPUT_NAMES = tuple(i[0] for i in INPUTS)
SPOILERS = tuple(f"spoiler_{i}" for i in range(1, 13))
FORCES = ("fx", "fy", "fz")
MOMENTS = ("mx", "my", "mz")
#: Breakdown output names, e.g. CL_basic, Cn_aileron (rows of upset_aero.model.GROUPS).
BREAKDOWN = tuple((f"{c}_{g}", gi, ci) for gi, g in enumerate(GROUPS) for ci, c in enumerate(COEFFICIENTS))
#: Real outputs in the order evaluate() fills them: the layout of AeroResult.values
#: (upset_aero.variants: coefficients, forces, moments, breakdown rows).
OUTPUT_NAMES = COEFFICIENTS + FORCES + MOMENTS + tuple(name for name, _, _ in BREAKDOWN)
N_REAL_OUTPUTS = len(OUTPUT_NAMES)
if (COEFFICIENTS_AT, FORCES_AT, MOMENTS_AT, BREAKDOWN_AT, BODY_AT) != (0, 6, 9, 12, N_REAL_OUTPUTS):
    raise ImportError("aero facade: OUTPUT_NAMES do not follow the layout of AeroResult.values")
#: AeroState fields read from the input of the same name (mach and spoilers are formed from inputs).
STATE_INPUTS = tuple(name for name in INPUT_NAMES if name not in SPOILERS and name != "speed_of_sound")
if {f.name for f in dataclasses.fields(AeroState)} != set(STATE_INPUTS) | {"mach", "spoilers"}:
    raise ImportError("aero facade: the AeroState fields are not the inputs plus mach and spoilers")
#: The twelve spoiler inputs as the state's ``spoilers`` tuple, from the instance attributes.
_spoiler_inputs = operator.itemgetter(*SPOILERS)
DEFAULT_VARIANT = "enhanced"  # the ICD default (thesis 3.4; docs/aero_enhanced.md)


@functools.lru_cache(maxsize=8)
def shared_model(data_dir: str, variant: str, aero_asym: int, cg_frac_mac: float,
                 t2_keep_fo_offsets: bool) -> AeroModel:
    """The aero model for one parameter choice, built once per process (0.3 s for ``enhanced``).

    Trim and campaigns instantiate the unit many times with the same parameters. Sharing is safe:
    a model holds its tables, scratch results that every evaluation overwrites before the facade
    copies them out, and lookups kept for unchanged inputs (compared on every call)."""
    return AeroModel(variant, Path(data_dir), cg_frac_mac, aero_asym,
                     t2_subtract_fo_zero_rate=not t2_keep_fo_offsets)


class Aero(HoldingUnitSlave):
    """Aerodynamic database: coefficients (stability axes), breakdown, body forces and moments."""

    unit_name = "aero"
    description = ("Aero: B-747 aerodynamic database variants (enhanced, roll, t2, original_hold, "
                   "original_extrapolate); "
                   "stability-axis coefficients, term breakdown, body forces/moments about the CG")

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        for name, text in INPUTS:
            self.add_signal_input(name, text)
        self.add_string_parameter("variant", DEFAULT_VARIANT, "model variant: " + ", ".join(VARIANTS))
        self.add_integer_parameter("aero_asym", 0, "roll-variant aerodynamic asymmetry -1/0/+1", -1, 1)
        self.add_parameter("cg_frac_mac", 0.25, "1", "CG position as a fraction of the MAC", -0.5, 1.0)
        self.add_integer_parameter("t2_keep_fo_offsets", 0, "T2 forced-oscillation values at zero rate: "
                                   "0 subtracted (default), 1 kept as GTM_DesignSim", 0, 1)
        for c in COEFFICIENTS:
            self.add_output(c, 0.0, "1", f"{c}, stability axes, about the CG", None)
        for name in FORCES:
            self.add_output(name, 0.0, "N", f"aerodynamic force {name}, body axes", None)
        for name in MOMENTS:
            self.add_output(name, 0.0, "N.m", f"aerodynamic moment {name}, body axes, about the CG", None)
        for name, _, _ in BREAKDOWN:
            self.add_output(name, 0.0, "1", f"{name.split('_', 1)[0]} term "
                            f"'{name.split('_', 1)[1]}', stability axes", None)
        self.add_integer_output("out_of_database", 0, "bit mask: 1 alpha low, 2 alpha high, 4 beta, "
                                "8 Mach, 16 altitude, 32 control deflection, 64 rate/dynamic data, "
                                "128 flaps (beyond the data)", None)
        self._model: AeroModel | None = None
        self._model_key: tuple | None = None
        #: the base's parameter_version when the model was last checked against the parameters
        self._model_version = -1
        #: the core's input, filled from this instance's attributes by each evaluation
        self._state_values = StateValues()
        if self._real_output_names() != OUTPUT_NAMES:   # what evaluate() publishes
            raise TypeError("aero facade: the Real outputs are not declared in OUTPUT_NAMES order")
        self.hold_outputs()   # the Real outputs are the list evaluate() publishes, not attributes

    # ------------------------------------------------------------------ model
    def _ensure_model(self) -> AeroModel:
        if self.parameter_version == self._model_version and self._model is not None:
            return self._model     # no parameter set since the last check
        key = (self.variant, self.aero_asym, self.cg_frac_mac, self.t2_keep_fo_offsets)
        if self._model is None or key != self._model_key:
            data_dir = Path(self.resources or ".") / "aero"
            try:
                self._model = shared_model(str(data_dir), *key)
            except (ValueError, OSError, RuntimeError) as error:  # AeroModelError is a ValueError
                self.fail(f"parameters variant = '{self.variant}', aero_asym = {self.aero_asym}, "
                          f"cg_frac_mac = {self.cg_frac_mac}: {error}")
            self._model_key = key
        self._model_version = self.parameter_version
        return self._model

    def start(self) -> None:
        self._ensure_model()

    # ------------------------------------------------------------------ FMI
    def evaluate(self) -> None:
        model = self._ensure_model()
        d = self.__dict__
        if not (d["V_tas"] > 0.0 and d["rho"] > 0.0):
            if self.initializing:
                return  # a master may hold linked inputs at 0 until the start values propagate
            if not self.V_tas > 0.0:
                self.fail(f"input 'V_tas' = {self.V_tas} m/s must be > 0")
            self.fail(f"input 'rho' = {self.rho} kg/m3 must be > 0")
        # the state's fields read once from the inputs where the FMI setter wrote them (compiled: C
        # doubles), mach and spoilers formed from them
        state = self._state_values.fill_inputs(d, _spoiler_inputs(d))
        try:
            res = model.evaluate(state)
        except ValueError as error:
            self.fail(str(error))
        # the Real outputs in OUTPUT_NAMES order are the start of the result's buffer: published as
        # one list unless one is not finite (compiled: a C loop); the base holds them
        values = model.output_list(N_REAL_OUTPUTS)
        if values is None:
            self._fail_not_finite(res, model.first_not_finite(N_REAL_OUTPUTS))
        self.out_of_database = res.flags
        self.publish_outputs(values)

    def _fail_not_finite(self, res, position: int) -> None:
        """Fail naming the coefficients, or the output at ``position`` of OUTPUT_NAMES, not finite."""
        if position < len(COEFFICIENTS):
            self.fail(f"non-finite coefficients {res.values[:6].tolist()} for variant '{self.variant}'")
        self.fail(f"output '{OUTPUT_NAMES[position]}' = {res.values[position]} is not finite "
                  f"(variant '{self.variant}')")

    def step(self, current_time: float, step_size: float) -> None:
        self.ensure_evaluated()   # once per step: skipped if a get after the last set evaluated already

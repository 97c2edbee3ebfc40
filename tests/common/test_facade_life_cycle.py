"""The life cycle the facade base owns for every unit (called directly, no FMU).

``start`` runs when outputs are read in initialization mode after a set and at
exit_initialization_mode; inputs are range-checked from the first doStep on (only finiteness
before); every Real output is checked finite after ``start`` and each ``step``; parameters are
declared from a settings dataclass with their unit, range and description written once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from upset_common.facade import UnitInputError, UnitSlave
from upset_common.settings import setting


@dataclass(frozen=True)
class LagSettings:
    tau: float = setting(0.5, "time constant", "s", 1e-3, 10.0)
    enabled: bool = setting(True, "1: follow the input", low=0, high=1)
    gain_steps: int = setting(3, "a count", low=1, high=9)
    label: str = setting("lag", "a name")
    not_a_parameter: float = 7.0


class Lag(UnitSlave):
    """First-order lag x' = (u - x) / tau whose start is the steady state of its input."""

    unit_name = "lag"

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.add_input("u", 0.0, "m", "input", -1.0, 1.0)
        self.add_parameters_from(LagSettings)
        self.add_output("x", 0.0, "m", "state")
        self.starts = 0

    def start(self) -> None:
        self.starts += 1
        self.settings = LagSettings(**self.settings_values(LagSettings))
        self.x = self.u

    def step(self, current_time: float, step_size: float) -> None:
        self.x += (1.0 - math.exp(-step_size / self.settings.tau)) * (self.u - self.x)
        if self.u == 0.75:                                 # a deliberately broken core
            self.x = math.inf


def vr(unit: UnitSlave, name: str) -> int:
    return next(ref for ref, n in unit._real_names.items() if n == name)


@pytest.fixture
def lag() -> Lag:
    return Lag(instance_name="lag")


def test_in_initialization_mode_outputs_follow_the_inputs(lag):
    lag.enter_initialization_mode()
    lag.set_real([vr(lag, "u")], [0.4])
    assert lag.get_real([vr(lag, "x")]) == [0.4]
    lag.set_real([vr(lag, "u")], [0.6])
    assert lag.get_real([vr(lag, "x")]) == [0.6]
    lag.exit_initialization_mode()
    assert lag.x == 0.6
    lag.do_step(0.0, 0.5)
    assert lag.get_real([vr(lag, "x")]) == [0.6]          # steady: no start in step mode


def test_inputs_are_range_checked_from_the_first_do_step(lag):
    lag.enter_initialization_mode()
    lag.set_real([vr(lag, "u")], [5.0])                    # a master may pass anything through
    with pytest.raises(UnitInputError, match="lag: input 'u' .*not finite"):
        lag.set_real([vr(lag, "u")], [math.nan])           # but never a NaN
    lag.exit_initialization_mode()
    with pytest.raises(UnitInputError, match=r"lag: input 'u' = 5 m outside its physical range \[-1, 1\]"):
        lag.do_step(0.0, 0.1)
    lag.set_real([vr(lag, "u")], [0.5])
    lag.do_step(0.0, 0.1)
    with pytest.raises(UnitInputError, match="lag: input 'u' = 2 m outside"):
        lag.set_real([vr(lag, "u")], [2.0])


def test_parameters_are_range_checked_whenever_set(lag):
    with pytest.raises(UnitInputError, match="lag: parameter 'tau' = 20 s outside"):
        lag.set_real([vr(lag, "tau")], [20.0])


def test_a_non_finite_output_is_an_error_naming_it(lag):
    lag.enter_initialization_mode()
    lag.exit_initialization_mode()
    lag.set_real([vr(lag, "u")], [0.75])
    with pytest.raises(UnitInputError, match="lag: output 'x' = inf is not finite"):
        lag.do_step(0.0, 0.1)


def test_parameters_come_from_the_settings_fields_with_their_metadata(lag):
    meta = lag._meta
    assert (meta["tau"].unit, meta["tau"].low, meta["tau"].high) == ("s", 1e-3, 10.0)
    assert "not_a_parameter" not in meta
    assert (lag.tau, lag.enabled, lag.gain_steps, lag.label) == (0.5, 1, 3, "lag")
    lag.enabled = 0
    values = lag.settings_values(LagSettings)
    assert values == {"tau": 0.5, "enabled": False, "gain_steps": 3, "label": "lag"}
    assert isinstance(values["enabled"], bool)
    description = {v.name: v for v in lag.vars.values()}
    assert description["tau"].description == "time constant"
    assert type(description["enabled"]).__name__ == "Integer"
    assert type(description["label"]).__name__ == "String"


def test_an_integer_setting_keeps_its_range(lag):
    setter = next(v for v in lag.vars.values() if v.name == "gain_steps").setter
    with pytest.raises(UnitInputError, match=r"lag: parameter 'gain_steps' = 10 outside \[1, 9\]"):
        setter(10)

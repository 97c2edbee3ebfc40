"""A unit that writes and checks its outputs itself hands them to the facade base
(``UnitSlave.publish_outputs``): the reads after its ``step`` or ``evaluate`` return the values it
wrote, compiled and pure, and a published list of the wrong length is an error naming the unit.
A unit holding its outputs (``HoldingUnitSlave.hold_outputs``) writes no output attribute: the same reads,
by value reference in any block and by name, return what it published."""

from __future__ import annotations

import math

import numpy as np
import pytest
import test_facade_compiled_fast_path as fast_path

#: the fixtures of the fast path's tests: the pure and the compiled facade base
compiled_facade = fast_path.compiled_facade
facade = fast_path.facade
refs = fast_path.refs


def make_publisher(module, hold: bool = False):
    """A feedthrough unit whose ``evaluate`` writes ``y = 2 a`` and ``w = a + 1`` and publishes
    them (only ``y`` when ``short``); with ``hold``, it holds its outputs and publishes
    ``[2 a, a + 1]`` without writing them."""

    class Publisher(module.HoldingUnitSlave if hold else module.UnitSlave):
        unit_name = "publisher"

        def __init__(self, **kwargs) -> None:
            super().__init__(**kwargs)
            self.add_input("a", 0.0, "m", "ranged input", -10.0, 10.0)
            self.add_output("y", 0.0, "m", "2 a", None)
            self.add_output("w", 0.0, "m", "a + 1", None)
            self.add_integer_output("count", 0, "evaluations", None)
            self.short = False
            if hold:
                self.hold_outputs()

        def evaluate(self) -> None:
            self.count += 1
            if hold:
                values = [2.0 * self.a, self.a + 1.0]
                self.publish_outputs(values[:1] if self.short else values)
                return
            self.y = 2.0 * self.a
            self.w = self.a + 1.0
            self.publish_outputs([self.y] if self.short else [self.y, self.w])

        def step(self, current_time: float, step_size: float) -> None:
            self.ensure_evaluated()

    unit = Publisher(instance_name="publisher")
    unit.enter_initialization_mode()
    unit.exit_initialization_mode()
    return unit


@pytest.mark.parametrize("hold", [False, True], ids=["written", "held"])
def test_the_reads_after_a_published_step_or_evaluation_are_the_values_written(facade, hold):
    unit = make_publisher(facade, hold)
    a, outputs = refs(unit, "a"), refs(unit, "y", "w")
    for value in (1.5, -3.0, 0.25):
        unit.set_real(a, [value])
        unit.do_step(0.0, 0.01)                                   # evaluated and published in the step
        assert unit.get_real(outputs) == [2.0 * value, value + 1.0]
        assert unit.get_real(refs(unit, "w")) == [value + 1.0]   # a block of its own: read from the unit
        unit.set_real(a, [value + 1.0])                           # evaluated and published in the read
        assert unit.get_real(outputs) == [2.0 * value + 2.0, value + 2.0]
        unit.do_step(0.01, 0.01)                                  # nothing new to write
        assert unit.get_real(outputs) == [2.0 * value + 2.0, value + 2.0]


@pytest.mark.parametrize("hold", [False, True], ids=["written", "held"])
def test_a_published_list_of_the_wrong_length_names_the_unit(facade, hold):
    unit = make_publisher(facade, hold)
    unit.short = True
    unit.set_real(refs(unit, "a"), [1.0])
    message = "publisher: 1 output values published for 2 Real outputs"
    with pytest.raises(facade.UnitInputError, match=message):
        unit.do_step(0.0, 0.01)


def test_held_outputs_are_no_attributes_and_are_read_by_name_and_in_any_block(facade):
    unit = make_publisher(facade, hold=True)
    assert "__getattr__" not in vars(facade.UnitSlave)   # it would hook every attribute read of every unit
    assert "y" not in unit.__dict__ and "w" not in unit.__dict__
    unit.set_real(refs(unit, "a"), [2.5])
    unit.do_step(0.0, 0.01)
    assert (unit.y, unit.w) == (5.0, 3.5)                              # by name: __getattr__
    assert "y" not in unit.__dict__ and "w" not in unit.__dict__
    assert unit.get_real(refs(unit, "w", "a", "y")) == [3.5, 2.5, 5.0]  # mixed with an input
    out = np.zeros(3)
    unit.get_real_into(refs(unit, "y", "w", "a"), out)
    assert out.tolist() == [5.0, 3.5, 2.5]
    unit.get_real_into(refs(unit, "y", "w"), out[:2])                    # every output
    assert out.tolist() == [5.0, 3.5, 2.5]
    assert unit.get_integer(refs(unit, "count")) == [unit.count]
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        unit.nothing  # noqa: B018 (the read is the test)


def test_a_read_of_every_held_output_is_a_copy_the_caller_may_change(facade):
    unit = make_publisher(facade, hold=True)
    unit.set_real(refs(unit, "a"), [1.0])
    first = unit.get_real(refs(unit, "y", "w"))
    first[0] = -99.0
    assert unit.get_real(refs(unit, "y", "w")) == [2.0, 2.0]
    assert unit.y == 2.0


def test_the_held_start_values_are_read_before_the_first_publication(facade):
    unit = make_publisher(facade, hold=True)     # initialized with a = 0: published [0, 1]
    assert unit.get_real(refs(unit, "y", "w")) == [0.0, 1.0]

    class Late(facade.HoldingUnitSlave):
        unit_name = "late"

        def __init__(self, **kwargs) -> None:
            super().__init__(**kwargs)
            self.add_output("y", 4.0, "m", "a state", ())
            self.hold_outputs()

    late = Late(instance_name="late")
    assert late.y == 4.0 and late.get_real(refs(late, "y")) == [4.0]


def test_setting_or_writing_a_held_output_is_an_error_naming_it(facade):
    unit = make_publisher(facade, hold=True)
    with pytest.raises(facade.UnitInputError, match="publisher: output 'w' is calculated by the unit "
                       "and cannot be set"):
        unit.set_real(refs(unit, "a", "w"), [1.0, 2.0])
    unit.y = 7.0                                   # a unit bug: the held value would be hidden
    unit.set_real(refs(unit, "a"), [1.0])
    with pytest.raises(facade.UnitInputError, match="publisher: output 'y' written as an attribute"):
        unit.do_step(0.0, 0.01)


def test_a_non_finite_held_start_value_fails_naming_the_output(facade):
    class Bad(facade.HoldingUnitSlave):
        unit_name = "bad"

        def __init__(self, **kwargs) -> None:
            super().__init__(**kwargs)
            self.add_output("y", math.nan, "m", "never published", ())
            self.hold_outputs()

    bad = Bad(instance_name="bad")
    bad.enter_initialization_mode()
    with pytest.raises(facade.UnitInputError, match="bad: output 'y' = nan is not finite"):
        bad.exit_initialization_mode()


def test_outputs_declared_after_holding_or_held_after_a_read_are_errors(facade):
    class Declares(facade.HoldingUnitSlave):
        unit_name = "declares"

        def __init__(self, late_output: bool, **kwargs) -> None:
            super().__init__(**kwargs)
            self.add_output("y", 0.0, "m", "y", ())
            if not late_output:
                self.get_real(refs(self, "y"))
            self.hold_outputs()
            if late_output:
                self.add_output("z", 0.0, "m", "z", ())

    with pytest.raises(TypeError, match="declares: Real variable 'z' declared after hold_outputs"):
        Declares(True, instance_name="declares")
    with pytest.raises(TypeError, match="declares: hold_outputs\\(\\) after the outputs were first read"):
        Declares(False, instance_name="declares")

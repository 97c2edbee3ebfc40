"""A unit that writes and checks its outputs itself hands them to the facade base
(``UnitSlave.publish_outputs``): the reads after its ``step`` or ``evaluate`` return the values it
wrote, compiled and pure, and a published list of the wrong length is an error naming the unit."""

from __future__ import annotations

import pytest
import test_facade_compiled_fast_path as fast_path

#: the fixtures of the fast path's tests: the pure and the compiled facade base
compiled_facade = fast_path.compiled_facade
facade = fast_path.facade
refs = fast_path.refs


def make_publisher(module):
    """A feedthrough unit whose ``evaluate`` writes ``y = 2 a`` and ``w = a + 1`` and publishes
    them (only ``y`` when ``short``)."""

    class Publisher(module.UnitSlave):
        unit_name = "publisher"

        def __init__(self, **kwargs) -> None:
            super().__init__(**kwargs)
            self.add_input("a", 0.0, "m", "ranged input", -10.0, 10.0)
            self.add_output("y", 0.0, "m", "2 a", None)
            self.add_output("w", 0.0, "m", "a + 1", None)
            self.short = False

        def evaluate(self) -> None:
            self.y = 2.0 * self.a
            self.w = self.a + 1.0
            self.publish_outputs([self.y] if self.short else [self.y, self.w])

        def step(self, current_time: float, step_size: float) -> None:
            self.ensure_evaluated()

    unit = Publisher(instance_name="publisher")
    unit.enter_initialization_mode()
    unit.exit_initialization_mode()
    return unit


def test_the_reads_after_a_published_step_or_evaluation_are_the_values_written(facade):
    unit = make_publisher(facade)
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


def test_a_published_list_of_the_wrong_length_names_the_unit(facade):
    unit = make_publisher(facade)
    unit.short = True
    unit.set_real(refs(unit, "a"), [1.0])
    message = "publisher: 1 output values published for 2 Real outputs"
    with pytest.raises(facade.UnitInputError, match=message):
        unit.do_step(0.0, 0.01)

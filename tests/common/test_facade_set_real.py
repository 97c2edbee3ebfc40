"""UnitSlave.set_real, the facade every unit's inputs pass through (called directly, no FMU).

Once stepping (after the first doStep), each value is checked against its declared range (NaN and
infinities fail), parameters are counted in ``parameter_version``, and every error names the unit
and the variable. Before the first doStep inputs are only checked to be finite
(tests/common/test_facade_life_cycle.py).
"""

from __future__ import annotations

import math

import pytest

from upset_common.facade import UnitInputError, UnitSlave


class Probe(UnitSlave):
    unit_name = "probe"

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.add_input("a", 0.0, "m", "ranged input", -1.0, 1.0)
        self.add_input("b", 0.0, "m", "unbounded input")
        self.add_parameter("k", 2.0, "1", "ranged parameter", 0.0, 10.0)
        self.add_output("y", 0.0, "m", "output", None)

    def evaluate(self) -> None:
        self.y = self.a + self.b


def vr(probe: Probe, *names: str) -> list[int]:
    by_name = {name: ref for ref, name in probe._real_names.items()}
    return [by_name[n] for n in names]


@pytest.fixture
def probe() -> Probe:
    """A probe past initialization and its first doStep: every range is in force."""
    unit = Probe(instance_name="probe")
    unit.enter_initialization_mode()
    unit.exit_initialization_mode()
    unit.do_step(0.0, 0.01)
    return unit


def test_an_in_range_block_sets_every_value(probe):
    probe.set_real(vr(probe, "a", "b"), [0.5, -7.0e5])
    assert (probe.a, probe.b) == (0.5, -7.0e5)
    probe.set_real(vr(probe, "a", "b"), (x for x in (-1.0, 3.0)))     # any iterable, bounds included
    assert (probe.a, probe.b) == (-1.0, 3.0)


@pytest.mark.parametrize(("name", "bad", "words"), [
    ("a", math.nan, "not finite"), ("a", math.inf, "not finite"), ("b", -math.inf, "not finite"),
    ("b", math.nan, "not finite"), ("a", 1.5, "outside"), ("a", -1.0000001, "outside"),
])
def test_a_bad_value_is_rejected_by_name_and_nothing_after_it_is_set(probe, name, bad, words):
    values = {"a": 0.25, "b": 4.0, name: bad}
    with pytest.raises(UnitInputError, match=rf"probe: input '{name}' .*{words}"):
        probe.set_real(vr(probe, "a", "b"), [values["a"], values["b"]])
    assert probe.b == 0.0                                 # values are set in order, up to the bad one
    assert probe.a == (0.25 if name == "b" else 0.0)


def test_a_parameter_in_the_block_is_counted(probe):
    before = probe.parameter_version
    probe.set_real(vr(probe, "a", "k"), [0.1, 3.0])
    assert (probe.a, probe.k, probe.parameter_version) == (0.1, 3.0, before + 1)
    with pytest.raises(UnitInputError, match="probe: parameter 'k'"):
        probe.set_real(vr(probe, "k"), [11.0])


def test_a_length_mismatch_or_an_unknown_reference_is_an_error(probe):
    with pytest.raises(ValueError):
        probe.set_real(vr(probe, "a", "b"), [0.1])
    with pytest.raises(UnitInputError, match="value reference 999"):
        probe.set_real([999], [0.0])


def test_a_set_marks_the_feedthrough_outputs_stale(probe):
    probe._dirty = False
    probe.set_real(vr(probe, "a"), [0.2])
    assert probe._dirty

"""The facade base's fast path (get_real, set_real, get_integer, do_step's output check) behaves
the same compiled (Cython, the extension module ``upset build`` bundles into every FMU) and as
plain Python: the same values, the same checks in the same order, the same error messages.

The compiled module is imported from a private copy of the package (as each FMU bundles it), so
the test needs a C compiler and Cython (the ``compile`` extra); without them it is skipped.
"""

from __future__ import annotations

import importlib
import math
import shutil
import sys
from pathlib import Path
from types import ModuleType

import pytest

from upset.build import COMMON_PACKAGE, compile_unavailable, compiled_common_modules
from upset_common import compiled as compiled_module
from upset_common import facade as pure_facade

PRIVATE = "upset_fastpath_common"


@pytest.fixture(scope="module")
def compiled_facade(tmp_path_factory) -> ModuleType:
    """``facade`` of a private copy of upset_common with its compiled extension modules."""
    why = compile_unavailable()
    if why is not None:
        pytest.skip(f"no compiled facade here: {why}")
    root = tmp_path_factory.mktemp("fastpath")
    package = root / PRIVATE
    shutil.copytree(COMMON_PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    for extension in compiled_common_modules():
        shutil.copy2(extension, package / extension.name)
    sys.path.insert(0, str(root))
    try:
        module = importlib.import_module(f"{PRIVATE}.facade")
    finally:
        sys.path.remove(str(root))
    assert compiled_module.is_compiled(module), module.__file__
    return module


@pytest.fixture(params=["pure", "compiled"])
def facade(request) -> ModuleType:
    return pure_facade if request.param == "pure" else request.getfixturevalue("compiled_facade")


def make_probe(facade: ModuleType):
    """A unit with a ranged and an unbounded input, a ranged parameter, an output with and one
    without feedthrough and an Integer output, past its first doStep (every range in force)."""

    class Probe(facade.UnitSlave):
        unit_name = "probe"

        def __init__(self, **kwargs) -> None:
            super().__init__(**kwargs)
            self.add_input("a", 0.0, "m", "ranged input", -1.0, 1.0)
            self.add_input("b", 0.0, "m", "unbounded input")
            self.add_parameter("k", 2.0, "1", "ranged parameter", 0.0, 10.0)
            self.add_output("y", 0.0, "m", "a + b", None)
            self.add_output("z", 0.0, "m", "k * step count")
            self.add_integer_output("count", 0)

        def evaluate(self) -> None:
            self.y = self.a + self.b

        def step(self, current_time: float, step_size: float) -> None:
            if self.quiet:   # a step that writes nothing
                return
            self.count += 1
            self.z = self.k * self.count

    probe = Probe(instance_name="probe")
    probe.quiet = False
    probe.enter_initialization_mode()
    probe.exit_initialization_mode()
    probe.do_step(0.0, 0.01)
    return probe


def refs(probe, *names: str) -> list[int]:
    by_name = {name: ref for ref, name in {**probe._real_names, **probe._int_names}.items()}
    return [by_name[n] for n in names]


def test_get_and_set_move_the_values_in_the_order_of_the_references(facade):
    probe = make_probe(facade)
    block = refs(probe, "b", "a", "k")
    for values in ([3.0, 0.5, 4.0], [-2.0, -1.0, 0.0], [1e300, 1.0, 10.0]):   # bounds included
        probe.set_real(block, values)
        assert probe.get_real(block) == values
        assert probe.get_real(refs(probe, "y")) == [values[0] + values[1]]   # feedthrough re-evaluated
    probe.do_step(0.01, 0.01)
    assert probe.get_real(refs(probe, "z", "a")) == [20.0, 1.0]
    assert probe.get_integer(refs(probe, "count")) == [2]
    assert type(probe.get_real(block)) is list


@pytest.mark.parametrize(("order", "bad", "message"), [
    (("b", "a", "k"), math.nan, "probe: input 'a' = nan is not finite"),
    (("a", "b", "k"), -math.inf, "probe: input 'b' = -inf is not finite"),
    (("b", "a", "k"), 1.5, r"probe: input 'a' = 1.5 m outside its physical range \[-1, 1\]"),
    (("b", "k", "a"), -0.5, r"probe: parameter 'k' = -0.5 1 outside its physical range \[0, 10\]"),
])
def test_a_bad_value_names_the_variable_and_only_the_values_before_it_are_set(facade, order, bad, message):
    """The second value of the block is bad: the first is set, the second and third are not."""
    probe = make_probe(facade)
    good = {"a": 0.25, "b": 4.0, "k": 3.0}
    before = {name: getattr(probe, name) for name in order}
    values = [good[order[0]], bad, good[order[2]]]
    version = probe.parameter_version
    with pytest.raises(facade.UnitInputError, match=message):
        probe.set_real(refs(probe, *order), values)
    assert getattr(probe, order[0]) == good[order[0]]
    assert [getattr(probe, name) for name in order[1:]] == [before[name] for name in order[1:]]
    assert probe.parameter_version == version


def test_outputs_set_by_a_master_are_not_checked_but_a_non_finite_output_after_a_step_fails(facade):
    probe = make_probe(facade)
    probe.set_real(refs(probe, "z"), [math.nan])     # an output: stored, not checked
    assert math.isnan(probe.z)
    probe.k = math.inf
    with pytest.raises(facade.UnitInputError, match="probe: output 'z' = inf is not finite"):
        probe.do_step(0.01, 0.01)


def test_parameters_are_counted_and_wrong_calls_are_errors(facade):
    probe = make_probe(facade)
    version = probe.parameter_version
    probe.set_real(refs(probe, "a", "k"), [0.1, 3.0])
    probe.set_real(refs(probe, "a", "k"), (v for v in (0.2, 4.0)))     # any iterable of values
    assert (probe.a, probe.k, probe.parameter_version) == (0.2, 4.0, version + 2)
    with pytest.raises(ValueError, match="probe: set_real of 2 value references got 1 values"):
        probe.set_real(refs(probe, "a", "k"), [0.1])
    with pytest.raises(facade.UnitInputError, match="probe: value reference 999 is not a Real variable"):
        probe.set_real([999], [0.0])
    with pytest.raises(facade.UnitInputError, match="probe: value reference 999 is not a Real variable"):
        probe.get_real([999])


def test_a_reused_reference_list_changed_in_place_gets_its_own_plan(facade):
    """The last block's plan is reused only for an equal list of references."""
    probe = make_probe(facade)
    block = refs(probe, "a", "b")
    probe.set_real(block, [0.5, 2.0])
    block[:] = refs(probe, "b", "a")
    probe.set_real(block, [3.0, -0.5])
    assert (probe.a, probe.b) == (-0.5, 3.0)
    assert probe.get_real(block) == [3.0, -0.5]


def test_the_outputs_read_after_a_step_are_their_values_at_the_read(facade):
    """The outputs read (and checked) at the end of a step are handed to the next read of every
    output only while nothing changed since: a value written after the step is the one read, and
    each read returns a list of its own."""
    probe = make_probe(facade)
    outputs = refs(probe, "y", "z")
    probe.do_step(0.01, 0.01)
    first = probe.get_real(outputs)
    assert first == [probe.y, 2.0 * probe.k]
    first[1] = -1.0                                   # the caller's list: no effect on the next read
    assert probe.get_real(outputs) == [probe.y, 4.0]
    probe.do_step(0.02, 0.01)
    probe.z = 7.5                                     # written after the step, before the read
    assert probe.get_real(outputs) == [probe.y, 7.5]
    probe.do_step(0.03, 0.01)
    probe.set_real(refs(probe, "k"), [1.0])           # a set after the step changes no output
    assert probe.get_real(outputs) == [probe.y, 8.0]
    probe.do_step(0.04, 0.01)
    assert probe.get_real(refs(probe, "z")) == [5.0]  # another block: read at the call
    assert probe.get_real(outputs) == [probe.y, 5.0]


def test_a_step_that_writes_nothing_after_a_checked_read_still_finds_what_was_written_before_it(facade):
    """A feedthrough unit's outputs refreshed and checked by a read before the step need no new
    check when the step writes nothing; anything written after that read is checked at the step."""
    probe = make_probe(facade)
    probe.quiet = True
    probe.set_real(refs(probe, "a", "b"), [0.5, 1.0])
    assert probe.get_real(refs(probe, "y")) == [1.5]
    assert probe.do_step(0.01, 0.01)
    assert probe.get_real(refs(probe, "y", "z")) == [1.5, 2.0]   # z of make_probe's one loud step
    probe.set_real(refs(probe, "z"), [math.inf])     # an output: stored, not checked at the set
    with pytest.raises(facade.UnitInputError, match="probe: output 'z' = inf is not finite"):
        probe.do_step(0.02, 0.01)
    probe = make_probe(facade)
    probe.quiet = True
    assert probe.get_real(refs(probe, "y")) == [0.0]
    probe.y = math.nan                               # written by the unit after the checked read
    with pytest.raises(facade.UnitInputError, match="probe: output 'y' = nan is not finite"):
        probe.do_step(0.01, 0.01)


def test_the_compiled_module_is_the_source_beside_it(compiled_facade):
    assert Path(compiled_facade.__file__).suffix == ".so"
    assert (Path(compiled_facade.__file__).parent / "facade.py").read_bytes() == \
        (COMMON_PACKAGE / "facade.py").read_bytes()


def test_a_read_into_a_buffer_gives_the_values_get_real_returns(facade):
    """``get_real_into`` (the read the in-process engine uses) writes what ``get_real`` returns,
    feedthrough refresh and the outputs read at the end of a step included."""
    import numpy as np

    from master.inprocess import READ_INTO

    assert facade.READ_INTO == READ_INTO
    probe, twin = make_probe(facade), make_probe(facade)
    outputs, block = refs(probe, "y", "z"), refs(probe, "b", "a", "k")
    for t, values in ((0.01, [3.0, 0.5, 4.0]), (0.02, [-2.0, -1.0, 0.0])):
        for unit in (probe, twin):
            unit.set_real(block, values)
        out = np.full(2, np.nan)
        getattr(probe, READ_INTO)(outputs, out)                  # feedthrough re-evaluated
        assert out.tolist() == twin.get_real(outputs)
        for unit in (probe, twin):
            unit.do_step(t, 0.01)
        getattr(probe, READ_INTO)(outputs, out)                  # the outputs read at the step's end
        assert out.tolist() == twin.get_real(outputs) == [probe.y, probe.z]
    with pytest.raises(facade.UnitInputError, match="probe: value reference 999 is not a Real variable"):
        getattr(probe, READ_INTO)([999], np.zeros(1))


def test_in_initialization_mode_a_set_of_the_values_already_there_does_not_restart_the_unit(facade):
    """A master sweeping its connections until they settle sets the same values again; the unit
    restarts (``start``) only where a value changed, bit for bit (-0.0 is not 0.0)."""

    class Counted(facade.UnitSlave):
        unit_name = "counted"

        def __init__(self, **kwargs) -> None:
            super().__init__(**kwargs)
            self.add_input("a", 0.0, "m", "ranged input", -1.0, 1.0)
            self.add_parameter("k", 2.0, "1", "ranged parameter", 0.0, 10.0)
            self.add_output("y", 0.0, "m", "k a", None)
            self.starts = 0

        def start(self) -> None:
            self.starts += 1
            self.y = self.k * self.a

    unit = Counted(instance_name="counted")
    unit.enter_initialization_mode()
    block, y = refs(unit, "a", "k"), refs(unit, "y")
    sweeps = [([0.5, 2.0], 1), ([0.5, 2.0], 0), ([0.5, 3.0], 1), ([0.5, 3.0], 0), ([0.0, 3.0], 1),
              ([-0.0, 3.0], 1), ([-0.0, 3.0], 0)]
    for values, restarts in sweeps:
        before = unit.starts
        unit.set_real(block, values)
        assert unit.get_real(y) == [values[0] * values[1]]
        assert unit.starts - before == restarts, values
    version = unit.parameter_version
    unit.set_real(block, [-0.0, 3.0])                  # unchanged: the parameter counts no set
    assert unit.parameter_version == version
    unit.exit_initialization_mode()
    unit.do_step(0.0, 0.01)
    unit.set_real(block, [-0.0, 3.0])                  # after initialization every set counts
    assert unit.parameter_version == version + 1

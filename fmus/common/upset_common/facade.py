"""Thin FMI 2.0 facade base shared by every unit of the project.

A unit's facade subclasses :class:`UnitSlave`, declares its variables with
``add_input`` / ``add_output`` / ``add_parameter`` (or ``add_parameters_from`` a core's
settings dataclass) and implements the life-cycle hooks:

* ``start()``: build the core from the parameters, start it from the current inputs and
  publish the outputs. The base calls it at ``exit_initialization_mode`` and, in
  initialization mode, before outputs are read after an input or parameter changed, so the
  outputs follow the inputs while a master propagates start values through the system;
* ``step(current_time, step_size)``: advance the core over one communication step;
* ``evaluate()``, for outputs with direct feedthrough: recompute them from the inputs.

Physics stays in the unit's plain-Python core; this module only knows FMI.

What the base class does for every unit:

* stores each Real variable as a plain instance attribute named like the
  variable, with fast ``get_real`` / ``set_real`` / ``get_integer``: the value
  references of a call are mapped once to a prepared plan (cached per
  value-reference tuple; a master asks for the same block every step): an
  ``operator.itemgetter`` over the instance ``__dict__`` for a get; for a set the
  names, one ``sum`` that is finite only when every value is, and a chained
  comparison for each value with a finite range, then one ``__dict__.update``; the calls a
  facade class does not override are the bound methods of its ``_FastPath``, put into the
  instance ``__dict__`` (where pythonfmu's bridge finds them by name);
* counts parameter changes in ``parameter_version`` (bumped by every set of a
  Real, Integer or String parameter), so a unit can rebuild a model only when a
  parameter changed instead of comparing all parameters every step;
* rejects NaN/infinite inputs and parameters with an exception whose message
  names the unit and the variable (pythonfmu reports every Python exception as
  fmi2Fatal with the message in the FMU log); parameters are range-checked when
  set, inputs from the first ``doStep`` on (in initialization mode a master may
  hold linked inputs at 0 until the values propagate);
* checks after ``start`` and every ``step`` that each Real output is finite (compiled: into the
  list that the next ``get_real`` of every output returns while nothing changed since the step);
  a unit that writes and checks its outputs itself hands the base that list instead
  (``publish_outputs``, from ``step`` or ``evaluate``), and the base skips its own read; a unit
  on :class:`HoldingUnitSlave` writes no output attribute at all (``hold_outputs``): the published
  list is where its Real outputs are, read by value reference or, by name, through ``__getattr__``;
* re-evaluates direct-feedthrough outputs lazily: after an input changed, the
  next ``get_real`` calls ``evaluate()`` first, so a Gauss-Seidel master sees
  outputs consistent with the inputs of the current communication point;
* registers, at a unit's first instance in a process, the exit release of its FMU library's
  pythonfmu interpreter state (:mod:`.exit_release`);
* writes a complete modelDescription: unit definitions with ``rad``/``deg``
  display units, ``displayUnit`` on angles, ``ModelStructure`` with
  ``Outputs``, ``InitialUnknowns`` and ``dependencies`` (empty for outputs
  without direct feedthrough), Integer variables ``discrete``, and a GUID that
  is a hash of the FMU's resources (stable for a given source version).

The build bundles this package into each FMU as ``upset_common_<digest>``, a name made from its
files (``upset.build.common_package_name``), so the FMUs of one build share one copy in a process
and no other version is mistaken for it; the build compiles it with Cython (pure-Python mode:
this file, uncompiled, is the fallback), so it imports its siblings relatively. At instantiation
each FMU logs which of its packages run compiled ("compiled core") or as Python ("pure-Python
core").
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import operator
import uuid
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Initial

from .compiled import core_report
from .exit_release import release_at_exit
from .signals import SIGNALS

try:  # Cython is a build-time dependency: without it (or uncompiled) the plain-Python paths run
    import cython

    _COMPILED = cython.compiled
except ImportError:  # pragma: no cover - the run-time environment of an FMU
    _COMPILED = False

#: SI unit -> (display unit, factor, offset) as FMI DisplayUnit, display = factor*si + offset.
DISPLAY_UNITS: dict[str, tuple[str, float, float]] = {
    "rad": ("deg", 180.0 / math.pi, 0.0),
    "rad/s": ("deg/s", 180.0 / math.pi, 0.0),
    "rad/s2": ("deg/s2", 180.0 / math.pi, 0.0),
}

#: SI base-unit exponents written into UnitDefinitions (kg, m, s, A, K, mol, cd, rad).
BASE_UNITS: dict[str, dict[str, int]] = {
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "s": {"s": 1},
    "1/s": {"s": -1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "kg/m3": {"kg": 1, "m": -3},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "K": {"K": 1},
    "1": {},
}


class UnitInputError(ValueError):
    """A value handed to a unit is not acceptable; the message names unit and variable."""


@dataclass
class VariableMeta:
    """What the modelDescription needs beyond pythonfmu's own attributes."""

    name: str
    causality: str
    unit: str = ""
    depends_on: tuple[str, ...] | None = None  # None: all inputs; (): no feedthrough
    low: float = -math.inf
    high: float = math.inf
    extra: dict[str, str] = field(default_factory=dict)


#: kind of each value of a set plan: an output (not checked), a checked input, a checked parameter
_OUTPUT, _INPUT, _PARAMETER = 0, 1, 2


class _GetPlan:
    """A prepared read of one tuple of value references: their names in the instance ``__dict__``
    or, for a unit holding its outputs (``HoldingUnitSlave``), their positions in the list of
    its outputs (``held_at``)."""

    def __init__(self, names: tuple[str, ...], held_at: tuple[int, ...] | None = None) -> None:
        self.names = names
        self.n = len(names)
        #: the uncompiled path's reader (one C call); unused when compiled
        self.pick = operator.itemgetter(*names) if len(names) > 1 else None
        #: per name, its position in the held outputs, or -1 for a name in the instance
        #: ``__dict__``; None when the unit holds no outputs
        self.held_at = held_at
        #: the plan reads every held output, in order (its values are the held list)
        self.all_held = held_at is not None and held_at == tuple(range(len(names)))

    def values(self, attributes: dict, held: list | None = None) -> list:
        """The values under ``names``, in order, as a new list (the list pythonfmu's bridge reads);
        ``held``: the unit's held outputs, if it holds them."""
        if self.held_at is not None:
            return self.held_values(attributes, held)
        if _COMPILED:
            out = [None] * self.n
            for i in range(self.n):
                out[i] = attributes[self.names[i]]
            return out
        if self.pick is None:
            return [attributes[name] for name in self.names]
        return list(self.pick(attributes))

    def held_values(self, attributes: dict, held: list) -> list:
        """The values in order as a new list: each from ``held`` at its position in ``held_at``,
        or from ``attributes`` under its name where that position is -1."""
        out = [None] * self.n
        for i in range(self.n):
            position = self.held_at[i]
            out[i] = held[position] if position >= 0 else attributes[self.names[i]]
        return out

    def values_into(self, attributes: dict, out, held: list | None = None) -> None:
        """The values under ``names``, in order, written into ``out`` (float64, one per name)."""
        if self.held_at is not None:
            self.copy_into(self.held_values(attributes, held), out)
            return
        for i in range(self.n):
            out[i] = attributes[self.names[i]]

    def copy_into(self, values: list, out) -> None:
        """``values`` (one per name, as :meth:`values` returns them) written into ``out``."""
        for i in range(self.n):
            out[i] = values[i]

    def integers(self, attributes: dict) -> list:
        """The values under ``names`` as Python ints, in order, as a new list."""
        if _COMPILED:
            out = [None] * self.n
            for i in range(self.n):
                out[i] = int(attributes[self.names[i]])
            return out
        return [int(attributes[name]) for name in self.names]

    def checked_values(self, attributes: dict) -> list | None:
        """``values``, or None if one of them is NaN or infinite (compiled path only)."""
        out = [None] * self.n
        for i in range(self.n):
            item = attributes[self.names[i]]
            value = item
            if value - value != 0.0:     # NaN for NaN and infinities
                return None
            out[i] = item
        return out

    def first_not_finite(self, attributes: dict) -> int:
        """Position of the first value under ``names`` that is NaN or infinite, or -1."""
        if _COMPILED:
            for i in range(self.n):
                value = attributes[self.names[i]]
                if value - value != 0.0:     # NaN for NaN and infinities
                    return i
            return -1
        values = list(self.pick(attributes)) if self.pick is not None else self.values(attributes)
        total = sum(values)
        if not (total - total):   # finite only when every value is (or the sum overflowed)
            return -1
        for i in range(self.n):
            if not math.isfinite(values[i]):
                return i
        return -1


class _SetPlan:
    """A prepared ``set_real`` of one tuple of value references (see ``UnitSlave.set_real``)."""

    def __init__(self, names: tuple[str, ...], kinds: bytes, lows: tuple[float, ...],
                 highs: tuple[float, ...]) -> None:
        self.names = names
        self.kinds = kinds          # _OUTPUT, _INPUT or _PARAMETER per value (one byte each)
        self.lows = lows            # range per value (-inf, inf for outputs and unranged values)
        self.highs = highs
        self.n = len(names)
        self.parameters = kinds.count(_PARAMETER)
        #: the uncompiled path: positions of checked values, and of those with a finite bound
        self.checked = tuple(i for i, kind in enumerate(kinds) if kind != _OUTPUT)
        self.ranged = tuple((i, lows[i], highs[i]) for i in self.checked
                            if math.isfinite(lows[i]) or math.isfinite(highs[i]))

    def apply(self, attributes: dict, values: list) -> int:
        """Set ``values`` (as many as ``names``) into ``attributes`` in order, checking each
        input and parameter (finite, within [low, high]); returns -1, or the position of the first
        value that fails, with only the values before it set."""
        if _COMPILED:
            for i in range(self.n):
                item = values[i]
                if self.kinds[i] != _OUTPUT:
                    value = item
                    low = self.lows[i]
                    high = self.highs[i]
                    if not (value - value == 0.0 and low <= value <= high):
                        return i
                attributes[self.names[i]] = item
            return -1
        total = sum(values)
        passed = not (total - total)   # finite only when every value is (or the sum overflowed)
        if passed:
            for position, low, high in self.ranged:
                if not low <= values[position] <= high:
                    passed = False
                    break
        if not passed:
            for position in self.checked:
                value = values[position]
                if (value - value) or not self.lows[position] <= value <= self.highs[position]:
                    attributes.update(zip(self.names[:position], values[:position]))  # noqa: B905
                    return position
        attributes.update(zip(self.names, values))  # noqa: B905 (lengths checked by the caller)
        return -1

    def unchanged(self, attributes: dict, values: list) -> bool:
        """True when every value is the one under its name already, bit for bit (so 0.0 is not
        -0.0, and NaN is never unchanged)."""
        for i in range(self.n):
            old = attributes[self.names[i]]
            new = values[i]
            if not (old == new and (old != 0.0 or math.copysign(1.0, old) == math.copysign(1.0, new))):
                return False
        return True

    def parameters_before(self, position: int) -> int:
        """How many of the values before ``position`` are parameters."""
        return self.kinds[:position].count(_PARAMETER)


#: the FMI calls a facade serves through its ``_FastPath`` unless its class overrides them
FAST_CALLS = ("get_real", "set_real", "get_integer", "do_step")
#: served beside a fast ``get_real``: the same read written into a float64 buffer instead of
#: returned as a list (what a master calling the facade in its own interpreter reads through)
READ_INTO = "get_real_into"


class _FastPath:
    """The per-call work of one facade's ``get_real``, ``set_real``, ``get_integer`` and ``do_step``.

    pythonfmu's bridge looks each call up by name on the facade instance; the base puts this
    object's bound methods into the instance ``__dict__`` (for the calls its class does not
    override), so a call reaches them without binding a method, and the state they use is in
    fields of this object (compiled: C fields) instead of instance attributes. The values and
    the flags shared with the unit's hooks (``_dirty``, ``_initializing``, ``_has_feedthrough``,
    ``parameter_version``) stay in the instance ``__dict__``, read and written here directly.
    """

    def __init__(self, slave: Fmi2Slave) -> None:
        self.slave = slave
        self.attributes = slave.__dict__
        #: tuple of vrs -> plan, and the last plan used with the list of its vrs (a master asks for
        #: the same block every step); the set plans are those of the ranges in force
        self.set_plans: dict[tuple[int, ...], _SetPlan] = {}
        self.last_set_vrs: list | None = None
        self.last_set: _SetPlan | None = None
        self.real_getters: dict[tuple[int, ...], _GetPlan] = {}
        self.last_get_vrs: list | None = None
        self.last_get: _GetPlan | None = None
        self.int_getters: dict[tuple[int, ...], _GetPlan] = {}
        self.last_int_vrs: list | None = None
        self.last_int: _GetPlan | None = None
        #: every Real output (built at the first check), and whether the inputs' ranges apply yet
        self.output_check: _GetPlan | None = None
        self.inputs_unchecked = True
        #: compiled: the values of ``output_check`` read (and checked) at the end of the last
        #: ``do_step``, and the version of the instance ``__dict__`` then (CPython changes it with
        #: every modification): the next ``get_real`` of every output returns that list as long as
        #: the ``__dict__`` is unchanged since, instead of reading the values again
        self.snapshot: list | None = None
        self.snapshot_version = 0
        #: compiled: the version of the instance ``__dict__`` when its outputs were last found
        #: finite (after a refresh or a step); a ``do_step`` that leaves it unchanged has nothing
        #: new to check (a feedthrough unit evaluated in the ``get_real`` before the step)
        self.checked_version = 0
        #: the list of every Real output's value the unit handed over in the hook running now
        #: (``UnitSlave.publish_outputs``); cleared before each hook the base calls
        self.published = None
        #: a unit holding its outputs (``HoldingUnitSlave``): the last list it published (at
        #: first the start values), each output's position in it, and the length of the instance
        #: ``__dict__`` when no output name was in it (a longer one is searched for one)
        self.held = None
        self.held_index = None
        self.held_dict_len = 0

    def take_published(self) -> list | None:
        """The list the unit published in the hook just run (``UnitSlave.publish_outputs``), or None
        if it published none; cleared. A list whose length is not the number of Real outputs is an
        error naming the unit."""
        published = self.published
        if published is None:
            return None
        self.published = None
        check: _GetPlan = self.output_check
        if check is None:
            check = self.output_check = self.slave._output_plan()
        if len(published) != check.n:
            raise UnitInputError(f"{self.slave.unit_name}: {len(published)} output values published "
                                 f"for {check.n} Real outputs")
        if self.held is not None:
            if len(self.attributes) != self.held_dict_len:
                self.slave._check_no_output_attribute()
            self.held = published
        return published

    def forget_set_plans(self) -> None:
        """Drop the prepared set plans (the ranges in force changed)."""
        self.set_plans = {}
        self.last_set_vrs = None
        self.last_set = None

    def set_real(self, vrs, values) -> None:
        """``UnitSlave.set_real``."""
        plan: _SetPlan = self.last_set
        if type(vrs) is not list or plan is None or vrs != self.last_set_vrs:
            key = vrs if type(vrs) is tuple else tuple(vrs)
            plan = self.set_plans.get(key)
            if plan is None:
                plan = self.slave._prepare_set(key)
                self.set_plans[key] = plan
            self.last_set_vrs = list(key)
            self.last_set = plan
        if type(values) is not list:
            values = list(values)
        if len(values) != plan.n:
            raise ValueError(f"{self.slave.unit_name}: set_real of {plan.n} value references "
                             f"got {len(values)} values")
        attributes: dict = self.attributes
        if attributes["_initializing"] and plan.unchanged(attributes, values):
            return   # a master's sweep that brings the values already set: no restart of the unit
        position = plan.apply(attributes, values)
        if position >= 0:
            attributes["parameter_version"] += plan.parameters_before(position)
            self.slave._reject(plan.names[position], values[position], plan.lows[position],
                               plan.highs[position])
        if plan.parameters:
            attributes["parameter_version"] += plan.parameters
        attributes["_dirty"] = True

    def refresh(self) -> None:
        """The outputs brought up to date with the inputs (see ``UnitSlave.get_real``): in
        initialization mode ``start``, then ``evaluate`` for a unit with direct feedthrough; then the
        outputs checked finite, unless the unit published them (``UnitSlave.publish_outputs``:
        compiled, its list is then what the next get of every output returns)."""
        slave = self.slave
        attributes: dict = self.attributes
        self.published = None
        if attributes["_initializing"]:
            slave.start()
        if attributes["_has_feedthrough"]:
            slave.evaluate()
        published = self.take_published()
        if published is None:
            slave._check_outputs()
        attributes["_dirty"] = False
        if _COMPILED and _DICT_VERSIONED:  # noqa: F821 (facade.pxd)
            self.checked_version = _dict_version(attributes)  # noqa: F821 (facade.pxd)
            if published is not None and self.held is None:
                self.snapshot = published
                self.snapshot_version = self.checked_version

    def real_plan(self, vrs) -> _GetPlan:
        """The get plan of the Real value references ``vrs``, after refreshing the feedthrough
        outputs an input changed."""
        attributes: dict = self.attributes
        if (attributes["_has_feedthrough"] or attributes["_initializing"]) and attributes["_dirty"]:
            self.refresh()
        plan: _GetPlan = self.last_get
        if type(vrs) is not list or plan is None or vrs != self.last_get_vrs:
            key = vrs if type(vrs) is tuple else tuple(vrs)
            plan = self.real_getters.get(key)
            if plan is None:
                plan = self.slave._prepare_get(key)
                self.real_getters[key] = plan
            self.last_get_vrs = list(key)
            self.last_get = plan
        return plan

    def fresh_snapshot(self, plan: _GetPlan) -> list | None:
        """The outputs read at the end of the last ``do_step`` if ``plan`` reads every output and
        nothing changed since, else None; handed out once."""
        snapshot = self.snapshot
        if snapshot is None:
            return None
        self.snapshot = None   # handed out once: the caller owns the list
        if (plan.names is self.output_check.names
                and _dict_version(self.attributes) == self.snapshot_version):  # noqa: F821 (facade.pxd)
            return snapshot
        return None

    def get_real(self, vrs) -> list:
        """``UnitSlave.get_real``."""
        plan: _GetPlan = self.real_plan(vrs)
        if plan.all_held:
            return list(self.held)   # a copy: the held list stays the base's
        snapshot = self.fresh_snapshot(plan)
        if snapshot is not None:
            return snapshot
        return plan.values(self.attributes, self.held)

    def get_real_into(self, vrs, out) -> None:
        """``get_real`` of ``vrs`` written into ``out``, a writable float64 buffer with one item
        per value reference (:data:`READ_INTO`)."""
        plan: _GetPlan = self.real_plan(vrs)
        if plan.all_held:
            plan.copy_into(self.held, out)
            return
        snapshot = self.fresh_snapshot(plan)
        if snapshot is not None:
            plan.copy_into(snapshot, out)
        else:
            plan.values_into(self.attributes, out, self.held)

    def get_integer(self, vrs) -> list:
        """``UnitSlave.get_integer``."""
        attributes: dict = self.attributes
        if (attributes["_has_feedthrough"] or attributes["_initializing"]) and attributes["_dirty"]:
            self.refresh()
        plan: _GetPlan = self.last_int
        if type(vrs) is not list or plan is None or vrs != self.last_int_vrs:
            key = vrs if type(vrs) is tuple else tuple(vrs)
            plan = self.int_getters.get(key)
            if plan is None:
                plan = self.slave._prepare_integer(key)
                if plan is None:   # declared elsewhere (or not Integer: TypeError)
                    return Fmi2Slave.get_integer(self.slave, key)
                self.int_getters[key] = plan
            self.last_int_vrs = list(key)
            self.last_int = plan
        return plan.integers(attributes)

    def do_step(self, current_time, step_size) -> bool:
        """``UnitSlave.do_step``."""
        slave = self.slave
        if self.inputs_unchecked:
            slave._check_inputs()
        self.published = None
        slave.step(current_time, step_size)
        published = self.take_published()
        if self.held is not None:    # published and found finite by the unit, now or before
            return True
        if published is not None:    # written and found finite by the unit
            if _COMPILED and _DICT_VERSIONED:  # noqa: F821 (facade.pxd)
                self.snapshot = published
                self.snapshot_version = _dict_version(self.attributes)  # noqa: F821 (facade.pxd)
                self.checked_version = self.snapshot_version
            return True
        check: _GetPlan = self.output_check
        if check is not None and _COMPILED and _DICT_VERSIONED:  # noqa: F821 (facade.pxd)
            if _dict_version(self.attributes) == self.checked_version:  # noqa: F821 (facade.pxd)
                self.snapshot = None   # the step wrote nothing since the outputs were checked
                return True
            snapshot = check.checked_values(self.attributes)
            if snapshot is None:
                slave._check_outputs()
            self.snapshot = snapshot
            self.snapshot_version = _dict_version(self.attributes)  # noqa: F821 (facade.pxd)
            self.checked_version = self.snapshot_version
        elif check is None or check.first_not_finite(self.attributes) >= 0:
            slave._check_outputs()
        return True


class UnitSlave(Fmi2Slave):
    """Base facade: declare variables, implement ``start`` and ``step`` (and ``evaluate``)."""

    #: Short unit name used in every error message ("aero", "eom", ...).
    unit_name: str = "unit"
    #: Human description written into the modelDescription.
    description: str | None = None
    author = "upset-sim project"
    license = "see documentation/index.html in this FMU (section License)"

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        release_at_exit(self.resources)
        self._meta: dict[str, VariableMeta] = {}
        self._real_names: dict[int, str] = {}
        self._checked: dict[int, tuple[float, float]] = {}
        #: vr -> (name, low, high, is_parameter); low/high None for outputs (not checked).
        #: ``_ranged_plan`` checks every range; ``_lenient_plan`` (before the first doStep) only
        #: checks that inputs are finite; ``_set_plan`` is the one in force.
        self._ranged_plan: dict[int, tuple[str, float | None, float | None, bool]] = {}
        self._lenient_plan: dict[int, tuple[str, float | None, float | None, bool]] = {}
        self._set_plan = self._lenient_plan
        self._core_logged = False
        self._initializing = False
        #: settings dataclass -> the parameter names declared from its fields
        self._settings_fields: dict[type, tuple[str, ...]] = {}
        #: Integer vr -> attribute name, for the Integer variables declared through this base.
        self._int_names: dict[int, str] = {}
        #: Bumped whenever a parameter is set (compare with a saved value to detect changes).
        self.parameter_version = 0
        self._dirty = True
        self._has_feedthrough = False
        self._output_names: tuple[str, ...] | None = None
        #: the fast FMI calls (see _FastPath): its methods serve those this class does not override
        self._fast = _FastPath(self)
        for call in FAST_CALLS:
            if getattr(type(self), call) is getattr(UnitSlave, call):
                self.__dict__[call] = getattr(self._fast, call)
        if "get_real" in self.__dict__:
            self.__dict__[READ_INTO] = self._fast.get_real_into

    # ------------------------------------------------------------------ declaration
    def add_input(
        self,
        name: str,
        start: float,
        unit: str = "",
        description: str = "",
        low: float = -math.inf,
        high: float = math.inf,
    ) -> None:
        """Declare a continuous Real input; values outside [low, high] are rejected.

        ``unit`` is the SI unit, ``"1"`` for a dimensionless value; ``""`` declares none (a
        third-party-style variable the master copies unchanged)."""
        self._add_real(name, start, Fmi2Causality.input, None, unit, description, low, high)

    def add_signal_input(self, name: str, description: str = "") -> None:
        """Declare an input carrying the interface signal ``name`` with the unit, range and start
        value of ``upset_common.signals.SIGNALS``."""
        signal = SIGNALS[name]
        self.add_input(name, signal.start, signal.unit, description, signal.low, signal.high)

    def add_output(
        self,
        name: str,
        start: float = 0.0,
        unit: str = "",
        description: str = "",
        depends_on: Sequence[str] | None = (),
    ) -> None:
        """Declare a Real output.

        ``depends_on`` lists the inputs with direct feedthrough to this output:
        ``()`` (default) for state-like outputs computed in ``do_step``, ``None``
        for "all inputs". Any non-empty dependency makes ``evaluate`` run lazily.
        """
        deps = None if depends_on is None else tuple(depends_on)
        if deps is None or deps:
            self._has_feedthrough = True
        self._add_real(name, start, Fmi2Causality.output, None, unit, description,
                       -math.inf, math.inf, depends_on=deps)

    def add_parameter(
        self,
        name: str,
        start: float,
        unit: str = "",
        description: str = "",
        low: float = -math.inf,
        high: float = math.inf,
        tunable: bool = False,
    ) -> None:
        """Declare a Real parameter (fixed unless ``tunable``), range-checked when set."""
        variability = Fmi2Variability.tunable if tunable else Fmi2Variability.fixed
        self._add_real(name, start, Fmi2Causality.parameter, variability, unit, description, low, high)

    def add_integer_parameter(self, name: str, start: int, description: str = "",
                              low: int | None = None, high: int | None = None, tunable: bool = False) -> None:
        """Declare an Integer parameter (fixed unless ``tunable``), range-checked when set."""
        setattr(self, name, int(start))
        variability = Fmi2Variability.tunable if tunable else Fmi2Variability.fixed
        self.register_variable(Integer(name, causality=Fmi2Causality.parameter,
                                       variability=variability, description=description,
                                       setter=self._integer_setter(name, low, high)))
        self._int_names[len(self.vars) - 1] = name
        self._meta[name] = VariableMeta(name, "parameter")

    def add_integer_output(self, name: str, start: int = 0, description: str = "",
                           depends_on: Sequence[str] | None = ()) -> None:
        """Declare a discrete Integer output (flags, phase numbers)."""
        setattr(self, name, int(start))
        self.register_variable(Integer(name, causality=Fmi2Causality.output,
                                       variability=Fmi2Variability.discrete, description=description))
        self._int_names[len(self.vars) - 1] = name
        deps = None if depends_on is None else tuple(depends_on)
        if deps is None or deps:
            self._has_feedthrough = True
        self._meta[name] = VariableMeta(name, "output", depends_on=deps)

    def add_string_parameter(self, name: str, start: str, description: str = "") -> None:
        """Declare a String parameter (fixed), e.g. a model variant name or a file name."""
        setattr(self, name, str(start))
        self.register_variable(String(name, causality=Fmi2Causality.parameter,
                                      variability=Fmi2Variability.fixed, description=description,
                                      setter=self._string_setter(name)))
        self._meta[name] = VariableMeta(name, "parameter")

    def _add_real(self, name, start, causality, variability, unit, description, low, high,
                  depends_on=None) -> None:
        if isinstance(getattr(type(self), name, None), property):
            raise TypeError(f"{self.unit_name}: Real variable '{name}' must be a plain attribute, "
                            "not a property (get_real/set_real use the instance __dict__)")
        if self._fast.held is not None:
            raise TypeError(f"{self.unit_name}: Real variable '{name}' declared after hold_outputs()")
        setattr(self, name, float(start))
        kwargs = dict(causality=causality, description=description or None)
        if variability is not None:
            kwargs["variability"] = variability
        if causality == Fmi2Causality.output:
            kwargs["variability"] = Fmi2Variability.continuous
        self.register_variable(Real(name, **kwargs))
        vr = len(self.vars) - 1
        self._real_names[vr] = name
        if causality in (Fmi2Causality.input, Fmi2Causality.parameter):
            is_parameter = causality == Fmi2Causality.parameter
            self._checked[vr] = (low, high)
            self._ranged_plan[vr] = (name, float(low), float(high), is_parameter)
            self._lenient_plan[vr] = ((name, float(low), float(high), True) if is_parameter
                                      else (name, -math.inf, math.inf, False))
        else:
            self._ranged_plan[vr] = self._lenient_plan[vr] = (name, None, None, False)
        self._meta[name] = VariableMeta(name, causality.name, unit, depends_on, low, high)

    def add_parameters_from(self, settings: type, skip: Iterable[str] = (),
                            starts: dict[str, object] | None = None) -> tuple[str, ...]:
        """Declare one parameter per field of the dataclass ``settings`` that carries setting
        metadata (``upset_common.settings.setting``: unit, range, description); bool and int
        fields become Integer parameters, str fields String parameters, float fields Real ones.
        The start value is the field's default unless ``starts`` gives another."""
        defaults = settings()
        starts = starts or {}
        declared = []
        for item in dataclasses.fields(settings):
            meta = item.metadata
            if "description" not in meta or item.name in skip:
                continue
            default = starts.get(item.name, getattr(defaults, item.name))
            low, high, text = meta["low"], meta["high"], meta["description"]
            if isinstance(default, bool | int):
                self.add_integer_parameter(item.name, int(default), text,
                                           None if math.isinf(low) else int(low),
                                           None if math.isinf(high) else int(high), meta["tunable"])
            elif isinstance(default, str):
                self.add_string_parameter(item.name, default, text)
            else:
                self.add_parameter(item.name, default, meta["unit"], text, low, high, meta["tunable"])
            declared.append(item.name)
        self._settings_fields[settings] = tuple(declared)
        return tuple(declared)

    def settings_values(self, settings: type) -> dict[str, object]:
        """The current values of the parameters declared from ``settings``, typed as its fields."""
        defaults = settings()
        values: dict[str, object] = {}
        for name in self._settings_fields[settings]:
            value = getattr(self, name)
            values[name] = type(getattr(defaults, name))(value)
        return values

    def _integer_setter(self, name: str, low: int | None, high: int | None):
        def setter(value: int) -> None:
            if (low is not None and value < low) or (high is not None and value > high):
                raise UnitInputError(
                    f"{self.unit_name}: parameter '{name}' = {value} outside [{low}, {high}]")
            setattr(self, name, int(value))
            self.parameter_version += 1
            self._dirty = True
        return setter

    def _string_setter(self, name: str):
        def setter(value: str) -> None:
            setattr(self, name, value)
            self.parameter_version += 1
            self._dirty = True
        return setter

    # ------------------------------------------------------------------ life cycle
    def start(self) -> None:
        """Hook: build the core from the parameters, start it from the current inputs, publish
        the outputs. Called at ``exit_initialization_mode`` and, in initialization mode, before
        outputs are read after a set (so outputs follow inputs while a master propagates)."""

    def step(self, current_time: float, step_size: float) -> None:
        """Hook: advance the core from ``current_time`` over ``step_size`` s, publish the outputs."""

    def setup_experiment(self, start_time: float, stop_time: float | None, tolerance: float | None) -> None:
        self.log_core()

    def enter_initialization_mode(self) -> None:
        self.log_core()
        self._initializing = True
        self._dirty = True

    def log_core(self) -> None:
        """Log once which packages of this FMU run compiled: "<package>: compiled core (...)" or
        "<package>: pure-Python core", for the unit's core (``upset_<unit>``) and this package.

        Logged on fmi2SetupExperiment (or fmi2EnterInitializationMode, whichever comes first):
        pythonfmu delivers a message logged inside fmi2Instantiate only with the next call."""
        if self._core_logged:
            return
        self._core_logged = True
        common = __name__.rpartition(".")[0]
        self.log(f"{self.unit_name}: {core_report(f'upset_{self.unit_name}')}; {core_report(common)}")

    def exit_initialization_mode(self) -> None:
        self._initializing = False
        self.start()
        self._check_outputs()
        self._dirty = True

    def do_step(self, current_time: float, step_size: float) -> bool:
        return self._fast.do_step(current_time, step_size)

    @property
    def initializing(self) -> bool:
        """True between enter_ and exit_initialization_mode."""
        return self._initializing

    def _check_inputs(self) -> None:
        """Check every input against its range (first doStep), then check each set from now on."""
        attributes = self.__dict__
        for name, low, high, is_parameter in self._ranged_plan.values():
            if low is None or is_parameter:
                continue
            value = attributes[name]
            if (value - value) or not low <= value <= high:
                self._reject(name, value, low, high)
        self._set_plan = self._ranged_plan
        self._fast.forget_set_plans()
        self._fast.inputs_unchecked = False

    def _check_outputs(self) -> None:
        """Fail naming the first Real output that is NaN or infinite."""
        fast = self._fast
        if fast.output_check is None:
            fast.output_check = self._output_plan()
        check = fast.output_check
        if fast.held is not None:
            position = next((i for i, value in enumerate(fast.held) if not math.isfinite(value)), -1)
        else:
            position = check.first_not_finite(self.__dict__)
        if position >= 0:
            name = check.names[position]
            self.fail(f"output '{name}' = {getattr(self, name)} is not finite")

    def _output_plan(self) -> _GetPlan:
        """The get plan of every Real output, in value-reference order."""
        names = self._real_output_names()
        return _GetPlan(names, None if self._fast.held is None else tuple(range(len(names))))

    def publish_outputs(self, values: list) -> None:
        """Hand the base every Real output's value, in value-reference order (the order of the
        outputs' declaration), as a new list that this unit has just written into its attributes
        (or, holding its outputs, instead of them: :meth:`HoldingUnitSlave.hold_outputs`) and found
        finite; call it at the end of ``step`` or ``evaluate``, after the last write of an output.
        The base then skips its own read and check of the outputs after that hook and (compiled)
        returns this list to the next ``get_real`` of every output while no value changed since;
        the list is the base's from then on."""
        self._fast.published = values

    # ------------------------------------------------------------------ errors
    def fail(self, message: str) -> None:
        """Raise a unit error; pythonfmu turns it into an FMU error with this message logged."""
        raise UnitInputError(f"{self.unit_name}: {message}")

    # ------------------------------------------------------------------ fast access
    def set_real(self, vrs: Iterable[int], values: Iterable[float]) -> None:
        self._fast.set_real(vrs, values)

    def _prepare_set(self, key: tuple[int, ...]) -> _SetPlan:
        """The set plan of the value references ``key`` under the plan in force."""
        names, kinds, lows, highs = [], bytearray(), [], []
        for vr in key:
            entry = self._set_plan.get(vr)
            if entry is None:
                raise UnitInputError(f"{self.unit_name}: value reference {vr} is not a Real variable")
            name, low, high, is_parameter = entry
            if low is None and self._fast.held is not None:
                raise UnitInputError(f"{self.unit_name}: output '{name}' is calculated by the unit "
                                     "and cannot be set")
            names.append(name)
            if low is None:
                kinds.append(_OUTPUT)
                lows.append(-math.inf)
                highs.append(math.inf)
            else:
                kinds.append(_PARAMETER if is_parameter else _INPUT)
                lows.append(low)
                highs.append(high)
        return _SetPlan(tuple(names), bytes(kinds), tuple(lows), tuple(highs))

    def _reject(self, name: str, value: float, low: float, high: float) -> None:
        meta = self._meta[name]
        if not math.isfinite(value):
            raise UnitInputError(f"{self.unit_name}: {meta.causality} '{name}' = {value} is not finite")
        raise UnitInputError(
            f"{self.unit_name}: {meta.causality} '{name}' = {value:g} {meta.unit} "
            f"outside its physical range [{low:g}, {high:g}]")

    def get_real(self, vrs: Iterable[int]) -> list[float]:
        return self._fast.get_real(vrs)

    def _prepare_get(self, key: tuple[int, ...]) -> _GetPlan:
        """The get plan of the Real value references ``key``."""
        names = self._real_names
        unknown = [vr for vr in key if vr not in names]
        if unknown:
            raise UnitInputError(f"{self.unit_name}: value reference {unknown[0]} is not a Real variable")
        plan_names = tuple(names[vr] for vr in key)
        outputs = self._real_output_names()
        index = self._fast.held_index
        held_at = None if index is None else tuple(index.get(name, -1) for name in plan_names)
        return _GetPlan(outputs if plan_names == outputs else plan_names, held_at)

    def _real_output_names(self) -> tuple[str, ...]:
        """The names of every Real output in value-reference order, one tuple for the instance
        (a get plan of exactly these shares it: see ``_FastPath.get_real``)."""
        if self._output_names is None:
            self._output_names = tuple(name for name in self._real_names.values()
                                       if self._meta[name].causality == "output")
        return self._output_names

    def get_integer(self, vrs: Iterable[int]) -> list[int]:
        return self._fast.get_integer(vrs)

    def _prepare_integer(self, key: tuple[int, ...]) -> _GetPlan | None:
        """The get plan of the Integer value references ``key``, None unless all were declared here."""
        if not all(vr in self._int_names for vr in key):
            return None
        return _GetPlan(tuple(self._int_names[vr] for vr in key))

    def evaluate(self) -> None:
        """Recompute direct-feedthrough outputs from the current inputs (override)."""

    def ensure_evaluated(self) -> None:
        """Run ``evaluate`` only if an input changed since the last evaluation (use in ``do_step``)."""
        if self._dirty:
            self.evaluate()
            self._dirty = False

    def mark_evaluated(self) -> None:
        """Call at the end of ``do_step`` when the outputs already match the inputs."""
        self._dirty = False

    # ------------------------------------------------------------------ model description
    def to_xml(self, model_options: dict[str, str] = dict()) -> Element:  # noqa: B006 (pythonfmu signature)
        """pythonfmu's modelDescription, completed (units, structure, stable GUID)."""
        root = super().to_xml(model_options)
        root.set("guid", "{" + str(self._stable_guid()) + "}")
        self._complete_variables(root)
        self._write_unit_definitions(root)
        self._write_model_structure(root)
        return root

    def _stable_guid(self) -> uuid.UUID:
        """UUID from a hash of every file in the resources folder (the staged sources)."""
        digest = hashlib.sha256()
        if self.resources:
            base = Path(self.resources)
            for path in sorted(p for p in base.rglob("*") if p.is_file()):
                if "__pycache__" in path.parts:
                    continue
                digest.update(str(path.relative_to(base)).encode())
                digest.update(path.read_bytes())
        digest.update(type(self).__name__.encode())
        return uuid.UUID(bytes=digest.digest()[:16], version=5)

    def _scalar_elements(self, root: Element) -> list[Element]:
        return list(root.find("ModelVariables"))

    def _complete_variables(self, root: Element) -> None:
        for element in self._scalar_elements(root):
            meta = self._meta.get(element.get("name"))
            typed = element[0]
            if typed.tag == "Integer" and element.get("causality") == "output":
                element.set("variability", "discrete")
            if meta is None or typed.tag != "Real":
                continue
            if meta.unit:                     # dimensionless Reals declare "1"
                typed.set("unit", meta.unit)
                if meta.unit in DISPLAY_UNITS:
                    typed.set("displayUnit", DISPLAY_UNITS[meta.unit][0])
            if math.isfinite(meta.low):
                typed.set("min", repr(meta.low))
            if math.isfinite(meta.high):
                typed.set("max", repr(meta.high))

    def _write_unit_definitions(self, root: Element) -> None:
        used = sorted({m.unit for m in self._meta.values() if m.unit})
        if not used:
            return
        definitions = Element("UnitDefinitions")
        for unit in used:
            node = SubElement(definitions, "Unit", name=unit)
            exponents = BASE_UNITS.get(unit)
            if exponents is not None:
                SubElement(node, "BaseUnit", {k: str(v) for k, v in exponents.items()})
            if unit in DISPLAY_UNITS:
                display, factor, offset = DISPLAY_UNITS[unit]
                SubElement(node, "DisplayUnit", name=display, factor=repr(factor), offset=repr(offset))
        # FMI 2.0 order: UnitDefinitions directly after the root's first children
        # (CoSimulation, before LogCategories).
        children = list(root)
        position = next(i for i, child in enumerate(children) if child.tag == "CoSimulation") + 1
        root.insert(position, definitions)

    def _write_model_structure(self, root: Element) -> None:
        elements = self._scalar_elements(root)
        index = {el.get("name"): i + 1 for i, el in enumerate(elements)}
        inputs = [el.get("name") for el in elements if el.get("causality") == "input"]
        outputs = [el.get("name") for el in elements if el.get("causality") == "output"]
        structure = root.find("ModelStructure")
        for child in list(structure):
            structure.remove(child)
        if not outputs:
            return
        outputs_node = SubElement(structure, "Outputs")
        initial_node = SubElement(structure, "InitialUnknowns")
        for name in outputs:
            deps = self._meta[name].depends_on if name in self._meta else None
            dep_names = inputs if deps is None else [d for d in deps]
            unknown = {"index": str(index[name]),
                       "dependencies": " ".join(str(index[d]) for d in dep_names)}
            SubElement(outputs_node, "Unknown", unknown)
            SubElement(initial_node, "Unknown", dict(unknown))
        for el in elements:
            if el.get("causality") == "output" and el.get("initial") is None:
                el.set("initial", Fmi2Initial.calculated.name)


class HoldingUnitSlave(UnitSlave):
    """A facade base whose unit keeps its Real outputs in the list it publishes, not in attributes
    (:meth:`hold_outputs`). Only such classes define ``__getattr__``, which CPython then consults
    on every attribute read of their instances; the other units' reads stay unhooked."""

    def hold_outputs(self) -> None:
        """Keep this unit's Real outputs out of its attributes, in the list it publishes.

        Call it in ``__init__`` after the last output is declared. The start values move from the
        attributes into the base's held list; from then on every hook that changes an output
        publishes the whole list (:meth:`publish_outputs`) and writes no output attribute. A read
        by value reference takes the values from the held list, a read by name (``unit.CL``) finds
        them through ``__getattr__``; no output is written into the instance ``__dict__`` per step
        (for a unit with many outputs, most of a step's dictionary work). Setting a held output
        is an error, as FMI 2.0 allows no ``fmi2SetReal`` of a calculated output."""
        fast = self._fast
        if fast.held is not None:
            return
        if fast.real_getters or fast.output_check is not None:
            raise TypeError(f"{self.unit_name}: hold_outputs() after the outputs were first read")
        names = self._real_output_names()
        fast.held = [self.__dict__.pop(name) for name in names]
        fast.held_index = {name: position for position, name in enumerate(names)}
        fast.held_dict_len = len(self.__dict__)
        fast.forget_set_plans()

    def __getattr__(self, name: str):
        """A held output read by name (:meth:`hold_outputs`): its value in the held list."""
        fast = self.__dict__.get("_fast")
        index = None if fast is None else fast.held_index
        if index is not None and name in index:
            return fast.held[index[name]]
        raise AttributeError(f"'{type(self).__name__}' object has no attribute '{name}'")

    def _check_no_output_attribute(self) -> None:
        """Fail naming a held output found in the instance ``__dict__`` (written by name, where it
        would hide the held value); else note the ``__dict__``'s new length."""
        fast = self._fast
        written = [name for name in fast.held_index if name in self.__dict__]
        if written:
            self.fail(f"output '{written[0]}' written as an attribute; a unit holding its outputs "
                      "publishes them (publish_outputs)")
        fast.held_dict_len = len(self.__dict__)

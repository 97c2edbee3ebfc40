"""The fixed-step co-simulation master: fmpy ``FMU2Slave`` per component, a fast step loop.

Entry point: :func:`run_system` (or :class:`Simulation` for a prepared system that is run once).

Per communication point ``t`` (see :mod:`master.ordering` for why this order is Gauss-Seidel):

1. due :class:`Event` s are applied, :class:`TimeTable` slots are evaluated at ``t``;
2. state units (no feedthrough) write their outputs straight into one big float64 buffer
   (one ``fmi2GetReal`` per unit, the unit's output block of the buffer *is* the C array);
3. feedthrough units in topological order gather their inputs from the buffer with a
   precomputed numpy index array (``numpy.take(..., out=)``, unit conversion in place),
   one ``fmi2SetReal``, then one ``fmi2GetReal``;
4. state units gather and set their inputs;
5. every unit's log row (Real outputs, Integer outputs as floats, chosen inputs) is written;
6. every unit steps from ``t`` to ``t + h``.

Integer (and Enumeration) outputs are read with one ``fmi2GetInteger`` per unit that has them;
Integer connections are copied the same way through an int32 buffer.  Boolean outputs and
inputs go through an int32 buffer of their own and Strings through a list of byte strings, with
calls only for the units that have them, so a unit of Reals makes one ``fmi2GetReal`` and one
``fmi2SetReal`` per step.  The C functions are called directly with prepared ``ctypes``
pointers; the loop allocates nothing per step besides the ctypes call frames (and, for String
outputs, the strings copied out of the FMU).

FMI 3.0 units (``fmpy.fmi3.FMU3Slave``) take part in the same buffers: their ``fmi3GetFloat64``,
``fmi3GetInt32``, ``fmi3GetBoolean`` and ``fmi3GetString`` are wrapped to the FMI 2.0 signatures
(:func:`_bind_fmi3`); they are instantiated without event mode and without early return.

A unit that asks to stop (``fmi2DoStep`` returns ``fmi2Discard`` and
``fmi2GetBooleanStatus(fmi2Terminated)`` is true, or ``fmi3DoStep`` sets
``terminateSimulation``) ends the run at the communication point before that step:
:attr:`RunResult.terminated` and the log's summary say ``terminated by <unit> at t = ... s``.
Any other status worse than ``fmi2Warning`` stops the run with a :class:`RunError` naming the
unit, the FMI function, the time and the FMU's last logged messages (captured from the logger
callback, printf arguments expanded).  The log is closed in every case with everything up to the
failure.
"""

from __future__ import annotations

import bisect
import contextlib
import ctypes
import json
import math
import platform
import sys
import time as _time
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from master.checks import (
    CheckReport,
    SystemCheckError,
    _a,
    check_input_policy,
    check_system,
    check_value,
    closest,
    convert_parameter_units,
)
from master.initialization import InitializationReport, sweep_until_settled
from master.inprocess import InProcessSlave, values_view
from master.instances import (
    LOG_SINKS,
    InstancePool,
    check_engine,
    default_engine,
    free_instance,
    new_instance,
)
from master.interface import FmuInterface, read_interface
from master.logging import INITIALIZATION_METADATA_NAME, RunLogger
from master.ordering import Schedule, schedule
from master.ssp import Component, Connection, ParameterBinding, System, read_ssd

_STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]
_WARNING = 1
_c_uint_p = ctypes.POINTER(ctypes.c_uint)


class RunError(RuntimeError):
    """An FMU failed during a run; ``unit``, ``time`` and ``fmu_message`` say where and why."""

    def __init__(self, unit: str, time: float, message: str, fmu_message: str = "") -> None:
        self.unit, self.time, self.fmu_message = unit, time, fmu_message
        text = f"unit '{unit}' failed at t={time:.6g} s: {message}"
        if fmu_message:
            text += f"; FMU log: {fmu_message}"
        super().__init__(text)


class SetupError(ValueError):
    """A run request does not fit the system (unknown names, bad time tables, ...)."""


# --------------------------------------------------------------------------- run inputs
@dataclass
class TimeTable:
    """Drives ``component.variable`` (an input) from a table, overriding its connection.

    ``interpolation``: ``linear`` (piecewise linear, held constant outside the table) or
    ``step`` (value of the last time <= t).
    """

    component: str
    variable: str
    times: list[float]
    values: list[float]
    interpolation: str = "linear"

    def __post_init__(self) -> None:
        where = f"time table {self.component}.{self.variable}"
        if self.interpolation not in ("linear", "step"):
            raise SetupError(f"{where}: interpolation '{self.interpolation}' is not linear or step")
        if len(self.times) != len(self.values) or not self.times:
            raise SetupError(f"{where}: needs equally many (>= 1) times and values")
        if any(b < a for a, b in zip(self.times, self.times[1:], strict=False)):
            raise SetupError(f"{where}: times must not decrease")
        if not all(math.isfinite(float(v)) for v in list(self.times) + list(self.values)):
            raise SetupError(f"{where}: times and values must be finite")
        self.times = [float(t) for t in self.times]
        self.values = [float(v) for v in self.values]

    def value_at(self, t: float) -> float:
        """The table's value at time ``t`` [s]."""
        times, values = self.times, self.values
        i = bisect.bisect_right(times, t)
        if i == 0:
            return values[0]
        if i == len(times) or self.interpolation == "step":
            return values[i - 1]
        t0, t1 = times[i - 1], times[i]
        w = (t - t0) / (t1 - t0)
        return values[i - 1] + w * (values[i] - values[i - 1])


@dataclass
class Event:
    """Sets ``component.variable`` (an input or a tunable parameter) to ``value`` at ``time``.

    An event on a connected or table-driven input replaces its source from then on.
    """

    time: float
    component: str
    variable: str
    value: float | int | bool | str


@dataclass
class Swap:
    """Replace a component's FMU; ``name_map`` maps the system's variable names to the new FMU's."""

    component: str
    fmu: Path
    name_map: dict[str, str] = field(default_factory=dict)

    def rename(self, name: str) -> str:
        return self.name_map.get(name, name)


def apply_swaps(system: System, swaps: Iterable[Swap]) -> System:
    """A copy of ``system`` with each swapped component pointing at its new FMU, names mapped."""
    swaps = {s.component: s for s in swaps}
    for name in swaps:
        if name not in system.components:
            raise SetupError(f"--use: no component '{name}' in system '{system.name}'"
                             f"{closest(name, list(system.components))}")
    if not swaps:
        return system
    components = {}
    for name, c in system.components.items():
        s = swaps.get(name)
        if s is None:
            components[name] = c
            continue
        connectors = [replace(k, name=s.rename(k.name)) for k in c.connectors]
        bindings = [ParameterBinding([replace(v, name=s.rename(v.name[len(b.prefix):])) for v in b.values],
                                     None, "", b.name, b.units) for b in c.bindings]
        components[name] = Component(name, str(Path(s.fmu).resolve()), connectors, bindings, c.type)

    def end(element: str, connector: str) -> str:
        return swaps[element].rename(connector) if element in swaps else connector

    connections = [Connection(c.start_element, end(c.start_element, c.start_connector),
                              c.end_element, end(c.end_element, c.end_connector))
                   for c in system.connections]
    return replace(system, components=components, connections=connections)


def _rename(swaps: dict[str, Swap], component: str, variable: str) -> str:
    return swaps[component].rename(variable) if component in swaps else variable


# --------------------------------------------------------------------------- stop conditions, results
@dataclass(frozen=True)
class StopCondition:
    """End the run at the first step where ``component.variable`` (an output) is above ``above``
    or below ``below`` (whichever is given); ``reason`` names it in the log and the summary."""

    component: str
    variable: str
    above: float | None = None
    below: float | None = None
    reason: str = "stop condition"

    def __post_init__(self) -> None:
        if (self.above is None) == (self.below is None):
            raise SetupError(f"stop condition '{self.reason}' on {self.component}.{self.variable} needs "
                             "exactly one of 'above' and 'below'")
        threshold = self.above if self.above is not None else self.below
        if not math.isfinite(threshold):
            raise SetupError(f"stop condition '{self.reason}': threshold {threshold!r} is not finite")

    def holds(self, value: float) -> bool:
        return value > self.above if self.above is not None else value < self.below

    def describe(self, value: float) -> str:
        sign, threshold = (">", self.above) if self.above is not None else ("<", self.below)
        return f"{self.component}.{self.variable} = {value:.6g} {sign} {threshold:g}"


@dataclass
class RunResult:
    """Recorded trajectories: per unit the column names and a (steps, columns) array."""

    times: np.ndarray
    columns: dict[str, list[str]]
    data: dict[str, np.ndarray]
    error: str | None = None
    wall_time: float = 0.0
    steps: int = 0
    #: seconds spent in the step loop alone (no instantiation, initialization or shutdown)
    loop_time: float = 0.0
    #: why the run ended before its duration (a stop condition held), else None
    stopped: str | None = None
    #: "terminated by <unit> at t = ... s" when a unit asked to end the simulation, else None
    terminated: str | None = None
    #: String outputs where they changed: unit -> {"time": [...], name: [...]}
    strings: dict[str, dict[str, list]] = field(default_factory=dict)
    #: "<reason> at t = ... s" when :attr:`Simulation.should_interrupt` ended the run, else None
    interrupted: str | None = None
    #: how initialization mode ended (None when the run failed before it ended)
    initialization: InitializationReport | None = None

    def frame(self, unit: str):
        """One unit's trajectory as a pandas DataFrame with a ``time`` column."""
        import pandas as pd

        frame = pd.DataFrame(self.data[unit], columns=self.columns[unit])
        frame.insert(0, "time", self.times)
        return frame

    def frames(self) -> dict:
        return {unit: self.frame(unit) for unit in self.data}

    def series(self, unit: str, name: str) -> np.ndarray:
        return self.data[unit][:, self.columns[unit].index(name)]

    def string_series(self, unit: str, name: str) -> list[str]:
        """One String output at every time of :attr:`times` (from its recorded changes)."""
        changes = self.strings[unit]
        positions = np.searchsorted(np.asarray(changes["time"]), self.times, side="right") - 1
        return [changes[name][i] if i >= 0 else "" for i in positions]


# --------------------------------------------------------------------------- one unit
class _Unit:
    """An instantiated FMU with its prepared buffers.

    ``get_real(handle, vrs, n, values)`` and its siblings have the FMI 2.0 signature for both FMI
    versions (FMI 3.0 functions are wrapped: :func:`_bind_fmi3`); ``do_step`` returns the FMI
    status, or :data:`_TERMINATE` / :data:`_EARLY_RETURN` for an FMI 3.0 step that asked for it.
    """

    def __init__(self, name: str, fmu_interface: FmuInterface, slave, functions: dict) -> None:
        self.name = name
        self.info = fmu_interface
        self.slave = slave
        self.handle = slave.component
        #: called directly in this interpreter (:mod:`master.inprocess`): its functions take lists of
        #: value references and ctypes arrays over the buffers (:meth:`values`), not C pointers
        self.in_process = isinstance(slave, InProcessSlave)
        self.fmi3 = fmu_interface.fmi_version == "3.0"
        self.function_prefix = _prefix(fmu_interface)
        (_bind_fmi3 if self.fmi3 else _bind_fmi2)(self, functions)
        real_out = fmu_interface.outputs("Real")
        int_out = fmu_interface.outputs("Integer") + fmu_interface.outputs("Enumeration")
        bool_out = fmu_interface.outputs("Boolean")
        str_out = fmu_interface.outputs("String")
        self.real_out_names = [v.name for v in real_out]
        self.int_out_names = [v.name for v in int_out]
        self.bool_out_names = [v.name for v in bool_out]
        self.str_out_names = [v.name for v in str_out]
        self.out_vr = _vrs(real_out)
        self.int_out_vr = _vrs(int_out)
        self.bool_out_vr = _vrs(bool_out)
        self.str_out_vr = _vrs(str_out)
        self.n_out, self.n_int_out = len(real_out), len(int_out)
        self.n_bool_out, self.n_str_out = len(bool_out), len(str_out)
        # filled by the simulation
        self.out_offset = 0
        self.int_out_offset = 0
        self.bool_out_offset = 0
        self.str_out_offset = 0
        self.in_names: list[str] = []
        self.int_in_names: list[str] = []
        self.bool_in_names: list[str] = []
        self.str_in_names: list[str] = []
        self.terminated = False
        self.failed = False

    def values(self, array: np.ndarray, kind):
        """What this unit's get/set functions take for the numpy buffer ``array`` of C type ``kind``
        (``c_double``, ``c_int``): a pointer to it, or for an in-process unit a ctypes array over it."""
        return values_view(array, kind) if self.in_process else array.ctypes.data_as(ctypes.POINTER(kind))

    def references(self, vrs: ctypes.Array):
        """What this unit's get/set functions take for the value references ``vrs``."""
        return list(vrs) if self.in_process else ctypes.cast(vrs, _c_uint_p)

    def strings(self, n: int):
        """What this unit's get/set functions take for ``n`` strings (C ``char*`` or bytes)."""
        return [None] * n if self.in_process else (ctypes.c_char_p * n)()

    def function(self, operation: str) -> str:
        """The FMI function name of ``operation`` for this unit (``GetReal`` -> ``fmi3GetFloat64``)."""
        if self.fmi3:
            operation = {"GetReal": "GetFloat64", "SetReal": "SetFloat64", "GetInteger": "GetInt32",
                         "SetInteger": "SetInt32"}.get(operation, operation)
        return self.function_prefix + operation


#: ``do_step`` results beyond the FMI statuses (FMI 3.0 output flags of fmi3DoStep)
_TERMINATE = 16
_EARLY_RETURN = 17
_DISCARD = 2


def _prefix(info: FmuInterface) -> str:
    """``fmi2`` or ``fmi3``: the prefix of the FMI functions of ``info``'s FMU."""
    return "fmi3" if info.fmi_version == "3.0" else "fmi2"


def _vrs(variables) -> ctypes.Array:
    return (ctypes.c_uint * len(variables))(*[v.value_reference for v in variables])


def _bind_fmi2(unit: _Unit, functions: dict) -> None:
    unit.get_real, unit.set_real = functions["fmi2GetReal"], functions["fmi2SetReal"]
    unit.get_int, unit.set_int = functions["fmi2GetInteger"], functions["fmi2SetInteger"]
    unit.get_bool, unit.set_bool = functions["fmi2GetBoolean"], functions["fmi2SetBoolean"]
    unit.get_str, unit.set_str = functions["fmi2GetString"], functions["fmi2SetString"]
    unit.do_step = functions["fmi2DoStep"]


def _with_count(function):
    """An FMI 3.0 array get/set called with the FMI 2.0 signature (nValues = the number of vrs)."""

    def call(handle, vrs, n, values):
        return function(handle, vrs, n, values, n)

    return call


def _bind_fmi3(unit: _Unit, functions: dict) -> None:
    unit.get_real, unit.set_real = _with_count(functions["fmi3GetFloat64"]), _with_count(
        functions["fmi3SetFloat64"])
    unit.get_int, unit.set_int = _with_count(functions["fmi3GetInt32"]), _with_count(
        functions["fmi3SetInt32"])
    unit.get_str, unit.set_str = _with_count(functions["fmi3GetString"]), _with_count(
        functions["fmi3SetString"])
    # fmi3Boolean is a C bool (one byte), fmi2Boolean an int: staged through a bool array
    unit.get_bool = _fmi3_boolean(functions["fmi3GetBoolean"], to_fmu=False)
    unit.set_bool = _fmi3_boolean(functions["fmi3SetBoolean"], to_fmu=True)
    unit.do_step = _fmi3_do_step(functions["fmi3DoStep"])


def _fmi3_boolean(function, to_fmu: bool):
    """fmi3Get/SetBoolean with the FMI 2.0 signature: ``values`` points to C ints."""

    def call(handle, vrs, n, values):
        ints = ctypes.cast(values, ctypes.POINTER(ctypes.c_int * n)).contents
        staged = (ctypes.c_bool * n)(*ints) if to_fmu else (ctypes.c_bool * n)()
        status = function(handle, vrs, n, staged, n)
        if not to_fmu:
            ints[:] = [int(b) for b in staged]
        return status

    return call


def _fmi3_do_step(function):
    """fmi3DoStep with the FMI 2.0 signature; its terminateSimulation / earlyReturn flags become
    :data:`_TERMINATE` / :data:`_EARLY_RETURN` (eventHandlingNeeded: no event mode is used)."""
    event, terminate, early = ctypes.c_bool(), ctypes.c_bool(), ctypes.c_bool()
    last = ctypes.c_double()
    flags = ctypes.byref(event), ctypes.byref(terminate), ctypes.byref(early), ctypes.byref(last)

    def step(handle, t, h, _new_step):
        terminate.value = early.value = False
        status = function(handle, t, h, True, *flags)
        if status <= _DISCARD and terminate.value:
            return _TERMINATE
        if status <= _WARNING and early.value:
            return _EARLY_RETURN
        return status

    return step


#: fmpy setter of each master type
_SETTERS = {"Real": "setReal", "Integer": "setInteger", "Enumeration": "setInteger",
            "Boolean": "setBoolean", "String": "setString"}


def _fmi_value(variable, value: object) -> object:
    """``value`` as the Python type fmpy sets for ``variable`` (an Enumeration name -> its value)."""
    if variable.type == "Real":
        return float(value)
    if variable.type == "Enumeration" and isinstance(value, str):
        return variable.item_value(value)
    if variable.type in ("Integer", "Enumeration"):
        return int(value)
    if variable.type == "Boolean":
        return bool(value)
    return str(value)


# --------------------------------------------------------------------------- simulation
class Simulation:
    """A system prepared for one run: checked, ordered, FMUs extracted; :meth:`run` steps it."""

    def __init__(self, system: System, step: float, parameters: dict[str, dict[str, object]] | None = None,
                 timetables: Iterable[TimeTable] = (), events: Iterable[Event] = (),
                 log_inputs: Iterable[str] = (), seed: int | None = None,
                 use: Iterable[Swap] = (), stops: Iterable[StopCondition] = (),
                 instance_pool: InstancePool | None = None, start_time: float | None = None,
                 engine: str | None = None) -> None:
        if not (step > 0 and math.isfinite(step)):
            raise SetupError(f"communication step {step!r} must be a positive number of seconds")
        swaps = {s.component: s for s in use}
        self._swaps = swaps
        self.system = apply_swaps(_with_start_time(system, start_time), swaps.values())
        self.swapped = bool(swaps)
        self.step = float(step)
        self.seed = seed
        #: where runs take their FMU instances from and leave them (None: instantiate and free)
        self.instance_pool = instance_pool
        #: how the FMUs run (:data:`master.instances.ENGINES`): the same log either way
        self.engine = default_engine() if engine is None else check_engine(engine)
        self.parameters = parameters or {}
        # any objects with these attributes (an application's own time tables and events) are accepted
        self.timetables = [TimeTable(t.component, _rename(swaps, t.component, t.variable), list(t.times),
                                     list(t.values), t.interpolation) for t in timetables]
        self.events = sorted((Event(float(e.time), e.component, _rename(swaps, e.component, e.variable),
                                    e.value) for e in events), key=lambda e: e.time)
        self.log_inputs = []
        for item in log_inputs:
            component, _, variable = item.partition(".")
            if not variable:
                raise SetupError(f"logged input '{item}' must be 'component.variable'")
            self.log_inputs.append((component, _rename(swaps, component, variable)))
        self.stops = [StopCondition(c.component, _rename(swaps, c.component, c.variable), c.above, c.below,
                                    c.reason) for c in stops]
        #: why the last run ended before its duration (a stop condition), else None
        self.stopped: str | None = None
        #: checked after every step: a reason text (e.g. "interrupted (SIGTERM)") ends the run there,
        #: logged with status ``interrupted`` ("<reason> at t = ... s", :attr:`RunResult.interrupted`)
        self.should_interrupt: Callable[[], str | None] | None = None
        #: why the last run was interrupted, else None
        self.interrupted: str | None = None
        #: how the last run's initialization mode ended (:mod:`master.initialization`), else None
        self.initialization: InitializationReport | None = None
        self.fmus = {name: read_interface(self.system.source_path(name)) for name in self.system.components}
        self.system = convert_parameter_units(self.system, self.fmus)
        self.report: CheckReport = check_system(self.system, self.fmus, self.parameters)
        self._check_run_inputs()
        check_input_policy(self.system, self.fmus, self._run_inputs())
        self.schedule: Schedule = schedule(self.fmus, self.system.connections)

    @property
    def parameters(self) -> dict[str, dict[str, object]]:
        """Parameters and start values per component, in the names of the FMUs flown."""
        return self._parameters

    @parameters.setter
    def parameters(self, values: dict[str, dict[str, object]]) -> None:
        # set later too (by an application, between runs): a swapped unit's variable map applies to
        # every assignment, and every value is checked against the modelDescriptions as at
        # construction
        renamed = {c: {self.rename(c, k): v for k, v in vals.items()} for c, vals in values.items()}
        if hasattr(self, "fmus"):
            problems: list[str] = []
            for component, assignments in renamed.items():
                for name, value in assignments.items():
                    check_value(self.fmus, component, name, value, problems, "run parameter")
            if problems:
                raise SystemCheckError(problems)
        self._parameters = renamed

    def rename(self, component: str, variable: str) -> str:
        """The name of ``component.variable`` in the FMU flown (a swap's ``--map`` applied)."""
        return _rename(self._swaps, component, variable)

    # ------------------------------------------------------------------ validation
    def _run_inputs(self) -> set[tuple[str, str]]:
        """(component, variable) of everything this run sets: time tables, events, start values."""
        driven = {(t.component, t.variable) for t in self.timetables}
        driven |= {(e.component, e.variable) for e in self.events}
        driven |= {(c, name) for c, values in self._parameters.items() for name in values}
        return driven

    def _check_run_inputs(self) -> None:
        problems = []

        def need(component: str, variable: str, causalities: tuple[str, ...], what: str):
            fmu = self.fmus.get(component)
            if fmu is None:
                problems.append(f"{what}: no component '{component}'{closest(component, list(self.fmus))}")
                return None
            v = fmu.variables.get(variable)
            if v is None:
                problems.append(f"{component}: no variable '{variable}' ({what})"
                                f"{closest(variable, fmu.names())}")
            elif v.causality not in causalities:
                problems.append(f"{component}: '{variable}' is {_a(v.causality)}; {what} needs "
                                f"{' or '.join(causalities)}")
            elif v.unsupported:
                problems.append(f"{component}: '{variable}' cannot be used ({what}): {v.unsupported}")
                return None
            return v

        for table in self.timetables:
            v = need(table.component, table.variable, ("input",), "time table")
            if v is not None and v.type != "Real":
                problems.append(f"{table.component}: time table on '{v.name}' needs a Real input")
        for event in self.events:
            v = need(event.component, event.variable, ("input", "parameter"), f"event at t={event.time:g}")
            if v is not None and v.causality == "parameter" and v.variability != "tunable":
                problems.append(f"{event.component}: event at t={event.time:g} sets '{v.name}', a "
                                f"{v.variability} parameter (only tunable parameters can change in a run)")
        for component, variable in self.log_inputs:
            v = need(component, variable, ("input",), "logged input")
            if v is not None and v.causality == "input" and v.type != "Real":
                problems.append(f"{component}: logged input '{variable}' is {v.type}; only Real inputs are "
                                "logged (a connected one's source output is in its unit's channel)")
        for stop in self.stops:
            v = need(stop.component, stop.variable, ("output",), f"stop condition '{stop.reason}'")
            if v is not None and v.causality == "output" and (
                    v.type not in ("Real", "Integer", "Enumeration", "Boolean") or v.unsupported):
                problems.append(f"{stop.component}: stop condition '{stop.reason}' on '{v.name}' needs a "
                                f"Real, Integer, Enumeration or Boolean output, not {v.fmi_type or v.type}")
        if problems:
            raise SetupError("run set-up failed:\n  " + "\n  ".join(problems))

    # ------------------------------------------------------------------ build buffers
    def _instantiate(self) -> dict[str, _Unit]:
        self.messages: dict[str, deque] = {}
        #: components whose instance came from the pool (fmi2Reset) / was instantiated in this run
        self.reused: list[str] = []
        self.fresh: list[str] = []
        units: dict[str, _Unit] = {}
        try:
            for name in self.system.components:
                slave = self._instance(name)
                units[name] = _Unit(name, self.fmus[name], slave, slave._functions)
        except BaseException:
            for unit in units.values():  # instantiated only: fmi2FreeInstance is allowed in any state
                with contextlib.suppress(Exception):
                    free_instance(unit.slave, unit.info, failed=False)
            raise
        return units

    def _instance(self, name: str):
        """A parked instance of component ``name`` after fmi2Reset, else a new one."""
        info, t0 = self.fmus[name], self.system.start_time
        LOG_SINKS[name] = self.messages
        pool = self.instance_pool
        slave = pool.take(name, info, self.engine) if pool is not None else None
        if slave is not None:
            try:
                slave.reset()
            except Exception as exc:  # the instance is leaked: its state is unknown
                raise RunError(name, t0, f"{_prefix(info)}Reset failed: {exc}",
                               self._fmu_message(name)) from exc
            self.reused.append(name)
            return slave
        try:
            slave = new_instance(name, info, engine=self.engine)
        except Exception as exc:
            function = "fmi3InstantiateCoSimulation" if info.fmi_version == "3.0" else "fmi2Instantiate"
            raise RunError(name, t0, f"{function} failed: {exc}", self._fmu_message(name)) from exc
        self.fresh.append(name)
        return slave

    def _fmu_message(self, unit: str) -> str:
        entries = self.messages.get(unit, ())
        bad = [text for status, text in entries if status > _WARNING] or [text for _, text in entries]
        return " | ".join(" ".join(text.split()) for text in bad[-3:])

    def _layout(self, units: dict[str, _Unit], duration_steps: int) -> None:
        """Allocate the shared buffers and every unit's index arrays.

        One buffer per exchanged kind: float64 Reals, int32 Integers and Enumerations, int32
        Booleans (fmi2Boolean), and a list of byte strings for Strings."""
        real_offset = int_offset = bool_offset = str_offset = 0
        for unit in units.values():
            unit.out_offset, real_offset = real_offset, real_offset + unit.n_out
            unit.int_out_offset, int_offset = int_offset, int_offset + unit.n_int_out
            unit.bool_out_offset, bool_offset = bool_offset, bool_offset + unit.n_bool_out
            unit.str_out_offset, str_offset = str_offset, str_offset + unit.n_str_out
        real_slot: dict[tuple[str, str], int] = {}
        int_slot: dict[tuple[str, str], int] = {}
        bool_slot: dict[tuple[str, str], int] = {}
        str_slot: dict[tuple[str, str], int] = {}
        for unit in units.values():
            for slots, names, first in ((real_slot, unit.real_out_names, unit.out_offset),
                                        (int_slot, unit.int_out_names, unit.int_out_offset),
                                        (bool_slot, unit.bool_out_names, unit.bool_out_offset),
                                        (str_slot, unit.str_out_names, unit.str_out_offset)):
                for i, n in enumerate(names):
                    slots[(unit.name, n)] = first + i
        n_real = real_offset
        # extra slots: time tables, event overrides, constant start values of logged inputs
        extra: list[float] = []
        #: what fills each extra slot, for messages (:meth:`_slot_name`)
        self._extra_names: dict[int, str] = {}

        def new_slot(value: float, name: str) -> int:
            extra.append(value)
            slot = n_real + len(extra) - 1
            self._extra_names[slot] = name
            return slot

        sources: dict[str, dict[str, tuple[int, float, float]]] = {u: {} for u in units}
        int_sources: dict[str, dict[str, int]] = {u: {} for u in units}
        bool_sources: dict[str, dict[str, int]] = {u: {} for u in units}
        str_sources: dict[str, dict[str, int]] = {u: {} for u in units}
        for c in self.system.connections:
            variable = self.fmus[c.end_element].variables[c.end_connector]
            source = (c.start_element, c.start_connector)
            if variable.type == "Real":
                conv = self.report.conversions.get(c)
                scale, offset = (conv.scale, conv.offset) if conv else (1.0, 0.0)
                sources[c.end_element][c.end_connector] = (real_slot[source], scale, offset)
            elif variable.type == "Boolean":
                bool_sources[c.end_element][c.end_connector] = bool_slot[source]
            elif variable.type == "String":
                str_sources[c.end_element][c.end_connector] = str_slot[source]
            else:
                int_sources[c.end_element][c.end_connector] = int_slot[source]
        self._tables: list[tuple[int, TimeTable]] = []
        for table in self.timetables:
            slot = new_slot(table.value_at(self.system.start_time),
                            f"{table.component}.{table.variable} (time table)")
            sources[table.component][table.variable] = (slot, 1.0, 0.0)
            self._tables.append((slot, table))
        for component, variable in self.log_inputs:
            v = self.fmus[component].variables[variable]
            if v.type == "Real" and variable not in sources[component]:
                start = self._start_value(component, variable)
                slot = new_slot(float(start), f"{component}.{variable} (start value)")
                sources[component][variable] = (slot, 1.0, 0.0)
        self._event_plan: list[tuple[Event, _Unit, int | None, int | None]] = []
        for event in self.events:
            unit = units[event.component]
            v = self.fmus[event.component].variables[event.variable]
            if v.type == "Real" and event.variable in sources[event.component]:
                slot = new_slot(float(event.value),
                                f"{event.component}.{event.variable} (event at {event.time:g} s)")
                self._event_plan.append((event, unit, slot, None))
            elif any(event.variable in kind[event.component]
                     for kind in (int_sources, bool_sources, str_sources)):
                raise SetupError(f"{event.component}: event on connected {v.type} input "
                                 f"'{event.variable}' is not supported")
            else:
                self._event_plan.append((event, unit, None, v.value_reference))
        n_values = n_real + len(extra)
        #: every float64 buffer of a step in one array, so that one gather fills the log rows
        #: (:meth:`_log_gather`): the exchanged Reals, the Integer and Boolean outputs (copied in
        #: as float64 at each step) and the units' staged Real inputs
        self._pool = np.zeros(n_values + int_offset + bool_offset + sum(len(sources[u]) for u in units))
        self.values = self._pool[:n_values]
        self.values[n_real:] = extra
        self._pool_ints = self._pool[n_values:n_values + int_offset]
        self._pool_bools = self._pool[n_values + int_offset:n_values + int_offset + bool_offset]
        self._pool_used = n_values + int_offset + bool_offset
        self.ints = np.zeros(max(int_offset, 1), dtype=np.int32)
        self.bools = np.zeros(max(bool_offset, 1), dtype=np.int32)
        self.strings: list[bytes] = [b""] * str_offset
        for unit in units.values():
            self._unit_buffers(unit, sources[unit.name], int_sources[unit.name])
            self._discrete_buffers(unit, bool_sources[unit.name], str_sources[unit.name])
            self._log_layout(unit, sources[unit.name], duration_steps)
        self._log_gather(list(units.values()))

    def _start_value(self, component: str, variable: str) -> float:
        assigned = self.parameters.get(component, {})
        if variable in assigned:
            return float(assigned[variable])
        bound = self.system.components[component].parameter_values()
        if variable in bound:
            return float(bound[variable].value)
        start = self.fmus[component].variables[variable].start
        return float(start) if start is not None else 0.0

    def _unit_buffers(self, unit: _Unit, sources: dict, int_sources: dict) -> None:
        """Real and Integer inputs and outputs of ``unit``: index arrays and C pointers."""
        variables = unit.info.variables
        names = list(sources)
        unit.in_names = names
        unit.in_vr = (ctypes.c_uint * len(names))(*[variables[n].value_reference for n in names])
        unit.n_in = len(names)
        unit.in_idx = np.array([sources[n][0] for n in names], dtype=np.intp)
        unit.in_pool_offset, self._pool_used = self._pool_used, self._pool_used + len(names)
        unit.in_vals = self._pool[unit.in_pool_offset:self._pool_used]
        unit.p_in = unit.values(unit.in_vals, ctypes.c_double)
        scale = np.array([sources[n][1] for n in names])
        offset = np.array([sources[n][2] for n in names])
        unit.in_scale = None if np.all(scale == 1.0) else scale
        unit.in_offset = None if np.all(offset == 0.0) else offset
        int_names = list(int_sources)
        unit.int_in_names = int_names
        unit.n_int_in = len(int_names)
        unit.int_in_vr = (ctypes.c_uint * len(int_names))(*[variables[n].value_reference for n in int_names])
        unit.int_in_idx = np.array([int_sources[n] for n in int_names], dtype=np.intp)
        unit.int_in_vals = np.zeros(len(int_names), dtype=np.int32)
        unit.p_int_in = unit.values(unit.int_in_vals, ctypes.c_int)
        unit.out_view = self.values[unit.out_offset:unit.out_offset + unit.n_out]
        unit.p_out = unit.values(unit.out_view, ctypes.c_double)
        unit.int_out_view = self.ints[unit.int_out_offset:unit.int_out_offset + unit.n_int_out]
        unit.p_int_out = unit.values(unit.int_out_view, ctypes.c_int)
        unit.p_out_vr = unit.references(unit.out_vr)
        unit.p_int_out_vr = unit.references(unit.int_out_vr)
        unit.p_in_vr = unit.references(unit.in_vr)
        unit.p_int_in_vr = unit.references(unit.int_in_vr)

    def _discrete_buffers(self, unit: _Unit, bool_sources: dict[str, int],
                          str_sources: dict[str, int]) -> None:
        """Boolean and String inputs and outputs of ``unit`` (empty for most units)."""
        variables = unit.info.variables
        unit.bool_in_names = list(bool_sources)
        unit.n_bool_in = len(bool_sources)
        unit.bool_in_vr = _vrs([variables[n] for n in bool_sources])
        unit.p_bool_in_vr = unit.references(unit.bool_in_vr)
        unit.bool_in_idx = np.array(list(bool_sources.values()), dtype=np.intp)
        unit.bool_in_vals = np.zeros(unit.n_bool_in, dtype=np.int32)
        unit.p_bool_in = unit.values(unit.bool_in_vals, ctypes.c_int)
        unit.bool_out_view = self.bools[unit.bool_out_offset:unit.bool_out_offset + unit.n_bool_out]
        unit.p_bool_out = unit.values(unit.bool_out_view, ctypes.c_int)
        unit.p_bool_out_vr = unit.references(unit.bool_out_vr)
        unit.str_in_names = list(str_sources)
        unit.n_str_in = len(str_sources)
        unit.str_in_vr = _vrs([variables[n] for n in str_sources])
        unit.p_str_in_vr = unit.references(unit.str_in_vr)
        unit.str_in_idx = list(str_sources.values())
        unit.str_in_vals = unit.strings(unit.n_str_in)
        unit.str_out_vals = unit.strings(unit.n_str_out)
        unit.p_str_out_vr = unit.references(unit.str_out_vr)
        unit.str_logged = None
        unit.discrete_in = bool(unit.n_bool_in or unit.n_str_in)
        unit.discrete_out = bool(unit.n_bool_out or unit.n_str_out)

    def _log_layout(self, unit: _Unit, sources: dict, steps: int) -> None:
        """The unit's log row: Real, Integer/Enumeration and Boolean outputs, then logged inputs."""
        variables = unit.info.variables
        names = list(sources)
        logged = [v for (c, v) in self.log_inputs if c == unit.name]
        unit.log_in_pos = np.array([names.index(v) for v in logged if v in names], dtype=np.intp)
        logged = [v for v in logged if v in names]
        unit.log_columns = unit.real_out_names + unit.int_out_names + unit.bool_out_names + logged
        unit.log_units = ([variables[n].unit or "" for n in unit.real_out_names]
                          + [""] * (unit.n_int_out + unit.n_bool_out)
                          + [variables[v].unit or "" for v in logged])
        unit.log_descriptions = [variables[n].description for n in unit.log_columns]
        unit.log_types = (["Real"] * unit.n_out + [variables[n].type for n in unit.int_out_names]
                          + ["Boolean"] * unit.n_bool_out + ["Real"] * len(logged))
        #: a unit that logs only its Real outputs logs the view of them in the shared buffer; the
        #: other rows are views that :meth:`_log_gather` lays out
        unit.log_copy = len(unit.log_columns) != unit.n_out
        unit.log_row = None if unit.log_copy else unit.out_view
        unit.record = np.zeros((steps + 1, len(unit.log_columns))) if self._record else None

    def _log_gather(self, units: list[_Unit]) -> None:
        """The copied log rows (:meth:`_log_layout`) as consecutive views of one array,
        ``_log_rows``, and the positions in ``_pool`` that fill it in one gather: per row its Real
        outputs, Integer outputs, Boolean outputs and logged inputs."""
        copied = [u for u in units if u.log_copy]
        self._log_rows = np.zeros(sum(len(u.log_columns) for u in copied))
        positions: list[np.ndarray] = []
        start = 0
        ints_at = len(self.values)
        bools_at = ints_at + len(self._pool_ints)
        for u in copied:
            positions += [np.arange(u.n_out) + u.out_offset,
                          np.arange(u.n_int_out) + ints_at + u.int_out_offset,
                          np.arange(u.n_bool_out) + bools_at + u.bool_out_offset,
                          u.log_in_pos + u.in_pool_offset]
            u.log_row = self._log_rows[start:start + len(u.log_columns)]
            start += len(u.log_columns)
        self._log_positions = np.concatenate(positions).astype(np.intp) if positions else np.zeros(0, np.intp)
        #: whether the gather reads Integer or Boolean outputs (copied into the pool first)
        self._log_ints = any(u.n_int_out for u in copied)
        self._log_bools = any(u.n_bool_out for u in copied)

    # ------------------------------------------------------------------ set-up values
    def _assignments(self, name: str) -> dict[str, object]:
        bound = self.system.components[name].parameter_values()
        values: dict[str, object] = {k: v.value for k, v in bound.items()}
        values.update(self.parameters.get(name, {}))
        seed_var = self.fmus[name].variables.get("seed")
        if self.seed is not None and seed_var is not None and seed_var.type == "Integer" \
                and seed_var.causality == "parameter":
            values["seed"] = int(self.seed)
        return values

    def _set_value(self, unit: _Unit, variable: str, value: object, when: float) -> None:
        """Set one parameter, start value or input of ``unit`` by its type (an Enumeration by item
        value or item name)."""
        v = unit.info.variables[variable]
        vr = [v.value_reference]
        setter, converted = _SETTERS[v.type], _fmi_value(v, value)
        if unit.fmi3:
            setter = {"setReal": "setFloat64", "setInteger": "setInt32"}.get(setter, setter)
        try:
            getattr(unit.slave, setter)(vr, [converted])
        except Exception as exc:
            unit.failed = True
            raise RunError(unit.name, when, f"setting {v.causality} '{variable}' = {value!r} failed: {exc}",
                           self._fmu_message(unit.name)) from exc

    # ------------------------------------------------------------------ the run
    def run(self, duration: float | None = None, log_path: Path | None = None,
            metadata: dict[str, str] | None = None, record: bool = True,
            progress: Callable[[float, float], None] | None = None,
            logger_factory: Callable | None = None,
            step_hook: Callable[[float], str | None] | None = None) -> RunResult:
        """Step the system for ``duration`` seconds (None: to the system's ``DefaultExperiment``
        stop time); log to ``log_path`` (MCAP) when given.

        ``step_hook(t)`` is called at every communication point after logging, before stepping
        (wall-clock pacing, live inputs, :meth:`apply_event_now`); a returned text ends the run
        there as a stop with that reason.

        Raises :class:`RunError` on an FMU failure, after closing the log with the error recorded.
        The returned :class:`RunResult` holds the trajectories when ``record``.
        """
        duration = self._default_duration() if duration is None else duration
        if not (duration >= 0 and math.isfinite(duration)):
            raise SetupError(f"duration {duration!r} must be a finite number of seconds >= 0")
        steps = int(round(duration / self.step))
        if abs(steps * self.step - duration) > 1e-9 * max(1.0, duration):
            raise SetupError(f"duration {duration} s is not a whole number of steps of {self.step} s")
        self._record = record
        self.stopped = None
        self.terminated = None
        self.interrupted = None
        self.initialization = None
        logger = None
        units: dict[str, _Unit] = {}
        error: str | None = None
        done = 0
        loop_time = 0.0
        wall = _time.perf_counter()
        try:
            units = self._instantiate()
            self._layout(units, steps)
            self._string_changes = {n: {"time": [], **{s: [] for s in u.str_out_names}}
                                    for n, u in units.items() if u.n_str_out}
            if log_path is not None:
                logger = self._open_logger(log_path, metadata, logger_factory, duration)
                self._channels = {name: logger.add_channel(
                    name, u.log_columns, u.log_units, u.log_types, u.log_descriptions)
                                  for name, u in units.items()}
                self._string_channels = {name: logger.add_string_channel(name, u.str_out_names)
                                         for name, u in units.items() if u.n_str_out}
            self._initialize(units)
            if logger is not None:
                logger.add_metadata(INITIALIZATION_METADATA_NAME, self.initialization.metadata())
            loop_start = _time.perf_counter()
            done = self._loop(units, steps, logger, progress, step_hook)
            loop_time = _time.perf_counter() - loop_start
        except BaseException as exc:
            error = str(exc) or type(exc).__name__
            raise
        finally:
            self._shutdown(units, error)
            if logger is not None:
                logger.close(error, stopped=self.stopped, terminated=self.terminated,
                             interrupted=self.interrupted)
            self._last_steps = done
        times = self.system.start_time + self.step * np.arange(done + 1)
        result = RunResult(times, {n: u.log_columns for n, u in units.items()},
                           {n: u.record[:done + 1] for n, u in units.items()} if record else {},
                           None, _time.perf_counter() - wall, done, loop_time, self.stopped,
                           self.terminated, self._string_changes, self.interrupted, self.initialization)
        return result

    def _default_duration(self) -> float:
        """The system's ``DefaultExperiment`` stopTime - startTime [s] (a run without a duration)."""
        if self.system.stop_time is None:
            raise SetupError(f"system '{self.system.name}': no duration given and its "
                             "ssd:DefaultExperiment has no stopTime")
        if self.system.stop_time < self.system.start_time:
            raise SetupError(f"system '{self.system.name}': start time {self.system.start_time:g} s is "
                             f"after its ssd:DefaultExperiment stopTime {self.system.stop_time:g} s")
        return self.system.stop_time - self.system.start_time

    def _open_logger(self, log_path, metadata, logger_factory, duration):
        if logger_factory is None:
            logger_factory = RunLogger
        import fmpy

        meta = {
            "system": self.system.name,
            "step": repr(self.step),
            "duration": repr(duration),
            "seed": "" if self.seed is None else str(self.seed),
            "parameters": json.dumps(self.parameters, sort_keys=True, default=str),
            "components": json.dumps({n: {"fmu": str(f.path), "guid": f.guid}
                                      for n, f in self.fmus.items()}, sort_keys=True),
            "timetables": json.dumps([t.__dict__ for t in self.timetables], default=str),
            "events": json.dumps([e.__dict__ for e in self.events], default=str),
            "versions": json.dumps({"python": platform.python_version(), "numpy": np.__version__,
                                    "fmpy": fmpy.__version__}),
            "schedule": " ".join(self.schedule.order),
        }
        # outputs the master cannot read are named in the log, not left out silently
        not_logged = {n: {v.name: v.unsupported for v in f.unsupported_outputs()}
                      for n, f in self.fmus.items() if f.unsupported_outputs()}
        if not_logged:
            meta["not_logged"] = json.dumps(not_logged, sort_keys=True)
        meta.update({k: str(v) for k, v in (metadata or {}).items()})
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
        return logger_factory(Path(log_path), meta)

    def _initialize(self, units: dict[str, _Unit]) -> None:
        t0 = self.system.start_time
        for name, unit in units.items():
            if not unit.fmi3:  # FMI 3.0 takes the start time in fmi3EnterInitializationMode
                try:
                    unit.slave.setupExperiment(startTime=t0)
                except Exception as exc:
                    unit.failed = True
                    raise RunError(name, t0, f"fmi2SetupExperiment failed: {exc}",
                                   self._fmu_message(name)) from exc
            for variable, value in self._assignments(name).items():
                self._set_value(unit, variable, value, t0)
        self._for_each(units, "enterInitializationMode", t0)
        # Initialization mode: propagate the start outputs along every connection until they settle
        # (a value passes through state units' initial outputs and feedthrough units several times,
        # a state unit's output -> a feedthrough unit -> a state unit's input -> its next output),
        # so each unit leaves initialization from the inputs it sees at t0 and starts without a
        # transient.
        self.initialization = sweep_until_settled(self.values, lambda: self._propagate(units, t0),
                                                  lambda slot: self._slot_name(units, slot))
        self._for_each(units, "exitInitializationMode", t0)

    def _slot_name(self, units: dict[str, _Unit], slot: int) -> str:
        """What slot ``slot`` of :attr:`values` holds: ``unit.output``, or the time table, start
        value or event of ``unit.input`` that fills it."""
        for unit in units.values():
            if unit.out_offset <= slot < unit.out_offset + unit.n_out:
                return f"{unit.name}.{unit.real_out_names[slot - unit.out_offset]}"
        return self._extra_names[slot]

    def _for_each(self, units: dict[str, _Unit], phase: str, t0: float) -> None:
        for name, unit in units.items():
            try:
                if unit.fmi3 and phase == "enterInitializationMode":
                    unit.slave.enterInitializationMode(startTime=t0)
                else:
                    getattr(unit.slave, phase)()
            except Exception as exc:
                unit.failed = True
                raise RunError(name, t0, f"{unit.function_prefix}{phase[0].upper()}{phase[1:]} failed: "
                               f"{exc}", self._fmu_message(name)) from exc

    def _fail(self, unit: _Unit, operation: str, status: int, t: float) -> None:
        """Raise the RunError of FMI call ``operation`` (``GetReal``, ...) that returned ``status``."""
        unit.failed = True
        label = _STATUS[status] if 0 <= status < len(_STATUS) else str(status)
        raise RunError(unit.name, t, f"{unit.function(operation)} returned {label}",
                       self._fmu_message(unit.name))

    @staticmethod
    def _get_plan(units: list[_Unit]) -> list[tuple]:
        """Per unit, what getting its outputs takes, bound once: ``(unit, getReal, handle, vrs,
        count, buffer, getInteger or None, its vrs, count and buffer, discrete)``; ``discrete`` is
        True for a unit with Boolean or String outputs (:meth:`_get_discrete`)."""
        return [(u, u.get_real, u.handle, u.p_out_vr, u.n_out, u.p_out,
                 u.get_int if u.n_int_out else None, u.p_int_out_vr, u.n_int_out, u.p_int_out,
                 u.discrete_out) for u in units]

    @staticmethod
    def _set_plan(units: list[_Unit]) -> list[tuple]:
        """Per unit, what gathering and setting its inputs takes, bound once: ``(unit, source
        indexes, staging buffer, scale, offset, setReal, handle, vrs, count, buffer, rest)``;
        ``rest`` is True for a unit with Integer, Boolean or String inputs (:meth:`_set_rest`)."""
        return [(u, u.in_idx, u.in_vals, u.in_scale, u.in_offset, u.set_real, u.handle, u.p_in_vr,
                 u.n_in, u.p_in, bool(u.n_int_in or u.discrete_in)) for u in units]

    def _get_all(self, plan: list[tuple], t: float) -> None:
        """Get the outputs of every unit of ``plan`` (of :meth:`_get_plan`) into the shared buffers."""
        for u, get_real, handle, vrs, n, buffer, get_int, int_vrs, n_int, ints, discrete in plan:
            if n:
                status = get_real(handle, vrs, n, buffer)
                if status > _WARNING:
                    self._fail(u, "GetReal", status, t)
            if get_int is not None:
                status = get_int(handle, int_vrs, n_int, ints)
                if status > _WARNING:
                    self._fail(u, "GetInteger", status, t)
            if discrete:
                self._get_discrete(u, t)

    def _set_all(self, plan: list[tuple], t: float) -> None:
        """Gather and set the inputs of every unit of ``plan`` (of :meth:`_set_plan`)."""
        take = self.values.take  # the method: numpy.take's Python wrapper costs more than the gather
        for u, idx, staged, scale, offset, set_real, handle, vrs, n, buffer, rest in plan:
            if n:
                take(idx, out=staged, mode="clip")  # indexes valid by construction: no check
                if scale is not None:
                    staged *= scale
                if offset is not None:
                    staged += offset
                status = set_real(handle, vrs, n, buffer)
                if status > _WARNING:
                    self._fail(u, "SetReal", status, t)
            if rest:
                self._set_rest(u, t)

    def _set_rest(self, u: _Unit, t: float) -> None:
        """Gather and set the Integer, Boolean and String inputs of ``u``."""
        if u.n_int_in:
            self.ints.take(u.int_in_idx, out=u.int_in_vals)
            status = u.set_int(u.handle, u.p_int_in_vr, u.n_int_in, u.p_int_in)
            if status > _WARNING:
                self._fail(u, "SetInteger", status, t)
        if u.discrete_in:
            self._set_discrete(u, t)

    def _set_discrete(self, u: _Unit, t: float) -> None:
        """Set the connected Boolean and String inputs of ``u`` from their sources."""
        if u.n_bool_in:
            self.bools.take(u.bool_in_idx, out=u.bool_in_vals)
            status = u.set_bool(u.handle, u.p_bool_in_vr, u.n_bool_in, u.p_bool_in)
            if status > _WARNING:
                self._fail(u, "SetBoolean", status, t)
        if u.n_str_in:
            strings, staged = self.strings, u.str_in_vals
            for i, slot in enumerate(u.str_in_idx):
                staged[i] = strings[slot]
            status = u.set_str(u.handle, u.p_str_in_vr, u.n_str_in, staged)
            if status > _WARNING:
                self._fail(u, "SetString", status, t)

    def _get_discrete(self, u: _Unit, t: float) -> None:
        """Get the Boolean and String outputs of ``u`` (Strings copied at once: the FMU owns them)."""
        if u.n_bool_out:
            status = u.get_bool(u.handle, u.p_bool_out_vr, u.n_bool_out, u.p_bool_out)
            if status > _WARNING:
                self._fail(u, "GetBoolean", status, t)
            np.not_equal(u.bool_out_view, 0, out=u.bool_out_view, casting="unsafe")  # any true -> 1
        if u.n_str_out:
            status = u.get_str(u.handle, u.p_str_out_vr, u.n_str_out, u.str_out_vals)
            if status > _WARNING:
                self._fail(u, "GetString", status, t)
            first = u.str_out_offset
            self.strings[first:first + u.n_str_out] = [text or b"" for text in u.str_out_vals]

    def _propagate(self, units: dict[str, _Unit], t: float) -> None:
        """One Gauss-Seidel sweep of every connection at time ``t`` (no stepping)."""
        state = [units[n] for n in self.schedule.state_units]
        for slot, table in self._tables:
            self.values[slot] = table.value_at(t)
        self._get_all(self._get_plan(state), t)
        for u in (units[n] for n in self.schedule.feedthrough_units):
            self._set_all(self._set_plan([u]), t)
            self._get_all(self._get_plan([u]), t)
        self._set_all(self._set_plan(state), t)

    def _loop(self, units: dict[str, _Unit], steps: int, logger, progress, step_hook=None) -> int:
        """The per-step loop: every call's arguments bound once (:meth:`_get_plan`,
        :meth:`_set_plan`), allocation-free apart from ctypes call frames."""
        state = [units[n] for n in self.schedule.state_units]
        every = list(units.values())
        state_get, state_set = self._get_plan(state), self._set_plan(state)
        feed = [(self._set_plan([units[n]]), self._get_plan([units[n]]))
                for n in self.schedule.feedthrough_units]
        get_all, set_all = self._get_all, self._set_all
        values = self.values
        t0, h = self.system.start_time, self.step
        tables = self._tables
        events = list(self._event_plan)
        next_event = events[0][0].time if events else math.inf
        channels = getattr(self, "_channels", {}) if logger is not None else {}
        write, bound = self._log_writer(logger, channels, every)
        record = self._record
        report_every = max(1, steps // 100)
        stops = self._stop_plan(units)
        with_strings = [u for u in every if u.n_str_out]
        #: per unit: its log row, its record, its log channel
        rows = [(u.log_row, u.record, channels.get(u.name)) for u in every]
        fill_rows = bool(record or write is not None or stops)
        per_row = bool(record or (write is not None and bound is None))
        gather, log_positions, log_rows = self._pool.take, self._log_positions, self._log_rows
        gather_rows = bool(log_positions.size)
        log_ints, log_bools, copy_ints = self._log_ints, self._log_bools, np.copyto
        pool_ints, pool_bools = self._pool_ints, self._pool_bools
        exchanged_ints, exchanged_bools = self.ints[:len(pool_ints)], self.bools[:len(pool_bools)]
        steps_of = [(u, u.do_step, u.handle) for u in every]

        k = 0
        t = t0
        for k in range(steps + 1):
            t = t0 + k * h
            while next_event <= t + 1e-9 * h:
                self._apply_event(events.pop(0), t)
                next_event = events[0][0].time if events else math.inf
            for slot, table in tables:
                values[slot] = table.value_at(t)
            get_all(state_get, t)
            for set_one, get_one in feed:
                set_all(set_one, t)
                get_all(get_one, t)
            set_all(state_set, t)
            if fill_rows:
                if log_ints:
                    copy_ints(pool_ints, exchanged_ints)
                if log_bools:
                    copy_ints(pool_bools, exchanged_bools)
                if gather_rows:
                    gather(log_positions, out=log_rows, mode="clip")  # positions valid by construction
                if per_row:
                    for row, recorded, channel in rows:
                        if record:
                            recorded[k] = row
                        if write is not None and bound is None:
                            write(channel, t, row)
                if bound is not None:
                    write(bound, t)
            for u in with_strings:
                self._log_strings(u, t, logger)
            if progress is not None and k % report_every == 0:
                progress(t, t0 + steps * h)
            if stops and self._stop_reached(stops, t):
                if progress is not None:
                    progress(t, t)  # the run ends here: the callback's last call has t == t_end
                return k
            reason = step_hook(t) if step_hook is not None else None
            if reason:
                self.stopped = f"{reason} at t = {t:.3f} s"
                return k
            reason = self.should_interrupt() if self.should_interrupt is not None else None
            if reason:
                self.interrupted = f"{reason} at t = {t:.3f} s"
                return k
            if k == steps:
                break
            for u, do_step, handle in steps_of:
                status = do_step(handle, t, h, 1)
                if status > _WARNING and self._step_ends_run(u, status, t, h):
                    if progress is not None:
                        progress(t, t)
                    return k
        return steps

    @staticmethod
    def _log_writer(logger, channels: dict[str, int], units: list[_Unit]) -> tuple[Callable | None, object]:
        """(write, bound rows) of the loop's logging: a :class:`RunLogger` writes every unit's row
        in one ``write_bound(bound, t)`` call per step; any other logger, or a subclass that
        overrides ``write``, gets ``write(channel, t, row)`` per unit (bound rows None)."""
        if logger is None:
            return None, None
        if isinstance(logger, RunLogger) and type(logger).write is RunLogger.write:
            return logger.write_bound, logger.bind_rows([(channels[u.name], u.log_row) for u in units])
        return logger.write, None

    def _step_ends_run(self, u: _Unit, status: int, t: float, h: float) -> bool:
        """After a doStep worse than warning: True (and :attr:`terminated` says why) when the
        unit asked to terminate the simulation; raises :class:`RunError` otherwise."""
        function = u.function("DoStep")
        if status == _TERMINATE or (status == _DISCARD and not u.fmi3 and self._asks_to_terminate(u)):
            self.terminated = f"terminated by {u.name} at t = {t:.6g} s"
            return True
        if status == _EARLY_RETURN:
            u.failed = True
            raise RunError(u.name, t, f"{function} returned early (early return is not supported: the "
                           "unit was instantiated with earlyReturnAllowed = false)",
                           self._fmu_message(u.name))
        if status == _DISCARD:
            u.failed = True
            asked = ("fmi3DoStep's terminateSimulation is false" if u.fmi3
                     else "fmi2GetBooleanStatus(fmi2Terminated) is false")
            raise RunError(u.name, t, f"{function} returned discard: the FMU discarded the step from "
                           f"t = {t:.6g} s to {t + h:.6g} s and did not ask to terminate ({asked}); a "
                           "fixed-step master cannot repeat the step", self._fmu_message(u.name))
        self._fail(u, "DoStep", status, t)
        return False

    @staticmethod
    def _asks_to_terminate(u: _Unit) -> bool:
        """fmi2GetBooleanStatus(fmi2Terminated) of ``u`` (False when the FMU cannot tell)."""
        value = ctypes.c_int(0)
        fmi2_terminated = 3  # fmi2StatusKind
        status = u.slave._functions["fmi2GetBooleanStatus"](u.handle, fmi2_terminated, ctypes.pointer(value))
        return status <= _WARNING and bool(value.value)

    def _log_strings(self, u: _Unit, t: float, logger) -> None:
        """Record ``u``'s String outputs at ``t`` when they differ from the last recorded ones."""
        first = u.str_out_offset
        current = tuple(self.strings[first:first + u.n_str_out])
        if current == u.str_logged:
            return
        u.str_logged = current
        texts = [text.decode("utf-8", "replace") for text in current]
        changes = self._string_changes[u.name]
        changes["time"].append(t)
        for name, text in zip(u.str_out_names, texts, strict=True):
            changes[name].append(text)
        if logger is not None:
            logger.write_strings(self._string_channels[u.name], t, texts)

    def _stop_plan(self, units: dict[str, _Unit]) -> list[tuple[StopCondition, _Unit, int]]:
        """Per stop condition its unit and the column of its output in the unit's log row."""
        plan = []
        for stop in self.stops:
            unit = units[stop.component]
            names = unit.real_out_names + unit.int_out_names + unit.bool_out_names  # log_row's order
            plan.append((stop, unit, names.index(stop.variable)))
        return plan

    def _stop_reached(self, plan: list[tuple[StopCondition, _Unit, int]], t: float) -> bool:
        """True (and :attr:`stopped` says why) when a stop condition holds at time ``t``."""
        for stop, unit, column in plan:
            value = float(unit.log_row[column])
            if stop.holds(value):
                self.stopped = f"{stop.reason}: {stop.describe(value)} at t = {t:.3f} s"
                return True
        return False

    def apply_event_now(self, index: int, t: float) -> None:
        """Apply the run's event ``index`` (of :attr:`events`, in time order) at ``t``, from a
        ``step_hook``: ahead of its time (an event at ``math.inf`` fires only this way)."""
        self._apply_event(self._event_plan[index], t)

    def _apply_event(self, plan, t: float) -> None:
        event, unit, slot, _vr = plan
        if slot is not None:  # replace the input's source by a constant slot
            position = unit.in_names.index(event.variable)
            self.values[slot] = float(event.value)
            unit.in_idx[position] = slot
        else:
            self._set_value(unit, event.variable, event.value, t)

    def _shutdown(self, units: dict[str, _Unit], error: str | None) -> None:
        """Terminate every instance, then park it in the instance pool or free it."""
        problems = []
        pool = self.instance_pool
        for name, unit in units.items():
            try:
                if not unit.failed:
                    unit.slave.terminate()
            except Exception as exc:  # noqa: BLE001 - report, keep freeing the others
                unit.failed = True
                problems.append(f"{name}: {unit.function_prefix}Terminate failed: {exc}")
            if not unit.failed and pool is not None and pool.park(name, unit.info, unit.slave, self.engine):
                continue
            try:
                free_instance(unit.slave, unit.info, unit.failed)
            except Exception as exc:  # noqa: BLE001
                problems.append(f"{name}: {unit.function_prefix}FreeInstance failed: {exc}")
        if problems and error is None:
            raise RunError(problems[0].split(":")[0], math.nan, "; ".join(problems))


def _with_start_time(system: System, start_time: float | None) -> System:
    """``system`` starting at ``start_time`` [s] (None: its own ``DefaultExperiment`` startTime)."""
    if start_time is None:
        return system
    if not math.isfinite(start_time):
        raise SetupError(f"start time {start_time!r} must be a finite number of seconds")
    return replace(system, start_time=float(start_time))


def run_system(system: System | Path | str, duration: float | None, step: float,
               parameters: dict[str, dict[str, object]] | None = None,
               timetables: Iterable[TimeTable] = (), events: Iterable[Event] = (),
               log_path: Path | None = None, metadata: dict[str, str] | None = None,
               log_inputs: Iterable[str] = (), seed: int | None = None,
               use: Iterable[Swap] | dict[str, Path] = (), record: bool = True,
               progress: Callable[[float, float], None] | None = None,
               logger_factory: Callable | None = None, stops: Iterable[StopCondition] = (),
               start_time: float | None = None) -> RunResult:
    """Check, order and run a system with a fixed communication ``step`` for ``duration`` seconds.

    * ``system``: a :class:`System` or the path of a ``.ssd``/``.ssp``.
    * ``duration`` / ``start_time`` [s]: None takes the system's ``ssd:DefaultExperiment``
      (``stopTime - startTime`` / ``startTime``; a missing startTime is 0).
    * ``parameters``: ``{component: {variable: value}}`` applied before initialization
      (after the system's parameter bindings; Real/Integer/Boolean/String by the FMU's type).
    * ``timetables`` / ``events``: see :class:`TimeTable` and :class:`Event`.
    * ``log_path``: MCAP log (one channel per unit: Real outputs, Integer, Enumeration and
      Boolean outputs as floats, the inputs named in ``log_inputs`` as ``"component.variable"``;
      String outputs on a ``<unit>/strings`` channel where they change); ``metadata`` is added to
      the log's metadata record.
    * ``seed``: set into every component's Integer parameter ``seed`` (overrides bindings).
    * ``use``: :class:`Swap` s (or ``{component: fmu_path}``) replacing components' FMUs.
    * ``stops``: :class:`StopCondition` s; the run ends (logged, ``RunResult.stopped`` says why)
      at the first communication point where one holds.

    Returns a :class:`RunResult` (``terminated`` set when a unit asked to end the simulation);
    raises :class:`RunError` when an FMU fails (log closed first),
    :class:`master.checks.SystemCheckError`, :class:`master.ordering.AlgebraicLoopError` or
    :class:`SetupError` before the run when the request does not fit.
    """
    if not isinstance(system, System):
        system = read_ssd(system)
    if isinstance(use, dict):
        use = [Swap(c, Path(p)) for c, p in use.items()]
    simulation = Simulation(system, step, parameters, timetables, events, log_inputs, seed, use, stops,
                            start_time=start_time)
    return simulation.run(duration, log_path, metadata, record, progress, logger_factory)


def progress_printer(stream=None) -> Callable[[float, float], None]:
    """A progress callback printing ``t / t_end`` and the speed on stderr.

    On a terminal one line is rewritten in place; elsewhere (a log file, CI) a full line is printed
    at every tenth of the run and at its end. The clock starts at the first call (the start of
    stepping), so the set-up does not count."""
    origin: list[tuple[float, float]] = []          # (wall clock, simulated time) of the first call
    next_tenth = [0]

    def show(t: float, t_end: float) -> None:
        out = stream if stream is not None else sys.stderr
        now = _time.perf_counter()
        if not origin:
            origin.append((now, t))
        wall0, t0 = origin[0]
        ratio = (t - t0) / (now - wall0) if now > wall0 else 0.0
        text = f"  t = {t:8.2f} / {t_end:.2f} s  ({ratio:6.1f}x real time)"
        done = t >= t_end
        if getattr(out, "isatty", lambda: False)():
            out.write("\r" + text + ("\n" if done else ""))
        elif done or t >= next_tenth[0] * t_end / 10:
            out.write(text + "\n")
            next_tenth[0] = math.floor(10 * t / t_end) + 1 if t_end > 0 else 11
        out.flush()

    return show

"""pythonfmu FMUs run in the master's interpreter without their FMI binary: the ``in_process`` engine.

A pythonfmu FMU's binary embeds the process's Python interpreter and forwards every FMI call to
the FMU's Python slave object (the ``pythonfmu.Fmi2Slave`` subclass in its ``resources/``),
converting each argument and result between C arrays and Python lists on the way. Run in-process,
the master makes the same calls on the same object itself. The FMU computes exactly what its
binary would have it compute (the same code, the same float values in and out), without the
bridge's cost of a few microseconds per call.

:class:`InProcessSlave` reproduces what pythonfmu 0.7's binary does around the slave object:

* instantiation puts ``resources/`` first on ``sys.path``, imports the module named in
  ``resources/slavemodule.txt`` and instantiates its ``Fmi2Slave`` subclass deepest in the class
  hierarchy with ``instance_name``, ``resources``, ``logger`` and ``visible``; ``fmi2Reset``
  instantiates it afresh;
* a Python exception escaping a call is ``fmi2Fatal``, logged after the messages the slave had
  queued as ``Fatal py exception encountered: [<call>] <C API function>`` and the exception's repr
  on the next line;
* ``do_step`` returning False is ``fmi2Discard``, and ``fmi2GetBooleanStatus(fmi2Terminated)`` is
  then true;
* after every call the slave's queued log messages go to the FMU's logger (when logging is on).

A slave that offers :data:`READ_INTO` (the project's facade base does) is read through it: the
same values written straight into the master's buffer instead of returned as a list and copied.

It offers the part of fmpy's ``FMU2Slave`` the master uses (``setReal``, ``setupExperiment``, ...,
raising fmpy's ``FMICallException`` as fmpy does), and in ``_functions`` the FMI 2.0 functions the
master's loop calls, shaped like the C functions (``fmi2GetReal(component, vrs, n, values)``) but
taking Python lists of value references and ctypes arrays over the master's numpy buffers
(:func:`values_view`) instead of C pointers.
"""

from __future__ import annotations

import ctypes
import importlib
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

#: the ``generationTool`` prefix of the FMUs this engine can run
PYTHONFMU_TOOL = "PythonFMU"
#: where a pythonfmu FMU names its slave module, in ``resources/``
SLAVE_MODULE_FILE = "slavemodule.txt"
#: the name of pythonfmu's slave base class
SLAVE_BASE_CLASS = "Fmi2Slave"
#: a slave method ``(vrs, out)`` that writes what ``get_real(vrs)`` returns into ``out`` (a writable
#: float64 buffer): where a slave has one, the engine reads its Reals through it, without a list
READ_INTO = "get_real_into"

_OK, _DISCARD, _FATAL = 0, 2, 4
_FMI2_TERMINATED = 3  # fmi2StatusKind


def runs_in_process(generation_tool: str, unzipdir: str | Path) -> bool:
    """True when the extracted FMU at ``unzipdir`` is a pythonfmu FMU this engine can run."""
    return generation_tool.startswith(PYTHONFMU_TOOL) and (
        Path(unzipdir) / "resources" / SLAVE_MODULE_FILE).is_file()


def values_view(array: np.ndarray, kind) -> ctypes.Array:
    """A ctypes array of ``kind`` sharing ``array``'s memory: what the in-process functions read
    and write (an item assignment converts like the C bridge's ``PyFloat_AsDouble``)."""
    return (kind * array.size).from_buffer(array)


def slave_class(resources: str) -> type:
    """The slave class of the pythonfmu FMU whose resources folder is ``resources``: of the classes
    its slave module defines or imports, the first with ``Fmi2Slave`` deepest in its method
    resolution order (pythonfmu's own choice)."""
    module_name = (Path(resources) / SLAVE_MODULE_FILE).read_text(encoding="utf-8").splitlines()[0].strip()
    module = importlib.import_module(module_name)
    chosen, deepest = None, 0
    for value in vars(module).values():
        if not isinstance(value, type):
            continue
        depth = max((i for i, base in enumerate(value.__mro__)
                     if base.__name__ == SLAVE_BASE_CLASS and "." in base.__module__ + "."), default=0)
        if depth > deepest:
            chosen, deepest = value, depth
    if chosen is None:
        raise RuntimeError(f"{module.__file__}: no subclass of {SLAVE_BASE_CLASS} (pythonfmu) in module "
                           f"'{module_name}' named by {SLAVE_MODULE_FILE}")
    return chosen


def _references(vr) -> list[int]:
    """Value references as the C bridge hands them to the slave: a list of Python ints."""
    return [int(v) for v in vr]


def _call_failed(function: str, status: int) -> Exception:
    """fmpy's exception for an FMI call that returned ``status`` (worse than warning)."""
    from fmpy.fmi1 import FMICallException

    return FMICallException(function=function, status=status)


class InProcessSlave:
    """One instance of a pythonfmu FMU run in this interpreter (see the module docstring).

    ``log(status, text)`` receives the FMU's messages. ``component`` is the Python slave object
    (a new one after :meth:`reset`)."""

    def __init__(self, unzipdir: str | Path, instance_name: str, log: Callable[[int, str], None],
                 logging_on: bool = True) -> None:
        self.resources = str(Path(unzipdir) / "resources")
        self.instance_name = instance_name
        self.logging_on = logging_on
        self._log = log
        self.component = None
        self.queue: list = []
        self.read_into: Callable | None = None
        self.wants_to_terminate = False
        self._class: type | None = None
        self._functions = self._fmi_functions()

    # ------------------------------------------------------------------ life cycle (fmpy's names)
    def instantiate(self, visible: bool = False) -> None:
        """``fmi2Instantiate``: import the slave module, instantiate its slave class."""
        while self.resources in sys.path:  # first, as the binary puts it, without growing sys.path
            sys.path.remove(self.resources)
        sys.path.insert(0, self.resources)
        try:
            self._class = slave_class(self.resources)
        except Exception as exc:
            self._fatal("[ctor] findClass", exc)
            raise Exception("Failed to instantiate model") from exc  # fmpy's words
        self.visible = bool(visible)
        if self._new_object() != _OK:
            raise Exception("Failed to instantiate model")

    def _new_object(self) -> int:
        try:
            self.component = self._class(instance_name=self.instance_name, resources=self.resources,
                                         logger=0, visible=int(self.visible))
        except Exception as exc:
            return self._fatal("[initialize] PyObject_Call", exc)
        self.queue = self.component._get_log_queue()
        self.read_into = getattr(self.component, READ_INTO, None)
        self.wants_to_terminate = False
        return _OK

    def reset(self) -> None:
        self._check("fmi2Reset", self._new_object())

    def setupExperiment(self, tolerance=None, startTime: float = 0.0, stopTime=None) -> None:
        stop = None if stopTime is None else float(stopTime)
        self._method("fmi2SetupExperiment", "setup_experiment", float(startTime), stop,
                     None if tolerance is None else float(tolerance))

    def enterInitializationMode(self) -> None:
        self._method("fmi2EnterInitializationMode", "enter_initialization_mode")

    def exitInitializationMode(self) -> None:
        self._method("fmi2ExitInitializationMode", "exit_initialization_mode")

    def terminate(self) -> None:
        self._method("fmi2Terminate", "terminate")

    def fmi2FreeInstance(self, component) -> None:
        self.component = None

    # ------------------------------------------------------------------ values (fmpy's names)
    def setReal(self, vr, value) -> None:
        self._method("fmi2SetReal", "set_real", _references(vr), [float(v) for v in value])

    def setInteger(self, vr, value) -> None:  # as a C int, like fmpy's array of fmi2Integer
        self._method("fmi2SetInteger", "set_integer", _references(vr), [ctypes.c_int(v).value for v in value])

    def setBoolean(self, vr, value) -> None:
        self._method("fmi2SetBoolean", "set_boolean", _references(vr), [bool(v) for v in value])

    def setString(self, vr, value) -> None:
        texts = [None if v is None else str(v) for v in value]
        self._method("fmi2SetString", "set_string", _references(vr), texts)

    # ------------------------------------------------------------------ internals
    def _method(self, function: str, method: str, *args) -> None:
        """Call the slave's ``method`` for the FMI call ``function`` (raising as fmpy does)."""
        what = f"[{function[4].lower()}{function[5:]}] PyObject_CallMethod"  # fmi2SetReal -> [setReal]
        try:
            getattr(self.component, method)(*args)
        except Exception as exc:
            self._check(function, self._fatal(what, exc))
        if self.queue:
            self._drain()

    @staticmethod
    def _check(function: str, status: int) -> None:
        if status > 1:
            raise _call_failed(function, status)

    def _drain(self) -> None:
        """Hand the slave's queued messages to the logger, oldest first, and empty the queue."""
        queue = self.queue
        messages = queue[:]
        del queue[:len(messages)]
        if self.logging_on:
            for message in messages:
                self._log(int(message.status), str(message.msg))

    def _fatal(self, what: str, exc: BaseException) -> int:
        """fmi2Fatal for ``exc`` escaping the call ``what``, logged as pythonfmu's binary logs it."""
        self._drain()
        if self.logging_on:
            self._log(_FATAL, f"Fatal py exception encountered: {what}\n{exc!r}")
        return _FATAL

    def _fmi_functions(self) -> dict[str, Callable]:
        """The loop's FMI 2.0 functions: ``(component, vrs, n, values)`` with ``vrs`` a list of ints
        and ``values`` a ctypes array (:func:`values_view`; a list for strings). The four called at
        every step (getReal, setReal, getInteger, doStep) are written out, the others share one
        guard (``guarded``): one Python call less per step and unit."""
        fatal = self._fatal

        def get_integers(component, vrs, n, values) -> int:
            try:
                values[:] = component.get_integer(vrs)
            except Exception as exc:
                return fatal("[getInteger] PyObject_CallMethod", exc)
            if self.queue:
                self._drain()
            return _OK

        def get_real(component, vrs, n, values) -> int:
            try:
                read_into = self.read_into
                if read_into is not None:
                    read_into(vrs, values)
                else:
                    values[:] = component.get_real(vrs)
            except Exception as exc:
                return fatal("[getReal] PyObject_CallMethod", exc)
            if self.queue:
                self._drain()
            return _OK

        def set_real(component, vrs, n, values) -> int:
            try:
                component.set_real(vrs, values[:])
            except Exception as exc:
                return fatal("[setReal] PyObject_CallMethod", exc)
            if self.queue:
                self._drain()
            return _OK

        def guarded(what: str, body: Callable) -> Callable:
            """``body(component, vrs, n, values)`` as an FMI function: fmi2Fatal on an exception."""
            def call(component, vrs, n, values) -> int:
                try:
                    body(component, vrs, n, values)
                except Exception as exc:
                    return fatal(what, exc)
                if self.queue:
                    self._drain()
                return _OK
            return call

        def set_integers(component, vrs, n, values) -> None:
            component.set_integer(vrs, [int(v) for v in values[:n]])

        def set_booleans(component, vrs, n, values) -> None:
            component.set_boolean(vrs, [bool(v) for v in values[:n]])

        def set_strings(component, vrs, n, values) -> None:
            component.set_string(vrs, [None if b is None else b.decode("utf-8") for b in values[:n]])

        def get_booleans(component, vrs, n, values) -> None:
            values[:] = [1 if value else 0 for value in component.get_boolean(vrs)]

        def get_strings(component, vrs, n, values) -> None:
            values[:n] = [text.encode("utf-8") for text in component.get_string(vrs)[:n]]

        def do_step(component, t, h, _no_set_state_prior) -> int:
            try:
                ok = component.do_step(t, h)
            except Exception as exc:
                return fatal("[doStep] PyObject_CallMethod", exc)
            if self.queue:
                self._drain()
            if ok:
                return _OK
            self.wants_to_terminate = True
            return _DISCARD

        def get_boolean_status(component, kind, value) -> int:
            if kind == _FMI2_TERMINATED:
                value[0] = int(self.wants_to_terminate)
                return _OK
            if self.logging_on:
                self._log(_DISCARD, "FMI function not supported: fmi2GetBooleanStatus")
            return _DISCARD

        return {
            "fmi2GetReal": get_real, "fmi2SetReal": set_real, "fmi2GetInteger": get_integers,
            "fmi2SetInteger": guarded("[setInteger] PyObject_CallMethod", set_integers),
            "fmi2GetBoolean": guarded("[getBoolean] PyObject_CallMethod", get_booleans),
            "fmi2SetBoolean": guarded("[setBoolean] PyObject_CallMethod", set_booleans),
            "fmi2GetString": guarded("[getString] PyObject_CallMethod", get_strings),
            "fmi2SetString": guarded("[setString] PyObject_CallMethod", set_strings),
            "fmi2DoStep": do_step, "fmi2GetBooleanStatus": get_boolean_status,
        }

"""Small pythonfmu test units for the master's tests, written to a folder and built with the project build.

Each unit is a ``UnitSlave`` facade (the same base class as the real units) with an analytic
behaviour so the tests can check the master's results against closed forms:

* ``tsource``: ``y = amplitude*sin(omega*t)`` (state output, no feedthrough), Integer output
  ``positive`` (1 when ``y > 0``), Integer parameter ``seed`` echoed as output ``seed_out``,
  String parameter ``label`` (length echoed as ``label_len``), Boolean parameter ``enabled``.
* ``tgain``: ``y = k*u`` (direct feedthrough), ``k`` tunable.
* ``tlag``: first-order lag ``x' = (u - x)/tau``, exact zero-order-hold step (state output).
* ``tfail``: passes ``u`` through to ``y`` (state output) and fails at ``time >= fail_time``.
* ``tstop``: passes ``u`` through to ``y`` (state output); at ``time >= stop_time`` it logs a message
  (with its String parameter ``note``) and asks to end the simulation (``do_step`` returns False).
* ``tflags``: Boolean, String and Integer inputs and outputs (``b_out = not b_in``, ``s_out`` is
  ``s_in`` with a mark, ``k_out = 2 k_in + steps``), counting its steps in the Real ``steps``.
* ``tunits``: input ``u_ft`` [ft] echoed as ``y_ft`` [ft] (feedthrough), input ``u_s`` [s].
* ``tsteady``: state output ``y = g*u + b`` computed in initialization mode (a steady state that
  follows the input, as eom's derivative outputs do) and held while stepping.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

from upset.build import UnitSource, build_unit

HEADER = '''
import math
from pythonfmu import Boolean, Fmi2Causality, Fmi2Variability
from upset_common.facade import UnitSlave
'''

SOURCES: dict[str, str] = {
    "tsource": '''
class Tsource(UnitSlave):
    unit_name = "tsource"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_parameter("amplitude", 2.0, "m")
        self.add_parameter("omega", 3.0, "rad/s")
        self.add_integer_parameter("seed", 0)
        self.add_string_parameter("label", "abc")
        self.enabled = True
        self.register_variable(Boolean("enabled", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed))
        self._meta_enabled = True
        self.add_output("y", 0.0, "m")
        self.add_output("seed_out", 0.0)
        self.add_output("label_len", 0.0)
        self.add_integer_output("positive", 0)

    def exit_initialization_mode(self):
        self._publish(0.0)

    def _publish(self, t):
        self.y = self.amplitude * math.sin(self.omega * t) if self.enabled else 0.0
        self.positive = 1 if self.y > 0 else 0
        self.seed_out = float(self.seed)
        self.label_len = float(len(self.label))

    def do_step(self, current_time, step_size):
        self._publish(current_time + step_size)
        return True
''',
    "tgain": '''
class Tgain(UnitSlave):
    unit_name = "tgain"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_input("u", 0.0, "m")
        self.add_parameter("k", 2.0, tunable=True)
        self.add_output("y", 0.0, "m", depends_on=("u",))

    def evaluate(self):
        self.y = self.k * self.u

    def do_step(self, current_time, step_size):
        return True
''',
    "tlag": '''
class Tlag(UnitSlave):
    unit_name = "tlag"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_input("u", 0.0, "m", "lag input")
        self.add_parameter("tau", 0.5, "s", low=1e-6)
        self.add_parameter("x0", 0.0, "m")
        self.add_output("x", 0.0, "m", "first-order lag of u")

    def exit_initialization_mode(self):
        self.x = self.x0

    def do_step(self, current_time, step_size):
        self.x += (1.0 - math.exp(-step_size / self.tau)) * (self.u - self.x)
        return True
''',
    "tfail": '''
class Tfail(UnitSlave):
    unit_name = "tfail"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_input("u", 0.0, "m")
        self.add_parameter("fail_time", 0.5, "s")
        self.add_output("y", 0.0, "m")

    def do_step(self, current_time, step_size):
        if current_time >= self.fail_time - 1e-12:
            self.fail(f"deliberate failure at t={current_time:g} s")
        self.y = self.u
        return True
''',
    "tstop": '''
class Tstop(UnitSlave):
    unit_name = "tstop"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_input("u", 0.0, "m")
        self.add_parameter("stop_time", 0.3, "s")
        self.add_output("y", 0.0, "m")
        self.add_string_parameter("note", "held")

    def do_step(self, current_time, step_size):
        self.y = self.u
        if current_time >= self.stop_time - 1e-12:
            self.log(f"tstop: {self.note} at t={current_time:g} s")
            return False
        return True
''',
    "tflags": '''
class Tflags(UnitSlave):
    unit_name = "tflags"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from pythonfmu import Integer, String
        self.b_in, self.s_in, self.k_in = False, "a", 1
        self.b_out, self.s_out, self.k_out = True, "a!", 2
        self.register_variable(Boolean("b_in", causality=Fmi2Causality.input,
                                       variability=Fmi2Variability.discrete))
        self.register_variable(String("s_in", causality=Fmi2Causality.input,
                                       variability=Fmi2Variability.discrete))
        self.register_variable(Integer("k_in", causality=Fmi2Causality.input,
                                       variability=Fmi2Variability.discrete))
        self.register_variable(Boolean("b_out", causality=Fmi2Causality.output,
                                       variability=Fmi2Variability.discrete))
        self.register_variable(String("s_out", causality=Fmi2Causality.output,
                                       variability=Fmi2Variability.discrete))
        self.register_variable(Integer("k_out", causality=Fmi2Causality.output,
                                       variability=Fmi2Variability.discrete))
        self.add_output("steps", 0.0)

    def do_step(self, current_time, step_size):
        self.steps += 1.0
        self.b_out = not self.b_in
        self.s_out = self.s_in + ("!" if int(self.steps) % 3 else "?")
        self.k_out = 2 * self.k_in + int(self.steps)
        return True
''',
    "tunits": '''
class Tunits(UnitSlave):
    unit_name = "tunits"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_input("u_ft", 0.0, "ft")
        self.add_input("u_s", 0.0, "s")
        self.add_output("y_ft", 0.0, "ft", depends_on=("u_ft",))

    def evaluate(self):
        self.y_ft = self.u_ft

    def do_step(self, current_time, step_size):
        return True
''',
    "tsteady": '''
class Tsteady(UnitSlave):
    unit_name = "tsteady"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_input("u", 0.0, "m")
        self.add_parameter("g", 0.5)
        self.add_parameter("b", 1.0, "m")
        self.add_output("y", 0.0, "m", "steady state g*u + b (initialization mode), then held")

    def start(self):
        self.y = self.g * self.u + self.b

    def do_step(self, current_time, step_size):
        return True
''',
}

#: every test unit, built once per session by the ``test_fmus`` fixture.
ALL_UNITS = tuple(SOURCES)


def write_unit(name: str, root: Path, body: str | None = None) -> UnitSource:
    """Write ``root/<name>/upset_<name>_fmu.py`` and an empty core package; return its source."""
    folder = root / name
    (folder / f"upset_{name}").mkdir(parents=True, exist_ok=True)
    (folder / f"upset_{name}" / "__init__.py").write_text('"""Test unit core (empty)."""\n')
    text = HEADER + textwrap.dedent(body if body is not None else SOURCES[name])
    (folder / f"upset_{name}_fmu.py").write_text(text)
    return UnitSource(name, folder)


def build_test_unit(name: str, root: Path, build_dir: Path, body: str | None = None) -> Path:
    """Write and build one test unit; returns its FMU path."""
    return build_unit(write_unit(name, root / "src", body), build_dir)

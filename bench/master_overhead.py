"""Per-step cost of the master and the FMI calls: 7 chained pythonfmu FMUs, 20 inputs / 20 outputs each.

Each unit's ``step`` hook copies its inputs plus one to its outputs (state outputs, no
feedthrough), inside the facade base's ``do_step`` with its input and output checks, as every unit
runs: the physics costs nothing, so what is measured is the master (buffers, numpy gathers,
ctypes calls) plus the bridge (ctypes -> pythonfmu's C++ -> the facade's ``get_real`` /
``set_real`` / ``do_step``, compiled where ``upset build`` compiles).

Printed, per communication step (1,000 steps, best of 3):

* ``ours``: our runner's step loop (``RunResult.loop_time``, no logging, no recording), with the
  default ``in_process`` engine (the facades called directly, :mod:`master.inprocess`) and with
  the ``fmi`` engine (every call through pythonfmu's binary);
* ``bare calls``: the same 7 x (getReal + setReal + doStep) C calls with prepared arrays and no
  master work at all: pythonfmu's own per-call cost, the floor for any master; split into the
  facades' Python bodies (called directly, no FMI) and pythonfmu's C++/ctypes layer;
* ``fmpy``: ``fmpy.ssp.simulate_ssp`` on the same system packed as ``.ssp`` (its loop: one get or
  set call per connector), measured as T(1000 steps) - T(10 steps) to remove instantiation.

Figures (``key: value``, recorded in ``bench/results/master_overhead.json`` unless ``--no-record``):
``master_overhead_fmi_us_per_step: <ours, fmi>``, ``master_overhead_us_per_step: <ours, in_process>``
then ``vs_fmpy_ssp_ratio: <ours/fmpy>`` (fmpy measured in the same run).
Run: ``.venv/bin/python bench/master_overhead.py [--no-record]``.
"""

from __future__ import annotations

import argparse
import ctypes
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT)]

from machine import describe  # noqa: E402
from recording import Figures, add_record_option  # noqa: E402

from master.instances import new_instance  # noqa: E402
from master.runner import Simulation  # noqa: E402
from master.ssp import Component, Connection, System, write_ssp  # noqa: E402
from upset.build import UnitSource, build_unit  # noqa: E402

UNITS, SIGNALS, STEPS, STEP = 7, 20, 1000, 0.001

FACADE = '''
import operator

from upset_common.facade import UnitSlave


class {cls}(UnitSlave):
    unit_name = "{name}"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for i in range({n}):
            self.add_input(f"u{{i}}", 0.0)
        for i in range({n}):
            self.add_output(f"y{{i}}", 0.0)
        self._outputs = [f"y{{i}}" for i in range({n})]
        self._inputs = operator.attrgetter(*[f"u{{i}}" for i in range({n})])

    def step(self, current_time, step_size):
        # the base class's do_step (input and output checks) around the cheapest possible core
        self.__dict__.update(zip(self._outputs, map((1.0).__add__, self._inputs(self))))
'''


def build_units(root: Path) -> list[Path]:
    fmus = []
    for k in range(UNITS):
        name = f"bench{k}"
        folder = root / "src" / name
        (folder / f"upset_{name}").mkdir(parents=True, exist_ok=True)
        (folder / f"upset_{name}" / "__init__.py").write_text("")
        facade = FACADE.format(cls=name.capitalize(), name=name, n=SIGNALS)
        (folder / f"upset_{name}_fmu.py").write_text(facade)
        fmus.append(build_unit(UnitSource(name, folder), root / "build"))
    return fmus


def make_system(fmus: list[Path]) -> System:
    system = System("bench")
    for k, fmu in enumerate(fmus):
        system.add_component(Component(f"u{k}", str(fmu)))
    for k in range(UNITS):  # a ring: unit k feeds unit k+1, the last feeds the first
        for i in range(SIGNALS):
            system.connections.append(Connection(f"u{k}", f"y{i}", f"u{(k + 1) % UNITS}", f"u{i}"))
    return system


def ours_us(system: System, engine: str) -> float:
    best = float("inf")
    for _ in range(3):
        result = Simulation(system, STEP, engine=engine).run(STEPS * STEP, record=False)
        best = min(best, result.loop_time / result.steps)
    return best * 1e6


def bare_calls_us(system: System) -> float:
    """7 x (getReal + setReal + doStep) through ctypes with prepared arrays, nothing else."""
    from master.interface import read_interface

    slaves = []
    for name in system.components:
        info = read_interface(system.source_path(name))
        slave = new_instance(f"bare_{name}", info, logging_on=True)
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        outs = [info.variables[f"y{i}"].value_reference for i in range(SIGNALS)]
        ins = [info.variables[f"u{i}"].value_reference for i in range(SIGNALS)]
        f = slave._functions
        slaves.append((slave, slave.component, f["fmi2GetReal"], f["fmi2SetReal"], f["fmi2DoStep"],
                       (ctypes.c_uint * SIGNALS)(*outs), (ctypes.c_uint * SIGNALS)(*ins),
                       (ctypes.c_double * SIGNALS)(), (ctypes.c_double * SIGNALS)()))
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        t = 0.0
        for _k in range(STEPS):
            for _s, c, get, put, _step, out_vr, in_vr, out_buf, in_buf in slaves:
                get(c, out_vr, SIGNALS, out_buf)
                put(c, in_vr, SIGNALS, in_buf)
            for _s, c, _get, _put, step, *_rest in slaves:
                step(c, t, STEP, 1)
            t += STEP
        best = min(best, (time.perf_counter() - start) / STEPS)
    for slave, c, *_rest in slaves:
        slave.terminate()
        slave.fmi2FreeInstance(c)
    return best * 1e6


def facade_python_us(root: Path) -> float:
    """The facade's own Python work per step (get_real + set_real + do_step of 7 units, no FMI)."""
    import importlib.util

    stage = root / "build" / "stage" / "bench0"
    sys.path.insert(0, str(stage))
    try:
        spec = importlib.util.spec_from_file_location("bench0_direct", stage / "upset_bench0_fmu.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        slave = module.Bench0(instance_name="direct", resources=str(stage))
    finally:
        sys.path.remove(str(stage))
    ins = list(range(SIGNALS))
    outs = list(range(SIGNALS, 2 * SIGNALS))
    values = [0.5] * SIGNALS
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        for _k in range(STEPS):
            for _u in range(UNITS):
                slave.get_real(outs)
                slave.set_real(ins, values)
                slave.do_step(0.0, STEP)
        best = min(best, (time.perf_counter() - start) / STEPS)
    return best * 1e6


def fmpy_us(system: System, workdir: Path) -> float:
    from fmpy.ssp.simulation import simulate_ssp

    ssp = write_ssp(system, workdir / "bench.ssp")

    def run(steps: int) -> float:
        start = time.perf_counter()
        simulate_ssp(str(ssp), stop_time=steps * STEP, step_size=STEP)
        return time.perf_counter() - start

    run(10)  # warm-up (extraction caches, imports)
    best = min(run(STEPS) - run(10) for _ in range(2))
    return best / (STEPS - 10) * 1e6


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_record_option(parser)
    args = parser.parse_args(argv)
    print(describe())
    with tempfile.TemporaryDirectory(prefix="bench_master_") as tmp:
        root = Path(tmp)
        system = make_system(build_units(root))
        ours = ours_us(system, "in_process")
        ours_fmi = ours_us(system, "fmi")
        bare = bare_calls_us(system)
        facade = facade_python_us(root)
        theirs = fmpy_us(system, root)
    calls = UNITS * 3
    print(f"system: {UNITS} pythonfmu FMUs x {SIGNALS} inputs / {SIGNALS} outputs, chained ring, "
          f"{STEPS} steps")
    print(f"ours, in_process engine:       {ours:8.1f} us/step (master + the facades, called directly)")
    print(f"  master's own share:           {ours - facade:8.1f} us/step")
    print(f"ours, fmi engine:              {ours_fmi:8.1f} us/step (master + pythonfmu's bridge)")
    print(f"bare FMI calls (bridge only):  {bare:8.1f} us/step  ({calls} calls, "
          f"{bare / calls:.2f} us per pythonfmu call)")
    print(f"  of which the facades' Python: {facade:8.1f} us/step (get_real/set_real/do_step bodies)")
    print(f"  of which pythonfmu C++/ctypes:{bare - facade:8.1f} us/step "
          f"({(bare - facade) / calls:.2f} us per call: GIL, list building, method lookup)")
    print(f"  master's own share:           {ours_fmi - bare:8.1f} us/step")
    print(f"fmpy.ssp.simulate_ssp:         {theirs:8.1f} us/step")
    figures = Figures("master_overhead")
    figures.add("master_overhead_fmi_us_per_step", ours_fmi, 1)
    figures.add("master_overhead_us_per_step", ours, 1)
    figures.add("vs_fmpy_ssp_ratio", ours / theirs, 4)
    figures.finish(record=not args.no_record)


if __name__ == "__main__":
    main()

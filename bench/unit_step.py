"""Per-step cost of each unit alone: its FMU through fmpy, and its core without FMI.

What it does, in one process:

1. builds the FMUs (only what changed), trims scenario 1 (Nagoya deep stall) as
   ``bench/closed_loop.py`` does and flies it for ``--duration`` simulated seconds at 100 Hz,
   recording every Real input each unit received;
2. per unit (``--units``, default every unit other than aero), replays those inputs:

   * ``<unit>_fmu_us``: the FMU alone through fmpy's ``FMU2Slave`` with prepared ctypes arrays, as
     the master's ``fmi`` engine calls it (one fmi2SetReal of every input, a feedthrough unit's
     fmi2GetReal, one fmi2DoStep, a state unit's fmi2GetReal): the pythonfmu bridge, the facade
     base and the core;
   * ``<unit>_in_process_us``: the same calls through the master's default ``in_process`` engine
     (:mod:`master.inprocess`): the facade base and the core, no bridge;
   * ``<unit>_core_us``: the unit's Python in this interpreter without FMI: the facade class of
     the FMU's own resources, its inputs written as attributes, then its hooks ``evaluate()``
     (feedthrough units) and ``step()``: the core's step and the publishing of its outputs.

The default 90 s is the whole scenario: its turbulence starts at 28 s. The replays reuse the
turbulence matrices that the recording run computed (a process-wide cache), so the atmosphere's
figure is its warm-cache cost; the closed loop's first run also pays the cache misses.

Best of ``--repeat`` passes, wall microseconds per step. It also prints each FMU's thread-CPU
time per step and which core and facade it runs (compiled or pure Python, as the FMU logs it).
Target: ``<unit>_fmu_us`` at most 10 for every unit other than aero.

Figures (``key: value``, recorded in ``bench/results/unit_step.json`` unless ``--no-record``).
Usage: ``.venv/bin/python bench/unit_step.py [--duration 90] [--repeat 3] [--units eom,mda]
[--no-record]``
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import sys
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
sys.path[:0] = [str(BENCH)]

import closed_loop  # noqa: E402  (sets the BLAS threads and sys.path as a script)
from machine import describe  # noqa: E402
from recording import Figures, add_record_option  # noqa: E402

from master.instances import extract_once, own_bundled_modules  # noqa: E402
from upset.build import build_all, built_common, built_core  # noqa: E402

#: the units with a target (every unit other than aero)
TARGET_UNITS = ("atmosphere", "controls", "eom", "mda", "pilot", "propulsion")


def facade_instance(simulation, name: str):
    """The unit's facade object loaded from its extracted FMU, parameters set, initialized."""
    info = simulation.fmus[name]
    unzipped = extract_once(info.path)
    resources = Path(unzipped) / "resources"
    script = next(resources.glob("upset_*_fmu.py"))
    sys.path.insert(0, str(resources))
    try:
        with own_bundled_modules(unzipped):  # its own (compiled) core, not the build's source copy
            spec = importlib.util.spec_from_file_location(f"{script.stem}_direct", script)
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            slave = getattr(module, info.model_identifier)(instance_name=f"{name}_direct",
                                                           resources=str(resources))
    finally:
        sys.path.remove(str(resources))
    slave.setup_experiment(0.0, None, None)
    for variable, value in simulation._assignments(name).items():
        v = info.variables[variable]
        if v.type == "Real":
            slave.set_real([v.value_reference], [float(value)])
        elif v.type in ("Integer", "Enumeration", "Boolean"):
            slave.set_integer([v.value_reference], [int(value)])
        else:
            slave.set_string([v.value_reference], [str(value)])
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    return slave


def core_step_cost(simulation, name: str, inputs: list[str], rows, repeat: int) -> float:
    """Best-of-``repeat`` wall microseconds per step of the unit's hooks, inputs as attributes."""
    h = simulation.step
    rows = [dict(zip(inputs, map(float, row), strict=True)) for row in rows]
    feedthrough = simulation.fmus[name].has_feedthrough
    best = math.inf
    for _ in range(repeat):
        slave = facade_instance(simulation, name)
        attributes, step, evaluate = slave.__dict__, slave.step, slave.evaluate
        steps = len(rows) - 1
        clock = time.perf_counter
        total = 0.0
        for k in range(steps):
            attributes.update(rows[k])
            start = clock()
            if feedthrough:
                evaluate()
            step(k * h, h)
            total += clock() - start
        best = min(best, total / steps * 1e6)
    return best


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=90.0,
                        help="simulated seconds of scenario 1 whose inputs are replayed (default 20)")
    parser.add_argument("--repeat", type=int, default=3, help="passes per unit, best kept (default 3)")
    parser.add_argument("--units", default=",".join(TARGET_UNITS),
                        help=f"comma-separated units (default {','.join(TARGET_UNITS)}; aero too if named)")
    add_record_option(parser)
    args = parser.parse_args(argv)
    print(describe())
    build_all()
    _scenario, simulation, variant, _trim, note = closed_loop.setup()
    if note:
        print(note)
    recorded = closed_loop.recorded_inputs(simulation, args.duration)
    print(f"inputs of each unit recorded in {args.duration:g} s of scenario 1 (aero variant {variant}), "
          f"replayed alone; best of {args.repeat}")
    figures = Figures("unit_step")
    for name in [u.strip() for u in args.units.split(",") if u.strip()]:
        inputs, data = recorded[name]
        fmu_us, cpu_us = closed_loop.unit_step_cost(simulation, name, inputs, data, args.repeat)
        direct_us, _ = closed_loop.unit_step_cost(simulation, name, inputs, data, args.repeat, "in_process")
        core_us = core_step_cost(simulation, name, inputs, data, args.repeat)
        core = built_core(name)
        print(f"{name:11s} FMU {fmu_us:7.1f} us/step (CPU {cpu_us:6.1f})   "
              f"in-process {direct_us:7.1f} us/step   core {core_us:7.1f} us/step   "
              f"[{core['core']} core; {built_common(name)}]")
        figures.add(f"{name}_fmu_us", fmu_us, 1)
        figures.add(f"{name}_in_process_us", direct_us, 1)
        figures.add(f"{name}_core_us", core_us, 1)
    figures.finish(record=not args.no_record)


if __name__ == "__main__":
    main()

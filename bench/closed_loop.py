"""Real-time factor of the full closed loop: scenario 1 (Nagoya deep stall), every unit, 100 Hz, MCAP on.

What it does, in one process:

1. builds the FMUs (only what changed), loads ``scenarios/s1_nagoya_deep_stall.toml`` with
   :func:`upset.scenario.load_scenario`, trims the default system with :func:`upset.trim.trim`
   (aero ``variant = "enhanced"``; when that variant cannot be trimmed or run, the run falls back to
   ``original_extrapolate`` and says so);
2. flies the scenario for 90 s simulated at 100 Hz with the MCAP log on (no profiler), ``--repeat``
   times with the default engine (``in_process``: pythonfmu FMUs called directly, see
   :mod:`master.inprocess`) and as often through every FMU's FMI binary (engine ``fmi``);
3. steps the ``jsbsim`` package's B747 model (the PyPI wheel ships ``aircraft/B747``) at 100 Hz
   (``set_dt(0.01)``, from a level trimmed condition at the scenario's altitude and airspeed,
   engines running, restarted every 90 s simulated) in slices of 500 steps interleaved into each
   closed-loop run: the run's ``step_hook`` runs one slice every 50 of its steps, both are timed
   separately, and a run's JSBSim ratio is JSBSim's real-time factor over the slices inside it
   divided by the run's own without them. The shared host's speed changes within seconds; both
   sides are sampled a few milliseconds apart all through the run, so such a change moves both
   alike (each slice also costs both sides a cache warm-up, once per 50 steps);
4. flies it again under :mod:`cProfile` (``--profile-duration`` simulated seconds, default engine)
   and prints where the time goes: per unit the cumulative time of the facade's Python methods
   (``do_step``, ``evaluate``, ...), the facades' compiled FMI calls (invisible to cProfile, so
   counted in their in-process callers), the master loop's own time and the MCAP logging.

Figures (``key: value``, recorded in ``bench/results/closed_loop.json`` unless ``--no-record``):
with ``--units``, ``unit_<name>_us`` (wall microseconds per replayed step of each unit alone); then
``jsbsim_rtf`` (the median over the runs of JSBSim's slices inside them), ``closed_loop_fmi_rtf``
(best ``fmi`` run) and ``jsbsim_ratio_fmi`` (median of the ``fmi`` runs' ratios), ``jsbsim_ratio``
(median of the default engine's runs' ratios) and, last,
``closed_loop_rtf: <simulated seconds per wall second>`` (the default engine's best run).

Usage: ``.venv/bin/python bench/closed_loop.py [--duration 90] [--profile-duration 30] [--repeat 1]
[--units] [--no-record]``
"""

from __future__ import annotations

import argparse
import cProfile
import functools
import math
import os
import pstats
import statistics
import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT)]  # run as a script
# OpenBLAS' thread pool costs far more than it saves on the tiny matrices of this system (a 16x16
# expm in the turbulence: 17 us on one thread, up to 12 ms wall on a loaded 2-core machine while
# its second thread waits for a core); pin it to one thread before numpy loads, unless asked not to.
BLAS_DEFAULT = "--blas-default" in sys.argv
if not BLAS_DEFAULT:
    for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_variable, "1")

from machine import describe  # noqa: E402
from recording import Figures, add_record_option  # noqa: E402

from master.runner import Simulation  # noqa: E402
from master.ssp import read_ssd  # noqa: E402
from upset.build import build_all  # noqa: E402
from upset.scenario import load_scenario  # noqa: E402
from upset.scenario_run import initial_parameters  # noqa: E402
from upset.trim import TrimError, TrimRequest, trim  # noqa: E402

SCENARIO = ROOT / "scenarios" / "s1_nagoya_deep_stall.toml"
FALLBACK_VARIANT = "original_extrapolate"
UNITS = ("aero", "atmosphere", "controls", "eom", "mda", "pilot", "propulsion")
FACADE_METHODS = ("do_step", "evaluate", "get_real", "set_real", "get_integer", "set_integer")
KT = 0.514444
FT = 0.3048


# --------------------------------------------------------------------------- set-up
#: --use swaps (unit -> FMU path), e.g. to time earlier builds of some units against the current ones.
SWAPS: list = []


def prepared_simulation(variant: str | None):
    """(Simulation trimmed for scenario 1, variant used, trim result); raises on failure."""
    scenario = load_scenario(SCENARIO)
    system = read_ssd(scenario.system_path)
    parameters = initial_parameters(dict(scenario.initial), system)
    for component, values in scenario.parameters.items():
        parameters.setdefault(component, {}).update(values)
    if variant is not None:
        parameters.setdefault("aero", {})["variant"] = variant
    simulation = Simulation(system, scenario.step, parameters, scenario.timetables, scenario.events,
                            scenario.log_inputs, scenario.seed, SWAPS)
    result = trim(simulation, TrimRequest.from_mapping(dict(scenario.initial)))
    simulation.parameters = result.parameters
    return scenario, simulation, parameters["aero"].get("variant", "?"), result


def setup() -> tuple:
    """Trim with the scenario's variant, else with the fallback variant (reported)."""
    try:
        scenario, simulation, variant, result = prepared_simulation(None)
        simulation.run(1.0, record=False)  # the variant must also fly, not only trim
        return scenario, simulation, variant, result, ""
    except (TrimError, RuntimeError, ValueError) as exc:
        note = (f"NOTE: the scenario's aero variant failed ({str(exc).splitlines()[0][:160]}); "
                f"falling back to variant = \"{FALLBACK_VARIANT}\"")
        scenario, simulation, variant, result = prepared_simulation(FALLBACK_VARIANT)
        return scenario, simulation, variant, result, note


def timed_run(simulation: Simulation, duration: float, log_dir: Path,
              step_hook: Callable[[float], None] | None = None) -> tuple[float, float]:
    """(wall, process CPU) seconds of one logged run of ``duration`` simulated seconds, with
    ``step_hook`` called at every communication point (its own time included)."""
    log_path = log_dir / "closed_loop.mcap"
    start, start_cpu = time.perf_counter(), time.process_time()
    result = simulation.run(duration, log_path=log_path, record=False, step_hook=step_hook)
    wall, cpu = time.perf_counter() - start, time.process_time() - start_cpu
    assert result.steps == int(round(duration / simulation.step))
    return wall, cpu


@dataclass
class EnginePairs:
    """One engine's timed runs, each with the JSBSim real-time factor measured inside it."""

    runs: list[tuple[float, float]] = field(default_factory=list)   # (wall, process CPU) s
    ratios: list[float] = field(default_factory=list)

    @property
    def ratio(self) -> float:
        """The median of the runs' JSBSim ratios."""
        return statistics.median(self.ratios)


class PairedRuns(dict):
    """Per engine its :class:`EnginePairs`, and every JSBSim reference run in time order."""

    jsbsim_rtfs: list[float]
    jsbsim_what: str


#: closed-loop steps between two JSBSim slices, and JSBSim steps per slice
SLICE_EVERY = 50
SLICE_STEPS = 500


class InterleavedReference:
    """JSBSim stepped in slices from a closed-loop run's ``step_hook``, each slice timed.

    ``make()`` returns a fresh trimmed JSBSim (an ``FGFDMExec``) and its description; after
    ``restart_steps`` steps the next slice starts from a fresh one (made outside the timing)."""

    def __init__(self, make: Callable[[], tuple[object, str]], restart_steps: int) -> None:
        self.make = make
        self.restart_steps = restart_steps
        self.fdm, self.what = make()
        self.done = 0
        self.wall = self.cpu = 0.0
        self.steps = 0
        self.calls = 0

    def reset_timing(self) -> None:
        self.wall = self.cpu = 0.0
        self.steps = self.calls = 0

    def slice(self) -> None:
        """JSBSim's next :data:`SLICE_STEPS` steps, timed (wall and process CPU)."""
        if self.done >= self.restart_steps:
            self.fdm, _ = self.make()
            self.done = 0
        run = self.fdm.run
        start, start_cpu = time.perf_counter(), time.process_time()
        for _ in range(SLICE_STEPS):
            run()
        self.wall += time.perf_counter() - start
        self.cpu += time.process_time() - start_cpu
        self.steps += SLICE_STEPS
        self.done += SLICE_STEPS

    def hook(self, _t: float) -> None:
        """The closed loop's ``step_hook``: a slice every :data:`SLICE_EVERY` calls."""
        self.calls += 1
        if self.calls % SLICE_EVERY == 0:
            self.slice()

    def rtf(self, step: float) -> float:
        """JSBSim's real-time factor over the slices since the last :meth:`reset_timing`."""
        return self.steps * step / self.wall


def paired_runs(simulation: Simulation, duration: float, log_dir: Path, repeat: int,
                reference: InterleavedReference) -> PairedRuns:
    """``repeat`` runs of each engine (in_process, fmi, in_process, ...), JSBSim interleaved.

    Each run's wall and CPU time are the run's minus the JSBSim slices inside it; its ratio
    divides JSBSim's real-time factor over those slices by the run's own."""
    result = PairedRuns(in_process=EnginePairs(), fmi=EnginePairs())
    result.jsbsim_what = reference.what
    result.jsbsim_rtfs = []
    default_engine = simulation.engine
    try:
        for _ in range(repeat):
            for engine in ("in_process", "fmi"):
                simulation.engine = engine
                reference.reset_timing()
                wall, cpu = timed_run(simulation, duration, log_dir, reference.hook)
                wall, cpu = wall - reference.wall, cpu - reference.cpu
                jsbsim = reference.rtf(simulation.step)
                result.jsbsim_rtfs.append(jsbsim)
                result[engine].runs.append((wall, cpu))
                result[engine].ratios.append(jsbsim / (duration / wall))
    finally:
        simulation.engine = default_engine
    return result


# --------------------------------------------------------------------------- profile
def unit_of(filename: str) -> str | None:
    """The unit whose FMU (extracted resources) a profiled file belongs to."""
    if "resources" not in filename:
        return None
    for unit in UNITS:
        if f"upset_{unit}" in filename:
            return unit
    return None


def breakdown(stats: pstats.Stats, steps: int) -> list[tuple[str, float]]:
    """Rows (label, microseconds per step) of where the profiled run spent its time."""
    per_unit: dict[str, dict[str, float]] = defaultdict(dict)
    master_own = 0.0
    facade_calls = 0.0
    logging = 0.0
    loop_total = 0.0
    for (filename, _line, function), (_cc, _nc, tottime, cumtime, _callers) in stats.stats.items():
        unit = unit_of(filename)
        if unit is not None and function in FACADE_METHODS:
            if filename.endswith(f"upset_{unit}_fmu.py"):  # the unit's facade (its own override)
                key = function
            elif filename.endswith("facade.py"):  # the shared base facade (bundled per FMU)
                key = f"base {function}"
            else:
                key = None
            if key is not None:
                per_unit[unit][key] = per_unit[unit].get(key, 0.0) + cumtime
        if filename.endswith(os.path.join("master", "runner.py")):
            if function in ("_loop", "_get_all", "_set_all", "_get_rest", "_set_rest"):
                master_own += tottime
            if function == "_loop":
                loop_total = cumtime
        if filename.endswith(os.path.join("master", "inprocess.py")):
            facade_calls += tottime  # a compiled facade method's time is its in-process caller's
        if filename.endswith(os.path.join("master", "logging.py")) and function in ("write", "write_bound"):
            logging += cumtime
    rows: list[tuple[str, float]] = []
    scale = 1e6 / steps
    for unit in UNITS:
        methods = per_unit.get(unit, {})
        for name in sorted(methods):
            rows.append((f"{unit}.{name}", methods[name] * scale))
    rows.append(("facades' compiled FMI calls (in-process engine)", facade_calls * scale))
    rows.append(("master loop own time", master_own * scale))
    rows.append(("MCAP logging (RunLogger.write / write_bound)", logging * scale))
    rows.append(("whole loop under the profiler", loop_total * scale))
    return rows


def profiled_run(simulation: Simulation, duration: float, log_dir: Path) -> list[tuple[str, float]]:
    profiler = cProfile.Profile()
    profiler.enable()
    simulation.run(duration, log_path=log_dir / "closed_loop_profiled.mcap", record=False)
    profiler.disable()
    return breakdown(pstats.Stats(profiler), int(round(duration / simulation.step)))


# --------------------------------------------------------------------------- one unit at a time
def recorded_inputs(simulation: Simulation, duration: float) -> dict[str, tuple[list[str], object]]:
    """Per unit (input names, (steps+1, n) array of the Real inputs it received) of one run."""
    every_input = [f"{name}.{v}" for name, fmu in simulation.fmus.items() for v in fmu.names("input")
                   if fmu.variables[v].type == "Real"]
    saved = simulation.log_inputs
    simulation.log_inputs = [tuple(item.split(".", 1)) for item in every_input]
    try:
        result = simulation.run(duration, record=True)
    finally:
        simulation.log_inputs = saved
    out = {}
    for name, fmu in simulation.fmus.items():
        columns = result.columns[name]
        inputs = [v for v in fmu.names("input") if fmu.variables[v].type == "Real"]
        out[name] = (inputs, result.data[name][:, [columns.index(v) for v in inputs]])
    return out


def unit_step_cost(simulation: Simulation, name: str, inputs: list[str], rows,
                   repeat: int = 3, engine: str = "fmi") -> tuple[float, float]:
    """Best-of-``repeat`` (wall, thread CPU) microseconds per step of one FMU replaying its inputs.

    Per step as in the master: one fmi2SetReal of all inputs, (feedthrough units) one fmi2GetReal,
    one fmi2DoStep, (state units) one fmi2GetReal; called through the same prepared ctypes path
    (``engine="in_process"``: the in-process engine's functions over the same buffers).
    """
    import ctypes

    import numpy as np

    from master.inprocess import InProcessSlave, values_view
    from master.instances import new_instance

    info = simulation.fmus[name]
    outputs = info.outputs("Real")
    in_vr = (ctypes.c_uint * len(inputs))(*[info.variables[v].value_reference for v in inputs])
    out_vr = (ctypes.c_uint * len(outputs))(*[v.value_reference for v in outputs])
    out = np.zeros(len(outputs))
    p_out = out.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
    rows = np.ascontiguousarray(rows)
    p_rows = [rows[k].ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for k in range(rows.shape[0])]
    h = simulation.step
    best = best_cpu = math.inf
    for _ in range(repeat):
        slave = new_instance(f"{name}_replay", info, logging_on=False, engine=engine)
        if isinstance(slave, InProcessSlave):
            in_vr, out_vr = list(in_vr), list(out_vr)
            p_out = values_view(out, ctypes.c_double)
            p_rows = [values_view(rows[k], ctypes.c_double) for k in range(rows.shape[0])]
        slave.setupExperiment(startTime=0.0)
        for variable, value in simulation._assignments(name).items():
            v = info.variables[variable]
            if v.type == "Real":
                slave.setReal([v.value_reference], [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                slave.setInteger([v.value_reference], [int(value)])
            elif v.type == "Boolean":
                slave.setBoolean([v.value_reference], [bool(value)])
            else:
                slave.setString([v.value_reference], [str(value)])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        f = slave._functions
        set_real, get_real, do_step = f["fmi2SetReal"], f["fmi2GetReal"], f["fmi2DoStep"]
        handle, n_in, n_out = slave.component, len(inputs), len(outputs)
        feedthrough = info.has_feedthrough
        steps = len(p_rows) - 1
        start, start_cpu = time.perf_counter(), time.thread_time()
        for k in range(steps):
            set_real(handle, in_vr, n_in, p_rows[k])
            if feedthrough:
                get_real(handle, out_vr, n_out, p_out)
            if do_step(handle, k * h, h, 1) > 1:
                raise RuntimeError(f"{name}: fmi2DoStep failed at step {k}")
            if not feedthrough:
                get_real(handle, out_vr, n_out, p_out)
        best = min(best, (time.perf_counter() - start) / steps * 1e6)
        best_cpu = min(best_cpu, (time.thread_time() - start_cpu) / steps * 1e6)
        slave.terminate()
        slave.fmi2FreeInstance(handle)
    return best, best_cpu


def bridge_cost(simulation: Simulation, name: str, repeat: int = 5, calls: int = 20000) -> float:
    """Microseconds of one fmi2GetReal of a unit's outputs with nothing to evaluate (bridge floor)."""
    import ctypes

    import numpy as np

    from master.instances import new_instance

    info = simulation.fmus[name]
    outputs = info.outputs("Real")
    out_vr = (ctypes.c_uint * len(outputs))(*[v.value_reference for v in outputs])
    out = np.zeros(len(outputs))
    p_out = out.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
    slave = new_instance(f"{name}_bridge", info, logging_on=False)
    slave.setupExperiment(startTime=0.0)
    for variable, value in simulation._assignments(name).items():
        v = info.variables[variable]
        if v.type == "Real":
            slave.setReal([v.value_reference], [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            slave.setInteger([v.value_reference], [int(value)])
        elif v.type == "String":
            slave.setString([v.value_reference], [str(value)])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    get_real, handle, n = slave._functions["fmi2GetReal"], slave.component, len(outputs)
    get_real(handle, out_vr, n, p_out)
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(calls):
            get_real(handle, out_vr, n, p_out)
        best = min(best, (time.perf_counter() - start) / calls * 1e6)
    slave.terminate()
    slave.fmi2FreeInstance(handle)
    return best


def unit_table(simulation: Simulation, duration: float) -> list[tuple]:
    """Rows (unit, inputs, outputs, wall us per replayed step, CPU us per step, us per bare getReal)."""
    recorded = recorded_inputs(simulation, duration)
    rows = []
    for name in simulation.schedule.order:
        inputs, data = recorded[name]
        rows.append((name, len(inputs), len(simulation.fmus[name].outputs("Real")),
                     *unit_step_cost(simulation, name, inputs, data), bridge_cost(simulation, name)))
    return rows


# --------------------------------------------------------------------------- jsbsim reference
def jsbsim_b747(step: float, altitude_m: float, airspeed_ms: float) -> tuple[object, str]:
    """(JSBSim ``FGFDMExec`` of the B747 at ``step`` s, trimmed level at the given altitude and
    airspeed with flaps and gear down, engines running; its description)."""
    import jsbsim

    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    aircraft = "B747" if os.path.isdir(os.path.join(jsbsim.get_default_root_dir(), "aircraft", "B747")) \
        else "747"
    fdm.load_model(aircraft)
    fdm.set_dt(step)
    fdm["ic/h-sl-ft"] = altitude_m / FT
    fdm["ic/vc-kts"] = airspeed_ms / KT
    fdm["ic/gamma-deg"] = 0.0
    fdm["ic/psi-true-deg"] = 0.0
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    fdm["fcs/flap-cmd-norm"] = 1.0  # landing configuration like scenario 1: flaps, gear down
    fdm["gear/gear-cmd-norm"] = 1.0
    trimmed = "trimmed (simple trim, flaps and gear down)"
    try:
        fdm["simulation/do_simple_trim"] = 1
    except Exception:  # noqa: BLE001 - JSBSim raises when the trim does not converge
        trimmed = "untrimmed (trim did not converge)"
    return fdm, f"JSBSim {jsbsim.__version__} aircraft {aircraft}, {trimmed}, steps of {step} s"


# --------------------------------------------------------------------------- main
def main() -> None:
    print(describe())
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=90.0, help="simulated seconds (default 90)")
    parser.add_argument("--profile-duration", type=float, default=30.0,
                        help="simulated seconds of the profiled run (0: no profile)")
    parser.add_argument("--repeat", type=int, default=1, help="timed runs, best is reported")
    parser.add_argument("--units", action="store_true",
                        help="also replay each unit alone with its recorded inputs (us per step)")
    parser.add_argument("--blas-default", action="store_true",
                        help="leave the BLAS thread count at the library default (normally pinned to 1)")
    parser.add_argument("--use", action="append", default=[], metavar="UNIT=FMU",
                        help="fly this FMU for a unit (repeatable), e.g. an earlier build for a before/after")
    parser.add_argument("--no-build", action="store_true", help="use build/fmus as it is")
    add_record_option(parser)
    args = parser.parse_args()
    figures = Figures("closed_loop")

    from master.runner import Swap

    SWAPS.extend(Swap(unit, Path(path)) for unit, _, path in (item.partition("=") for item in args.use))
    if not args.no_build:
        build_all()
    t_setup = time.perf_counter()
    scenario, simulation, variant, trim_result, note = setup()
    print(f"scenario {scenario.name}: {args.duration:g} s at {scenario.step:g} s "
          f"({int(round(args.duration / scenario.step))} steps), MCAP logging on, aero variant '{variant}'")
    if note:
        print(note)
    print(f"trim ({time.perf_counter() - t_setup:.1f} s wall incl. load): "
          + ", ".join(f"{k} {v}" for k, v in trim_result.as_display().items()))
    for swap in SWAPS:
        print(f"using {swap.fmu} for {swap.component}")
    print(f"order: {' '.join(simulation.schedule.order)}; BLAS threads: "
          f"{'library default' if BLAS_DEFAULT else os.environ.get('OPENBLAS_NUM_THREADS')}")

    make = functools.partial(jsbsim_b747, scenario.step, scenario.initial["altitude"],
                             scenario.initial["airspeed"])
    reference = InterleavedReference(make, int(round(args.duration / scenario.step)))
    with tempfile.TemporaryDirectory(prefix="closed_loop_") as folder:
        log_dir = Path(folder)
        paired = paired_runs(simulation, args.duration, log_dir, max(1, args.repeat), reference)
        steps = int(round(args.duration / scenario.step))
        wall, cpu = min(paired["in_process"].runs)
        log_size = (log_dir / "closed_loop.mcap").stat().st_size
        rtf = args.duration / wall
        print(f"closed loop (engine {simulation.engine}): {wall:.2f} s wall for {args.duration:g} s "
              f"simulated ({wall / steps * 1e6:.0f} us per step, MCAP {log_size / 2**20:.1f} MiB), "
              f"real-time factor {rtf:.2f}")
        print(f"  process CPU time of that run {cpu:.2f} s: CPU-time real-time factor "
              f"{args.duration / cpu:.2f} (the wall figure includes waiting for a core on a shared machine)")
        fmi_wall, _ = min(paired["fmi"].runs)
        fmi_rtf = args.duration / fmi_wall
        print(f"the same through every FMU's FMI binary (engine fmi): {fmi_wall:.2f} s wall "
              f"({fmi_wall / steps * 1e6:.0f} us per step), real-time factor {fmi_rtf:.2f}")
        for engine, pairs in paired.items():
            print(f"  JSBSim ratio per run, engine {engine} (JSBSim's real-time factor inside the run / "
                  f"the run's): {', '.join(f'{r:.1f}' for r in pairs.ratios)}; median {pairs.ratio:.1f}")
        if args.profile_duration > 0:
            rows = profiled_run(simulation, args.profile_duration, log_dir)
            print(f"where the time goes (cProfile, {args.profile_duration:g} s simulated, cumulative "
                  f"us per step; the profiler itself inflates Python-heavy code by about 1.5-2x):")
            for label, us in rows:
                print(f"  {label:<52s} {us:8.1f}")

        if args.units:
            print(f"each unit alone, replaying its inputs recorded in the same {args.duration:g} s run "
                  "(setReal, [getReal], doStep, [getReal] through ctypes, best of 3):")
            print(f"  {'unit':<12s} {'in':>3s} {'out':>4s} {'wall us/step':>13s} {'CPU us/step':>12s} "
                  f"{'bare getReal us':>16s}")
            total = total_cpu = 0.0
            for name, n_in, n_out, us, cpu, bare in unit_table(simulation, args.duration):
                total += us
                total_cpu += cpu
                print(f"  {name:<12s} {n_in:3d} {n_out:4d} {us:13.1f} {cpu:12.1f} {bare:16.1f}")
                figures.add(f"unit_{name}_us", us, 1)
            print(f"  {'sum':<12s} {'':3s} {'':4s} {total:13.1f} {total_cpu:12.1f}")

    jsb_rtf, jsb_what = statistics.median(paired.jsbsim_rtfs), paired.jsbsim_what
    print(f"jsbsim reference: {jsb_what}, {SLICE_STEPS} steps after every {SLICE_EVERY} of each "
          f"closed-loop run, restarted every {args.duration:g} s simulated: real-time factor "
          f"{jsb_rtf:.0f} (median over the runs: {', '.join(f'{r:.0f}' for r in paired.jsbsim_rtfs)})")
    if not math.isfinite(rtf):
        raise SystemExit("no figure")
    figures.add("jsbsim_rtf", jsb_rtf, 0)
    figures.add("closed_loop_fmi_rtf", fmi_rtf)
    figures.add("jsbsim_ratio_fmi", paired["fmi"].ratio, 1)
    figures.add("jsbsim_ratio", paired["in_process"].ratio, 1)
    figures.add("closed_loop_rtf", rtf)
    figures.finish(record=not args.no_record)


if __name__ == "__main__":
    main()

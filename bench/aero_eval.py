"""Benchmark: microseconds per evaluation of the full aero build-up, core and through the FMU.

For every variant that is available: the median time of
``AeroModel.evaluate`` (core: build-up, axis transforms, CG term, forces and
moments), then of one FMU step through fmpy's FMU2Slave (setReal of all
inputs, doStep, getReal of all 84 Real outputs and getInteger of the flags, with
value references and ctypes arrays prepared once and the raw ctypes functions called, as the
master does).
The state moves along a stall trajectory (alpha 2..40 deg with rates and
deflections) so every lookup changes cell.

Two more core figures per variant: a scenario-1-like path (alpha 5..60 deg, small sideslip and
rates, flaps 20-30 deg, gear down, 100 m) and a cruise path (alpha 1..4 deg, Mach 0.8, flaps and
gear up, 10 km), in which flaps, gear and spoilers stay fixed as in a closed-loop run.

``--compiled`` times the core that ``upset build`` stages and bundles (compiled with Cython where a
compiler is present, ``build/stage/aero``) and its FMU; the line ``package:`` says which core ran.
``--package DIR`` times the cores of another copy of ``upset_aero`` (DIR holds the package
folder and, from the layout with the offline code beside it, ``upset_aero_build``: e.g. the
``fmus/aero`` folder of an older commit exported with ``git archive``) for before/after figures; the FMU
figures are then skipped unless ``--fmu FILE`` names an FMU to time (e.g. one built from that
export with ``upset.build.build_unit`` into another build folder). Machine load moves these
figures by up to 2x: for before/after, alternate the two runs a few times and compare the
fastest passes.

Figures (``key: value``, recorded in ``bench/results/aero_eval.json`` unless ``--no-record``):
``aero_fmu_us`` (FMU set+step+get median of the slowest variant on the stall path, when the FMU is
timed), then, last, ``aero_eval_us: <core median of the slowest variant on the stall path>``.
Run: ``.venv/bin/python bench/aero_eval.py [--calls N] [--compiled | --package DIR [--fmu FILE]]
[--no-record]``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: Where ``upset build`` stages (and, with a compiler, compiles) the aero core it bundles.
STAGED_CORE = ROOT / "build" / "stage" / "aero"
_PACKAGE = sys.argv[sys.argv.index("--package") + 1] if "--package" in sys.argv[:-1] else None
if "--compiled" in sys.argv:   # the core of the Aero.fmu this build makes, offline code from the source
    _PACKAGE = str(STAGED_CORE)
    sys.path[:0] = [str(ROOT)]
    from upset.build import UnitSource, build_unit

    build_unit(UnitSource("aero", ROOT / "fmus" / "aero"))
    for _name in [n for n in sys.modules if n.startswith(("upset_aero", "upset_common"))]:
        del sys.modules[_name]   # the build imported the source core; time the staged one
sys.path[:0] = [str(ROOT), _PACKAGE or str(ROOT / "fmus" / "aero"), str(ROOT / "fmus" / "aero"),
                str(ROOT / "fmus" / "common")]

from machine import describe  # noqa: E402
from recording import Figures, add_record_option  # noqa: E402

from upset.build import COMMON_NAME, UnitSource, build_unit, default_data_dir  # noqa: E402

try:
    from upset_aero_build.bundle import prebuild  # noqa: E402
except ImportError:   # a --package export from before the offline code moved out of the core
    from upset_aero.bundle import prebuild  # noqa: E402
from upset_aero.model import VARIANTS, AeroModel, AeroModelError  # noqa: E402
from upset_aero.state import AeroState  # noqa: E402

R = math.radians


def trajectory(n: int) -> list[dict[str, float]]:
    """Input sets along a stall-like path (SI, ICD names)."""
    points = []
    for k in range(n):
        s = k / max(n - 1, 1)
        points.append({
            "alpha": R(2 + 38 * s), "beta": R(8 * math.sin(7 * s)), "V_tas": 120 - 50 * s,
            "p": 0.1 * math.sin(11 * s), "q": 0.05 * math.cos(5 * s), "r": 0.08 * math.sin(3 * s),
            "alpha_dot": 0.02, "beta_dot": -0.01, "rho": 0.9, "speed_of_sound": 330.0, "altitude": 3000.0,
            "nz": 1.0 + 0.3 * s, "elevator": R(-15 * s), "stabilizer": R(-2.0),
            "aileron_left_inboard": R(10 * math.sin(9 * s)),
            "aileron_right_inboard": R(-10 * math.sin(9 * s)),
            "aileron_left_outboard": 0.0, "aileron_right_outboard": 0.0, "rudder": R(5 * math.sin(4 * s)),
            "flaps": 0.0, "gear": 0.0,
            **{f"spoiler_{i}": (R(10 * max(0.0, math.sin(9 * s))) if i >= 8 else 0.0) for i in range(1, 13)},
        })
    return points


def scenario_path(n: int) -> list[dict[str, float]]:
    """Scenario-1-like states: deep stall entry at low height, flaps 20 then 30, gear down."""
    points = trajectory(n)
    for k, x in enumerate(points):
        s = k / max(n - 1, 1)
        x.update(alpha=R(5 + 55 * s), beta=R(2 * math.sin(9 * s)), V_tas=80 - 25 * s,
                 p=0.03 * math.sin(13 * s), q=0.02 * math.cos(7 * s), r=0.02 * math.sin(5 * s),
                 rho=1.2, speed_of_sound=339.0, altitude=300.0 - 100 * s, elevator=R(-10 * s),
                 flaps=R(20.0 if s < 0.5 else 30.0), gear=1.0,
                 **{f"spoiler_{i}": 0.0 for i in range(1, 13)})
    return points


def cruise_path(n: int) -> list[dict[str, float]]:
    """Cruise states: Mach 0.8 at 10 km, small alpha, flaps and gear up."""
    points = trajectory(n)
    for k, x in enumerate(points):
        s = k / max(n - 1, 1)
        x.update(alpha=R(1 + 3 * s), beta=R(0.5 * math.sin(9 * s)), V_tas=240 + 5 * math.sin(3 * s),
                 p=0.01 * math.sin(13 * s), q=0.005 * math.cos(7 * s), r=0.01 * math.sin(5 * s),
                 rho=0.41, speed_of_sound=299.5, altitude=10000.0, elevator=R(-1 + math.sin(5 * s)),
                 aileron_left_inboard=R(math.sin(9 * s)), aileron_right_inboard=R(-math.sin(9 * s)),
                 rudder=0.0, flaps=0.0, gear=0.0, **{f"spoiler_{i}": 0.0 for i in range(1, 13)})
    return points


def to_state(x: dict[str, float]) -> AeroState:
    return AeroState(alpha=x["alpha"], beta=x["beta"], V_tas=x["V_tas"], p=x["p"], q=x["q"], r=x["r"],
                     alpha_dot=x["alpha_dot"], beta_dot=x["beta_dot"], rho=x["rho"],
                     mach=x["V_tas"] / x["speed_of_sound"], altitude=x["altitude"], nz=x["nz"],
                     elevator=x["elevator"], stabilizer=x["stabilizer"],
                     aileron_left_inboard=x["aileron_left_inboard"],
                     aileron_left_outboard=x["aileron_left_outboard"],
                     aileron_right_inboard=x["aileron_right_inboard"],
                     aileron_right_outboard=x["aileron_right_outboard"],
                     spoilers=tuple(x[f"spoiler_{i}"] for i in range(1, 13)), rudder=x["rudder"],
                     flaps=x["flaps"], gear=x["gear"])


def which_core() -> str:
    """The shared package's report of the aero core imported (upset_common.compiled; a --package
    without one: pure Python)."""
    module = next((module for name, module in sys.modules.items() if name.endswith(".compiled")
                   and COMMON_NAME.fullmatch(name.rpartition(".")[0])), None)
    if module is None:
        return "upset_aero: pure-Python core"
    return module.core_report("upset_aero")


BEST: dict[str, float] = {}  # fastest pass per measurement (machine-load indicator)


def median_us(call, items, repeats: int, label: str = "") -> float:
    """Median over `repeats` passes of the mean time per item [us] (fastest pass kept in BEST)."""
    per_pass = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for item in items:
            call(item)
        per_pass.append((time.perf_counter() - t0) / len(items) * 1e6)
    BEST[label] = min(per_pass)
    return statistics.median(per_pass)


def bench_core(variant: str, data_dir: Path, points, repeats: int, label: str = "") -> float | None:
    try:
        model = AeroModel(variant, data_dir)
    except AeroModelError as error:
        print(f"{variant:22s} core: not available ({error})")
        return None
    states = [to_state(x) for x in points]
    for st in states[:20]:
        model.evaluate(st)
    return median_us(model.evaluate, states, repeats, f"core {variant}" + (f" {label}" if label else ""))


def bench_fmu(fmu_path: Path, variant: str, points, repeats: int) -> float:
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    # master.instances: its atexit hook releases pythonfmu's interpreter states; own_bundled_modules
    # has the FMU import its own upset_aero, not the copy this process timed as the core
    from master.instances import own_bundled_modules

    md = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    names = list(points[0])
    in_vrs = [vr[n] for n in names]
    out_vrs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    flag_vr = [vr["out_of_database"]]
    unzipped = extract(str(fmu_path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    with own_bundled_modules(unzipped):
        fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.setString([vr["variant"]], [variant])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    # as the master's fast path: value references and value arrays prepared once (ctypes)
    from ctypes import c_double, c_int, c_uint

    n_in, n_out = len(in_vrs), len(out_vrs)
    in_vr_arr = (c_uint * n_in)(*in_vrs)
    out_vr_arr = (c_uint * n_out)(*out_vrs)
    flag_vr_arr = (c_uint * 1)(*flag_vr)
    rows = [(c_double * n_in)(*[x[n] for n in names]) for x in points]
    out_arr = (c_double * n_out)()
    flag_arr = (c_int * 1)()
    component = fmu.component
    # the raw ctypes functions, as the master calls them (fmpy's logging wrappers left out)
    functions = fmu._functions
    set_real, get_real, get_integer, do_step = (functions["fmi2SetReal"], functions["fmi2GetReal"],
                                                functions["fmi2GetInteger"], functions["fmi2DoStep"])
    clock = [0.0]

    def step(values):
        status = set_real(component, in_vr_arr, n_in, values)
        status |= do_step(component, clock[0], 0.01, 1)
        clock[0] += 0.01
        status |= get_real(component, out_vr_arr, n_out, out_arr)
        status |= get_integer(component, flag_vr_arr, 1, flag_arr)
        if status:
            raise RuntimeError(f"aero FMU ({variant}): an FMI call returned status {status}")

    try:
        return median_us(step, rows, repeats, f"fmu {variant}")
    finally:
        fmu.terminate()
        # the instance freed, its library kept loaded, as the master does (fmpy's freeInstance()
        # also unloads the library, which pythonfmu does not survive: docs/third_party_tools.md)
        fmu.fmi2FreeInstance(fmu.component)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=400, help="states per pass")
    parser.add_argument("--repeats", type=int, default=15, help="passes (median)")
    parser.add_argument("--package", help="folder holding another upset_aero to time (cores only)")
    parser.add_argument("--fmu", help="FMU file to time instead of building the current aero unit")
    parser.add_argument("--compiled", action="store_true",
                        help="time the core upset build bundles (compiled where it can) and its FMU")
    add_record_option(parser)
    args = parser.parse_args(argv)
    points = trajectory(args.calls)
    others = {"scenario1": scenario_path(args.calls), "cruise": cruise_path(args.calls)}
    import upset_aero

    print(f"package: {Path(upset_aero.__file__).parent}  ({which_core()})")
    with tempfile.TemporaryDirectory() as tmp:
        data_dir = prebuild(default_data_dir(), Path(tmp))[0]
        core = {v: bench_core(v, data_dir, points, args.repeats) for v in VARIANTS}
        more = {(v, k): bench_core(v, data_dir, pts, args.repeats, label=k)
                for v in VARIANTS if core[v] is not None for k, pts in others.items()}
    available = {v: t for v, t in core.items() if t is not None}
    if args.fmu:
        fmu_path = Path(args.fmu)
    else:
        fmu_path = (None if args.package and not args.compiled
                    else build_unit(UnitSource("aero", ROOT / "fmus" / "aero")))
    fmu_times: dict[str, float] = {}
    for variant, t_core in available.items():
        extra = "   ".join(f"{k}: {more[(variant, k)]:6.1f} ({BEST[f'core {variant} {k}']:.1f})"
                           for k in others)
        if fmu_path is None:
            print(f"{variant:22s} core: {t_core:8.1f} us/call (fastest pass {BEST[f'core {variant}']:.1f})"
                  f"   {extra}")
            continue
        t_fmu = fmu_times[variant] = bench_fmu(fmu_path, variant, points, max(3, args.repeats // 3))
        print(f"{variant:22s} core: {t_core:8.1f} us/call   FMU set+step+get: {t_fmu:8.1f} us/step   "
              f"(fastest pass: {BEST[f'core {variant}']:.1f} / {BEST[f'fmu {variant}']:.1f})   "
              f"core {extra} us/call")

    print(describe())
    figures = Figures("aero_eval")
    if fmu_times:
        figures.add("aero_fmu_us", max(fmu_times.values()), 1)
    figures.add("aero_eval_us", max(available.values()), 1)
    figures.finish(record=not args.no_record)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

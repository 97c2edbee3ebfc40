"""Median cost of one Mda FMU communication step through fmpy (set inputs, do_step, get outputs).

The FMU is built (if its sources changed) and stepped at 100 Hz with a mild manoeuvre (sinusoidal
specific force and rates that keep the limiter off, the normal case), one fmi2SetReal of the nine
inputs, one fmi2DoStep, one fmi2GetReal of the 23 Real outputs and one fmi2GetInteger of
``limiting_active`` per step, each step timed on its own, in a fresh interpreter (an FMU's core
package has the same name as the core timed here, and Python imports a package once). Also prints
the median of the core step alone, the core the FMU carries (compiled where ``upset build``
compiled it), and of a step while the limiter acts (bisection). Last line: ``mda_step_us:
<median>``, recorded in ``bench/results/mda_step.json`` unless ``--no-record``.
Run: ``.venv/bin/python bench/mda_step.py [--no-record]``.
"""

from __future__ import annotations

import argparse
import math
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "bench")]  # run as a script

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402
from machine import describe  # noqa: E402
from recording import Figures, add_record_option  # noqa: E402

from upset.build import DEFAULT_BUILD_DIR, UnitSource, build_unit  # noqa: E402

G = 9.80665
H = 0.01
STEPS = 20000
WARMUP = 500
INPUTS = ("fx_pilot", "fy_pilot", "fz_pilot", "p", "q", "r", "phi", "theta", "psi")


def manoeuvre(k: int, amplitude: float = 1.0) -> list[float]:
    """Inputs at step k: smooth specific force and rates, attitude following."""
    t = k * H
    a = amplitude
    return [a * 1.5 * math.sin(0.7 * t), a * 0.8 * math.sin(1.1 * t), -G + a * 2.0 * math.sin(0.5 * t),
            a * 0.1 * math.sin(0.9 * t), a * 0.05 * math.sin(0.6 * t), a * 0.03 * math.sin(0.4 * t),
            0.2 * math.sin(0.2 * t), 0.05 * math.sin(0.3 * t), 0.01 * t]


def time_fmu(fmu_path: Path) -> float:
    md = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    folder = tempfile.mkdtemp(prefix="mda_bench_")
    try:
        extract(str(fmu_path), unzipdir=folder)
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName="mda_bench")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        in_vrs = [vr[n] for n in INPUTS]
        out_vrs = [v.valueReference for v in md.modelVariables
                   if v.causality == "output" and v.type == "Real"]
        int_vrs = [vr["limiting_active"]]
        inputs = [manoeuvre(k) for k in range(STEPS + WARMUP)]
        durations = []
        clock = time.perf_counter_ns
        t = 0.0
        for k, values in enumerate(inputs):
            start = clock()
            fmu.setReal(in_vrs, values)
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            fmu.getReal(out_vrs)
            fmu.getInteger(int_vrs)
            end = clock()
            t += H
            if k >= WARMUP:
                durations.append(end - start)
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return statistics.median(durations) / 1000.0


def fmu_core(fmu_path: Path, folder: Path):
    """The FMU's own ``upset_mda.washout`` (extracted into ``folder``) and whether it is compiled."""
    extract(str(fmu_path), unzipdir=str(folder))
    sys.path.insert(0, str(folder / "resources"))
    import upset_mda.washout as washout

    return washout, not washout.__file__.endswith(".py")


def time_core(washout, amplitude: float) -> tuple[float, float]:
    """Median core step [us] and the fraction of steps with the limiter acting."""
    mda = washout.MotionDriveAlgorithm("cw2_like")
    durations = []
    limited = 0
    clock = time.perf_counter_ns
    for k in range(STEPS):
        values = manoeuvre(k, amplitude)
        start = clock()
        mda.step(H, *values)
        durations.append(clock() - start)
        limited += mda.limiting_active > 0
    return statistics.median(durations) / 1000.0, limited / STEPS


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_record_option(parser)
    parser.add_argument("--fmu-only", metavar="FMU", help="print the median FMU step of FMU [us] and exit")
    args = parser.parse_args(argv)
    if args.fmu_only:
        print(time_fmu(Path(args.fmu_only)))
        return
    print(describe())
    fmu_path = build_unit(UnitSource("mda", ROOT / "fmus" / "mda"), DEFAULT_BUILD_DIR)
    done = subprocess.run([sys.executable, __file__, "--fmu-only", str(fmu_path)], capture_output=True,
                          text=True, check=True)
    fmu_us = float(done.stdout.split()[-1])
    folder = Path(tempfile.mkdtemp(prefix="mda_core_"))
    try:
        washout, compiled = fmu_core(fmu_path, folder)
        core_us, core_limited = time_core(washout, 1.0)
        hard_us, hard_limited = time_core(washout, 6.0)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    kind = "compiled" if compiled else "pure-Python"
    print(f"{kind} core step (mild manoeuvre, limiter active {core_limited:.0%} of steps): {core_us:.1f} us")
    print(f"{kind} core step (6x manoeuvre, limiter active {hard_limited:.0%} of steps): {hard_us:.1f} us")
    print(f"FMU step through fmpy (set 9 inputs, do_step, get 23 Real + 1 Integer): {fmu_us:.1f} us")
    figures = Figures("mda_step")
    figures.add("mda_step_us", fmu_us, 1)
    figures.finish(record=not args.no_record)


if __name__ == "__main__":
    main()

"""The compiled controls core gives bit-identical outputs to its pure-Python source.

``upset build`` compiles the controls' step (fmus/controls/upset_controls_build/compile_core.py:
fcs, schedules and actuators, which call each other as C functions); the compiled code keeps the
source's order of operations, so the tolerance is zero, compared bit for bit (``float.hex``). One
input sequence drives both FMUs through fmpy under each failure of the unit: the column, wheel,
pedal, trim and speed brake move, the flap lever runs the traverse both ways, the gear cycles and
the airspeed crosses the trim-rate schedule's breaks.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from compiled_pair import compiled_unit_fmu, missing_extension_modules, pure_unit_fmu, run_probe

DEG = 3.141592653589793 / 180
#: parameter sets, one flight each: no failure, and each failure of the unit
CASES: dict[str, dict[str, object]] = {
    "unfailed": {"init_flaps": 10 * DEG, "init_gear": 1.0},
    "elevator jam": {"jam_surface": "elevator", "jam_time": 1.0, "jam_value": 5 * DEG},
    "rudder jam where it is": {"jam_surface": "rudder", "jam_time": 2.0, "jam_hold_current": True},
    "aileron jam": {"jam_surface": "aileron", "jam_time": 0.5, "jam_value": 7 * DEG},
    "stabilizer jam": {"jam_surface": "stabilizer", "jam_time": 1.5, "jam_value": -2 * DEG},
    "rudder hardover": {"rudder_hardover_time": 1.0},
    "stabilizer runaway and cutout": {"stab_runaway_time": 1.0, "stab_runaway_end_time": 3.0,
                                      "stab_runaway_direction": -1},
}
#: per case, every Real output (float.hex) and failure_active after each 10 ms step of 5 s
PROBE = r"""
import json, math, sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path, cases = sys.argv[1], json.loads(sys.argv[2])
md = read_model_description(path)
variables = {v.name: v for v in md.modelVariables}
inputs = ["column", "wheel", "pedal", "stab_trim_cmd", "speedbrake_handle", "flap_lever", "gear_lever",
          "V_tas", "rho"]
reals = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
# one library for every case's instance: fmpy's freeInstance would also unload the library each time
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="probe")
out = {}
for case, start in cases.items():
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    for name, value in start.items():
        v = variables[name]
        {"Real": fmu.setReal, "Integer": fmu.setInteger, "Boolean": fmu.setBoolean,
         "String": fmu.setString}[v.type]([v.valueReference], [value])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    rows, h = [], 0.01
    for k in range(500):
        t = k * h
        u = [0.9 * math.sin(1.7 * t), 0.8 * math.sin(2.3 * t) if (k // 37) % 3 else 0.0,
             0.7 * math.sin(0.9 * t), math.sin(1.3 * t), min(1.0, max(0.0, 0.5 + 0.7 * math.sin(0.7 * t))),
             20 * math.pi / 180 if 0.5 < t < 3.0 else 0.0, 1.0 if 1.0 < t < 3.0 else 0.0,
             60.0 + 40.0 * t, 1.1 - 0.05 * t]
        fmu.setReal([variables[n].valueReference for n in inputs], u)
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        rows.append([x.hex() for x in fmu.getReal([variables[n].valueReference for n in reals])]
                    + fmu.getInteger([variables["failure_active"].valueReference]))
    fmu.terminate()
    fmu.fmi2FreeInstance(fmu.component)
    out[case] = rows
fmu.freeLibrary()
print(json.dumps({"names": reals, "cases": out}))
"""


def probe(fmu: Path) -> dict:
    return run_probe(PROBE, str(fmu), json.dumps(CASES))


@pytest.fixture(scope="module")
def compiled_fmu(built_fmus) -> Path:
    return compiled_unit_fmu(built_fmus, "controls")


@pytest.fixture(scope="module")
def pure_fmu(tmp_path_factory) -> Path:
    return pure_unit_fmu(tmp_path_factory, "controls")


def test_the_compiled_controls_fmu_carries_the_hot_modules_as_extension_modules(compiled_fmu):
    assert missing_extension_modules(compiled_fmu, "controls") == []


def test_compiled_and_pure_controls_give_bit_identical_outputs_under_every_failure(compiled_fmu, pure_fmu):
    compiled, pure = probe(compiled_fmu), probe(pure_fmu)
    assert compiled["names"] == pure["names"]
    for case in CASES:
        assert compiled["cases"][case] == pure["cases"][case], case
    unfailed = compiled["cases"]["unfailed"]
    moving = [n for i, n in enumerate(compiled["names"]) if len({row[i] for row in unfailed}) > 50]
    assert {"elevator", "stabilizer", "flaps", "gear", "rudder", "spoiler_1", "spoiler_12"} <= set(moving)
    masks = {case: {row[-1] for row in rows} for case, rows in compiled["cases"].items()}
    assert masks["elevator jam"] == {0, 1} and masks["rudder hardover"] == {0, 2}
    assert masks["stabilizer runaway and cutout"] == {0, 4}

"""The compiled mda core gives bit-identical outputs to its pure-Python source.

``upset build`` compiles the washout step, the filter chains, the inverse kinematics and the soft
limiter (fmus/mda/upset_mda_build/compile_core.py); the compiled code keeps the source's order of
operations, so the tolerance is zero. One input sequence drives both FMUs through fmpy: a
manoeuvre strong enough to make the limiter scale the pose (bisection, anti-windup) part of the
time, and a change of the communication step (re-discretised filters).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from compiled_pair import compiled_unit_fmu, missing_extension_modules, pure_unit_fmu, run_probe

#: every Real output and ``limiting_active`` after each step of the FMU stepped through fmpy: 2 s at
#: 100 Hz, then 1 s at 50 Hz (one instance, so the second part continues from the first's state)
PROBE = r"""
import json, math, sys
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path = sys.argv[1]
md = read_model_description(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
inputs = ["fx_pilot", "fy_pilot", "fz_pilot", "p", "q", "r", "phi", "theta", "psi"]
reals = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
lines = []
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="probe")
fmu.instantiate(loggingOn=True, callbacks=None)
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
rows, t, g = [], 0.0, 9.80665
for k in range(250):
    h = 0.01 if k < 200 else 0.02
    u = [9.0 * math.sin(2.0 * t), 6.0 * math.sin(2.6 * t), -g + 12.0 * math.sin(1.5 * t),
         0.9 * math.sin(1.8 * t), 0.6 * math.sin(1.2 * t), 0.45 * math.sin(0.8 * t), 0.1, 0.2, 0.3]
    fmu.setReal([vr[n] for n in inputs], u)
    fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    t += h
    rows.append(fmu.getReal([vr[n] for n in reals]) + fmu.getInteger([vr["limiting_active"]]))
fmu.terminate()
fmu.freeInstance()
print(json.dumps({"names": reals + ["limiting_active"], "rows": rows}))
"""


def probe(fmu: Path) -> dict:
    return run_probe(PROBE, str(fmu))


@pytest.fixture(scope="module")
def compiled_fmu(built_fmus) -> Path:
    return compiled_unit_fmu(built_fmus, "mda")


@pytest.fixture(scope="module")
def pure_fmu(tmp_path_factory) -> Path:
    return pure_unit_fmu(tmp_path_factory, "mda")


def test_the_compiled_mda_fmu_carries_the_hot_modules_as_extension_modules(compiled_fmu):
    assert missing_extension_modules(compiled_fmu, "mda") == []


def test_compiled_and_pure_mda_give_bit_identical_outputs(compiled_fmu, pure_fmu):
    compiled, pure = probe(compiled_fmu), probe(pure_fmu)
    assert compiled["names"] == pure["names"]
    assert compiled["rows"] == pure["rows"]
    active = [row[-1] for row in compiled["rows"]]
    assert 0 < sum(1 for a in active if a) < len(active), "the limiter must act part of the time"
    moving = [n for i, n in enumerate(compiled["names"]) if len({row[i] for row in compiled["rows"]}) > 1]
    assert len(moving) >= 20, moving

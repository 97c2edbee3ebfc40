"""The compiled pilot core gives bit-identical outputs to its pure-Python source.

``upset build`` compiles the pilot's step (fmus/pilot/upset_pilot_build/compile_core.py); the
compiled code keeps the source's order of operations, so the tolerance is zero. One flight drives
both FMUs through fmpy: the airplane rolls past the bank limit and pitches nose low, so the pilot
recognises the upset, reacts and flies the roll-to-level and pull-out phases.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from compiled_pair import compiled_unit_fmu, missing_extension_modules, pure_unit_fmu, run_probe

#: the parameters of the flight: a short reaction delay
START = {"reaction_delay": 0.5}
#: every Real and Integer output after each 10 ms step of the FMU stepped through fmpy (8 s)
PROBE = r"""
import json, math, sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path, start = sys.argv[1], json.loads(sys.argv[2])
md = read_model_description(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
inputs = ["alpha", "beta", "V_tas", "p", "q", "r", "phi", "theta", "psi", "gamma", "nz", "altitude",
          "vel_down", "stabilizer", "rho"]
reals = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
integers = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Integer"]
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="probe")
fmu.instantiate()
fmu.setupExperiment(startTime=0.0)
for name, value in start.items():
    if isinstance(value, int):
        fmu.setInteger([vr[name]], [value])
    else:
        fmu.setReal([vr[name]], [value])
fmu.enterInitializationMode()
fmu.exitInitializationMode()
rows, h = [], 0.01
for k in range(800):
    t = k * h
    bank = 1.2 * math.sin(0.5 * t)
    u = [0.08 + 0.03 * math.sin(1.3 * t), 0.02 * math.sin(0.9 * t), 150.0 + 5.0 * math.sin(0.3 * t),
         0.6 * math.cos(0.5 * t), 0.05 * math.sin(0.8 * t), 0.03 * math.sin(0.4 * t), bank,
         -0.3 * math.sin(0.4 * t), 0.1 * t, -0.25 * math.sin(0.4 * t), 1.0 + 0.4 * math.sin(0.7 * t),
         3000.0 - 50.0 * t, 40.0 * math.sin(0.4 * t), -0.02, 0.9]
    fmu.setReal([vr[n] for n in inputs], u)
    fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    rows.append(fmu.getReal([vr[n] for n in reals]) + fmu.getInteger([vr[n] for n in integers]))
fmu.terminate()
fmu.freeInstance()
print(json.dumps({"names": reals + integers, "rows": rows}))
"""


def probe(fmu: Path) -> dict:
    return run_probe(PROBE, str(fmu), json.dumps(START))


@pytest.fixture(scope="module")
def compiled_fmu(built_fmus) -> Path:
    return compiled_unit_fmu(built_fmus, "pilot")


@pytest.fixture(scope="module")
def pure_fmu(tmp_path_factory) -> Path:
    return pure_unit_fmu(tmp_path_factory, "pilot")


def test_the_compiled_pilot_fmu_carries_the_hot_modules_as_extension_modules(compiled_fmu):
    assert missing_extension_modules(compiled_fmu, "pilot") == []


def test_compiled_and_pure_pilot_give_bit_identical_outputs(compiled_fmu, pure_fmu):
    compiled, pure = probe(compiled_fmu), probe(pure_fmu)
    assert compiled["names"] == pure["names"]
    assert compiled["rows"] == pure["rows"]
    columns = {n: [row[i] for row in compiled["rows"]] for i, n in enumerate(compiled["names"])}
    assert len(set(columns["phase"])) >= 3, "the pilot must recognise, react and recover"
    for name in ("column", "wheel", "pedal"):
        assert len(set(columns[name])) > 100, f"{name} hardly moves"

"""The compiled atmosphere core gives bit-identical outputs to its pure-Python source.

``upset build`` compiles the evaluation at a position
(fmus/atmosphere/upset_atmosphere_build/compile_core.py); the compiled code keeps the source's order
of operations (the turbulence's products are fixed-order loops in both), so the tolerance is zero.
Each flight drives both FMUs through fmpy with a changing attitude and airspeed: a descent through a
sheared steady wind, moderate Dryden turbulence and a microburst in the 1000-2000 ft blend; a climb
in severe von Karman turbulence from the low-altitude band into the blend; von Karman turbulence of
an explicit sigma, mirrored and scaled, at high altitude.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from compiled_pair import compiled_unit_fmu, missing_extension_modules, pure_unit_fmu, run_probe

#: per flight: its parameters and its (pos_down at t = 0 [m], pos_down rate [m/s])
FLIGHTS = {
    "dryden-blend-microburst": (
        {"wind_speed": 12.0, "wind_from": 0.7, "wind_shear_model": 1, "turbulence_model": 1,
         "turbulence_intensity": 2, "seed": 11, "microburst_enabled": 1, "microburst_north": 1500.0,
         "microburst_east": 200.0}, (-600.0, 30.0)),
    "von-karman-low-to-blend": (
        {"wind_speed": 8.0, "wind_shear_model": 2, "turbulence_model": 2, "turbulence_intensity": 3,
         "seed": 3}, (-250.0, -40.0)),
    "von-karman-high-sigma": (
        {"turbulence_model": 2, "turbulence_sigma": 2.5, "turbulence_direction": -1,
         "turbulence_scale": 0.7, "seed": 29, "turbulence_axes": 1, "wind_speed": 5.0}, (-3000.0, 5.0)),
}
#: every Real output and ``out_of_range`` after each 10 ms step of the FMU stepped through fmpy (3 s)
PROBE = r"""
import json, math, sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path, start, (down0, rate) = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
md = read_model_description(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
inputs = ["pos_north", "pos_east", "pos_down", "phi", "theta", "psi", "V_tas"]
reals = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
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
for k in range(300):
    t = k * h
    u = [1000.0 + 400.0 * t, 150.0 + 20.0 * t, down0 + rate * t, 0.3 * math.sin(2.0 * t),
         0.1 * math.cos(1.5 * t), 0.2 + 0.05 * t, 130.0 - 2.0 * t]
    fmu.setReal([vr[n] for n in inputs], u)
    rows.append(fmu.getReal([vr[n] for n in reals]) + fmu.getInteger([vr["out_of_range"]]))
    fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
fmu.terminate()
fmu.freeInstance()
print(json.dumps({"names": reals + ["out_of_range"], "rows": rows}))
"""


def probe(fmu: Path, flight: str) -> dict:
    start, descent = FLIGHTS[flight]
    return run_probe(PROBE, str(fmu), json.dumps(start), json.dumps(descent))


@pytest.fixture(scope="module")
def compiled_fmu(built_fmus) -> Path:
    return compiled_unit_fmu(built_fmus, "atmosphere")


@pytest.fixture(scope="module")
def pure_fmu(tmp_path_factory) -> Path:
    return pure_unit_fmu(tmp_path_factory, "atmosphere")


def test_the_compiled_atmosphere_fmu_carries_the_hot_modules_as_extension_modules(compiled_fmu):
    assert missing_extension_modules(compiled_fmu, "atmosphere") == []


#: per flight, outputs that must move (the flight exercises them)
MOVING = {"dryden-blend-microburst": ("wind_turb_north", "wind_mb_down", "wind_steady_north", "gust_p", "rho",
                                      "wind_w"),
          "von-karman-low-to-blend": ("wind_turb_north", "wind_turb_east", "wind_turb_down", "gust_p",
                                      "gust_q", "gust_r"),
          "von-karman-high-sigma": ("wind_turb_north", "wind_turb_east", "wind_turb_down", "gust_p",
                                    "gust_q", "gust_r")}


@pytest.mark.parametrize("flight", list(FLIGHTS))
def test_compiled_and_pure_atmosphere_give_bit_identical_outputs(compiled_fmu, pure_fmu, flight):
    compiled, pure = probe(compiled_fmu, flight), probe(pure_fmu, flight)
    assert compiled["names"] == pure["names"]
    assert compiled["rows"] == pure["rows"]
    columns = {n: [row[i] for row in compiled["rows"]] for i, n in enumerate(compiled["names"])}
    for name in MOVING[flight]:
        assert len(set(columns[name])) > 100, f"{name} hardly moves"

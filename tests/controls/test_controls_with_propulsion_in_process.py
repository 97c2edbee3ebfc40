"""Controls and Propulsion FMUs instantiated together in one process (pythonfmu shares sys.path)."""

from __future__ import annotations

import math
import shutil

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

DEG = math.pi / 180


def _open(path, instance):
    md = read_model_description(str(path))
    unzipped = extract(str(path))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=instance)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    return slave, refs, unzipped


def test_controls_and_propulsion_run_side_by_side(build_fmu):
    controls, c_refs, c_dir = _open(build_fmu("controls"), "controls")
    propulsion, p_refs, p_dir = _open(build_fmu("propulsion"), "propulsion")
    try:
        controls.setReal([c_refs["column"], c_refs["pedal"]], [1.0, -1.0])
        propulsion.setReal([p_refs[f"throttle_{n}"] for n in range(1, 5)], [1.0] * 4)
        propulsion.setReal([p_refs["V_tas"], p_refs["rho"], p_refs["speed_of_sound"]],
                           [0.0, 1.225, 340.294])           # sea-level static
        for slave in (controls, propulsion):
            slave.enterInitializationMode()
            slave.exitInitializationMode()
        for k in range(20):
            controls.doStep(k * 0.05, 0.05)
            propulsion.doStep(k * 0.05, 0.05)
        elevator, rudder = controls.getReal([c_refs["elevator"], c_refs["rudder"]])
        (thrust,) = propulsion.getReal([p_refs["thrust_1"]])
        assert elevator == pytest.approx(-23 * DEG)
        assert rudder == pytest.approx(25 * DEG)
        assert thrust == pytest.approx(45500 * 4.4482216152605, rel=1e-4)
    finally:
        for slave in (controls, propulsion):
            slave.terminate()
            slave.freeInstance()
        shutil.rmtree(c_dir, ignore_errors=True)
        shutil.rmtree(p_dir, ignore_errors=True)

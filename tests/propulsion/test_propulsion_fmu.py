"""Propulsion FMU through fmpy: validation, rated thrust, spool lag, engine out, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

LBF = 4.4482216152605
FT = 0.3048
RATED = 45500 * LBF
#: Sea-level static ISA (the FMU's defaults are the CR-2144 FC2 approach, upset_common.signals).
STATIC = {"V_tas": 0.0, "rho": 1.225, "speed_of_sound": 340.294}


@pytest.fixture(scope="module")
def propulsion_fmu(build_fmu):
    return build_fmu("propulsion")


def _text(message) -> str:
    return message.decode() if isinstance(message, bytes) else str(message)


def _throttle_input(times, values, names=("throttle_1", "throttle_2", "throttle_3", "throttle_4")):
    dtype = [("time", float)] + [(n, float) for n in names]
    return np.array([(t, *([v] * len(names))) for t, v in zip(times, values)], dtype=dtype)


def test_propulsion_fmu_passes_fmpy_validation(propulsion_fmu):
    assert validate_fmu(str(propulsion_fmu)) == []


def test_propulsion_outputs_have_no_direct_feedthrough(propulsion_fmu):
    md = read_model_description(str(propulsion_fmu))
    assert md.outputs and all(not out.dependencies for out in md.outputs)
    names = {v.name for v in md.modelVariables}
    expected = {f"throttle_{n}" for n in range(1, 5)} | {f"thrust_{n}" for n in range(1, 5)}
    expected |= {"V_tas", "rho", "speed_of_sound", "fx", "fy", "fz", "mx", "my", "mz", "rated_thrust",
                 "spool_time_constant", "engine_failed_1", "engine_x_1", "engine_z_4"}
    assert expected <= names


def test_propulsion_fmu_sea_level_static_full_throttle_is_rated(propulsion_fmu):
    result = simulate_fmu(str(propulsion_fmu), stop_time=2.0, step_size=0.1,
                          start_values={**STATIC, **{f"throttle_{n}": 1.0 for n in range(1, 5)}})
    assert result["thrust_1"][-1] == pytest.approx(RATED, rel=1e-4)
    assert result["fx"][-1] == pytest.approx(4 * RATED * math.cos(math.radians(2.5)), rel=1e-4)
    assert result["my"][-1] > 0


def test_propulsion_fmu_spool_lag_63_percent_at_tau(propulsion_fmu):
    tau = 3.0
    signal = _throttle_input([0.0, 0.999, 1.0, 20.0], [0.0, 0.0, 1.0, 1.0])
    result = simulate_fmu(str(propulsion_fmu), stop_time=1.0 + tau, step_size=0.05, output_interval=0.05,
                          start_values={**STATIC, "spool_time_constant": tau}, input=signal)
    idle = result["thrust_1"][0] / RATED
    at_tau = result["thrust_1"][np.argmin(abs(result["time"] - (1.0 + tau)))] / RATED
    assert (at_tau - idle) / (1 - idle) == pytest.approx(1 - math.exp(-1), rel=1e-3)


def test_propulsion_fmu_left_outboard_out_yaws_left(propulsion_fmu):
    result = simulate_fmu(str(propulsion_fmu), stop_time=0.5, step_size=0.1,
                          start_values={**STATIC, **{f"throttle_{n}": 1.0 for n in range(1, 5)},
                                        "engine_failed_1": 1})
    assert result["thrust_1"][-1] == 0.0
    assert result["mz"][-1] == pytest.approx(-RATED * 69.4 * FT * math.cos(math.radians(2.5)), rel=1e-4)


def test_propulsion_fmu_rejects_nan_throttle_naming_it(propulsion_fmu):
    messages = []
    signal = np.array([(0.0, float("nan")), (1.0, float("nan"))],
                      dtype=[("time", float), ("throttle_2", float)])
    with pytest.raises(Exception):
        simulate_fmu(str(propulsion_fmu), stop_time=0.2, step_size=0.1, input=signal, debug_logging=True,
                     logger=lambda *args: messages.append(_text(args[-1])))
    assert any("propulsion" in m and "'throttle_2'" in m for m in messages), messages


def test_propulsion_fmu_rejects_throttle_above_one(propulsion_fmu):
    messages = []
    with pytest.raises(Exception):
        simulate_fmu(str(propulsion_fmu), stop_time=0.2, step_size=0.1, debug_logging=True,
                     start_values={"throttle_3": 1.5},
                     logger=lambda *args: messages.append(_text(args[-1])))
    assert any("'throttle_3'" in m and "outside" in m for m in messages), messages


def test_propulsion_fmu_rejects_negative_rated_thrust(propulsion_fmu):
    messages = []
    with pytest.raises(Exception):
        simulate_fmu(str(propulsion_fmu), stop_time=0.2, step_size=0.1, debug_logging=True,
                     start_values={"rated_thrust": -5.0},
                     logger=lambda *args: messages.append(_text(args[-1])))
    assert any("'rated_thrust'" in m for m in messages), messages


def test_engine_failed_flag_is_tunable_and_acts_during_a_run(propulsion_fmu):
    import shutil

    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(propulsion_fmu))
    flag = next(v for v in md.modelVariables if v.name == "engine_failed_3")
    assert flag.variability == "tunable" and flag.type == "Integer"
    refs = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(propulsion_fmu))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="propulsion")
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.setReal([refs[f"throttle_{n}"] for n in range(1, 5)], [1.0] * 4)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.doStep(0.0, 0.5)
        slave.setInteger([refs["engine_failed_3"]], [1])
        tau_down = 2.0
        for k in range(20):                                      # 2 s = one spool-down constant
            slave.doStep(0.5 + 0.1 * k, 0.1)
        thrust_3, thrust_4, yaw = slave.getReal([refs["thrust_3"], refs["thrust_4"], refs["mz"]])
        assert thrust_3 / thrust_4 == pytest.approx(math.exp(-2.0 / tau_down), rel=1e-6)
        assert yaw > 0                                           # right engine losing thrust: nose right
    finally:
        slave.terminate()
        slave.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)


def test_init_throttle_spools_the_engines_for_a_trimmed_start(propulsion_fmu):
    # the master does not propagate inputs before initialization: the trim sets init_throttle
    result = simulate_fmu(str(propulsion_fmu), stop_time=1.0, step_size=0.1,
                          start_values={**STATIC, "init_throttle": 0.6},
                          input=_throttle_input([0.0, 10.0], [0.6, 0.6]))
    idle = 0.0488
    expected = (idle + (1 - idle) * 0.6) * RATED
    assert result["thrust_2"] == pytest.approx(np.full(len(result), expected), rel=1e-6)

"""Controls FMU through fmpy: validation, interface, rate limit, failures, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

DEG = math.pi / 180


@pytest.fixture(scope="module")
def controls_fmu(build_fmu):
    return build_fmu("controls")


def _text(message) -> str:
    return message.decode() if isinstance(message, bytes) else str(message)


def _signal(name: str, times, values):
    return np.array(list(zip(times, values, strict=True)), dtype=[("time", float), (name, float)])


def _messages_of_failed_run(fmu, **kwargs) -> list[str]:
    messages: list[str] = []
    with pytest.raises(Exception):
        simulate_fmu(str(fmu), stop_time=0.2, step_size=0.1, debug_logging=True,
                     logger=lambda *args: messages.append(_text(args[-1])), **kwargs)
    return messages


def test_controls_fmu_passes_fmpy_validation(controls_fmu):
    assert validate_fmu(str(controls_fmu)) == []


def test_controls_fmu_has_the_icd_interface_without_feedthrough(controls_fmu):
    md = read_model_description(str(controls_fmu))
    names = {v.name for v in md.modelVariables}
    icd_inputs = {"column", "wheel", "pedal", "stab_trim_cmd", "speedbrake_handle", "flap_lever",
                  "gear_lever"}
    icd_outputs = {"elevator", "stabilizer", "aileron_left_inboard", "aileron_left_outboard",
                   "aileron_right_inboard", "aileron_right_outboard", "rudder", "flaps", "gear",
                   *(f"spoiler_{n}" for n in range(1, 13))}
    scenario_parameters = {"jam_surface", "jam_time", "jam_value", "rudder_hardover_time",
                           "rudder_hardover_rate", "rudder_hardover_target", "stab_runaway_time",
                           "stab_runaway_direction", "stab_runaway_end_time", "init_stabilizer",
                           "init_flaps", "init_gear", "init_elevator"}
    assert icd_inputs | icd_outputs | scenario_parameters <= names
    assert all(not out.dependencies for out in md.outputs)
    units = {v.name: v.unit for v in md.modelVariables}
    assert units["elevator"] == "rad" and units["flap_lever"] == "rad"


def test_controls_fmu_elevator_step_moves_at_the_rate_limit(controls_fmu):
    result = simulate_fmu(str(controls_fmu), stop_time=1.5, step_size=0.05, output_interval=0.05,
                          input=_signal("column", [0.0, 0.499, 0.5, 2.0], [0.0, 0.0, 1.0, 1.0]))
    elevator = result["elevator"][np.argmin(abs(result["time"] - 0.7))]
    assert elevator == pytest.approx(-37 * DEG * 0.2, rel=1e-6)
    assert result["elevator"][-1] == pytest.approx(-23 * DEG)


def test_controls_fmu_rudder_hardover_scenario_4(controls_fmu):
    result = simulate_fmu(str(controls_fmu), stop_time=4.0, step_size=0.05, output_interval=0.05,
                          start_values={"rudder_hardover_time": 1.0, "rudder_hardover_rate": 20 * DEG,
                                        "rudder_hardover_target": 25 * DEG, "pedal": 1.0})
    at = {t: result["rudder"][np.argmin(abs(result["time"] - t))] for t in (1.0, 2.0, 4.0)}
    assert at[1.0] == pytest.approx(-25 * DEG)                 # full right pedal before the failure
    assert at[2.0] == pytest.approx(-5 * DEG, abs=1e-9)        # +20 deg/s for 1 s
    assert at[4.0] == pytest.approx(25 * DEG)                  # at the stop despite full pedal
    assert result["failure_active"][-1] == 2


def test_controls_fmu_nose_up_stabilizer_runaway(controls_fmu):
    result = simulate_fmu(str(controls_fmu), stop_time=3.0, step_size=0.1,
                          start_values={"stab_runaway_time": 1.0, "stab_runaway_direction": 1,
                                        "init_stabilizer": -2 * DEG, "stab_trim_cmd": -1.0})
    stab = result["stabilizer"][np.argmin(abs(result["time"] - 3.0))]
    assert stab == pytest.approx(-2 * DEG + 0.5 * DEG * 1.0 - 0.5 * DEG * 2.0, abs=1e-9)


def test_controls_fmu_trimmed_start_holds_its_initial_positions(controls_fmu):
    start = {"init_stabilizer": -4 * DEG, "init_flaps": 20 * DEG, "init_gear": 1.0,
             "init_elevator": -2.3 * DEG, "column": 0.1, "flap_lever": 20 * DEG, "gear_lever": 1.0}
    result = simulate_fmu(str(controls_fmu), stop_time=2.0, step_size=0.1, start_values=start)
    expected = (("stabilizer", -4 * DEG), ("flaps", 20 * DEG), ("gear", 1.0), ("elevator", -2.3 * DEG))
    for name, value in expected:
        assert result[name] == pytest.approx(np.full(len(result), value)), name


def test_controls_fmu_rejects_nan_column_naming_it(controls_fmu):
    messages = _messages_of_failed_run(controls_fmu, input=_signal("column", [0.0, 1.0], [math.nan] * 2))
    assert any("controls" in m and "'column'" in m for m in messages), messages


@pytest.mark.parametrize("name, value", [("wheel", 1.5), ("pedal", -1.2), ("column", 2.0),
                                         ("speedbrake_handle", -0.1)])
def test_controls_fmu_rejects_inputs_outside_their_range(controls_fmu, name, value):
    messages = _messages_of_failed_run(controls_fmu, start_values={name: value})
    assert any(f"'{name}'" in m and "outside" in m for m in messages), messages


def test_controls_fmu_rejects_an_unknown_jam_surface(controls_fmu):
    messages = _messages_of_failed_run(controls_fmu, start_values={"jam_surface": "flaperon"})
    assert any("controls" in m and "'jam_surface'" in m for m in messages), messages

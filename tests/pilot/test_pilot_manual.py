"""The pilot unit's manual mode: a human's controls replace the unit's own, the stick shaker stays."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from upset_pilot.human import HUMAN_INPUTS, human_controls
from upset_pilot.pilot import Phase

DEG = math.pi / 180
HUMAN = {"column": 0.3, "wheel": -0.2, "pedal": 0.1, "stab_trim_cmd": -1.0, "speedbrake_handle": 0.5,
         "flap_lever": 20 * DEG, "gear_lever": 1.0, "throttle": 0.8}


@pytest.fixture(scope="module")
def pilot_fmu(build_fmu):
    return build_fmu("pilot")


def test_human_controls_are_the_inputs_with_one_throttle_lever_for_four_engines():
    controls = human_controls(HUMAN)
    assert controls.column == 0.3 and controls.wheel == -0.2 and controls.pedal == 0.1
    assert controls.stab_trim_cmd == -1.0 and controls.speedbrake_handle == 0.5
    assert controls.flap_lever == 20 * DEG and controls.gear_lever == 1.0
    assert controls.throttle == [0.8] * 4
    assert set(HUMAN_INPUTS) == set(HUMAN)


def _switch(at: float) -> np.ndarray:
    """manual_control 0 until ``at``, then 1 (a takeover), as an fmpy input table."""
    return np.array([(0.0, 0.0), (at, 0.0), (at, 1.0), (10.0, 1.0)],
                    dtype=[("time", float), ("manual_control", float)])


def test_pilot_fmu_outputs_the_human_controls_from_the_takeover_and_keeps_the_stick_shaker(pilot_fmu):
    script = json.dumps({"column": [[0, -0.4]], "throttle": [[0, 0.2]]})
    start = {"script": script, "script_end_time": 5.0, "alpha": 20 * DEG, "stick_shaker_alpha": 15 * DEG,
             **{f"manual_{name}": value for name, value in HUMAN.items()}}
    result = simulate_fmu(str(pilot_fmu), stop_time=2.0, step_size=0.1, output_interval=0.1,
                          start_values=start, input=_switch(1.0))
    before = result[result["time"] <= 0.95]
    after = result[result["time"] >= 1.25]
    assert np.allclose(before["column"], -0.4) and (before["phase"] == Phase.SCRIPT).all()
    assert (after["phase"] == Phase.HUMAN).all()
    last = result[-1]
    for name in HUMAN:
        if name != "throttle":
            assert last[name] == pytest.approx(HUMAN[name]), name
    assert [last[f"throttle_{n}"] for n in range(1, 5)] == pytest.approx([0.8] * 4)
    assert last["stick_shaker"] == 1                 # the warning goes on whoever flies


def test_pilot_fmu_rejects_an_out_of_range_human_input_naming_it(pilot_fmu):
    messages = []
    with pytest.raises(Exception):
        simulate_fmu(str(pilot_fmu), stop_time=0.2, step_size=0.1, debug_logging=True,
                     start_values={"manual_column": 1.5},
                     logger=lambda *args: messages.append(_text(args[-1])))
    assert any("'manual_column'" in m and "[-1, 1]" in m for m in messages), messages


def _text(message) -> str:
    return message.decode() if isinstance(message, bytes) else str(message)

"""An FMU that asks to stop (fmi2Discard + fmi2Terminated), one that discards without asking, and
vendor log messages with printf arguments."""

from __future__ import annotations

import numpy as np
import pytest

from master.logging import read_log, read_metadata
from master.runner import RunError, Simulation, run_system
from master.ssp import Component, System

STEP = 0.1


def _one(c_vendor_fmu) -> System:
    system = System("one")
    system.add_component(Component("a", str(c_vendor_fmu)))
    return system


def test_fmu_asking_to_stop_ends_the_run_cleanly(vendor_pair, tmp_path):
    log = tmp_path / "stop.mcap"
    result = run_system(vendor_pair, 2.0, STEP, parameters={"b": {"stop_time": 0.5}}, log_path=log)
    assert result.terminated == "terminated by b at t = 0.5 s"
    assert result.stopped is None
    np.testing.assert_allclose(result.times, np.arange(6) * STEP, atol=1e-12)
    np.testing.assert_array_equal(result.series("a", "count"), np.arange(6))
    meta = read_metadata(log)
    assert meta["status"] == "terminated" and meta["terminated"] == "terminated by b at t = 0.5 s"
    assert "error" not in meta and meta["end_time"] == "0.5"
    frames = read_log(log)
    assert frames["a"]["time"].iloc[-1] == pytest.approx(0.5) and len(frames["b"]) == 6


def test_discard_without_termination_is_an_error_saying_so(c_vendor_fmu, tmp_path):
    log = tmp_path / "discard.mcap"
    with pytest.raises(RunError) as caught:
        run_system(_one(c_vendor_fmu), 2.0, STEP, log_path=log,
                   parameters={"a": {"stop_time": 0.3, "terminate_at_stop": False}})
    error = caught.value
    assert error.unit == "a" and error.time == pytest.approx(0.3)
    assert ("fmi2DoStep returned discard: the FMU discarded the step from t = 0.3 s to 0.4 s and did not ask "
            "to terminate (fmi2GetBooleanStatus(fmi2Terminated) is false)") in str(error)
    meta = read_metadata(log)
    assert meta["status"] == "failed" and "did not ask to terminate" in meta["error"]
    assert len(read_log(log)["a"]) == 4  # t = 0, 0.1, 0.2, 0.3: nothing logged is lost


def test_vendor_log_message_arguments_are_expanded_in_the_error(c_vendor_fmu):
    with pytest.raises(RunError) as caught:
        run_system(_one(c_vendor_fmu), 1.0, STEP, parameters={"a": {"fail_time": 0.3, "threshold": 0.25}})
    # the C FMU logs "%s: value %g at t=%f (step %d of %s)" with name, threshold, t, count, "CVendor"
    assert caught.value.fmu_message == "a: value 0.25 at t=0.300000 (step 3 of CVendor)"
    assert "fmi2DoStep returned error" in str(caught.value)


def test_vendor_log_messages_of_a_good_run_are_captured_expanded(c_vendor_fmu):
    simulation = Simulation(_one(c_vendor_fmu), STEP, parameters={"a": {"label": "alpha", "threshold": 0.75}})
    simulation.run(0.2)
    assert list(simulation.messages["a"]) == [(0, "a: initialized with threshold 0.75 and label 'alpha'")]


def test_fmpy_wrapping_its_own_logger_later_does_not_touch_ours(c_vendor_fmu, tmp_path):
    """fmpy's proxy library keeps one logger per process: another fmpy user must not redirect ours."""
    from fmpy import simulate_fmu

    simulate_fmu(str(c_vendor_fmu), stop_time=0.2, output_interval=STEP, fmi_type="CoSimulation",
                 logger=lambda *args: None)
    test_vendor_log_message_arguments_are_expanded_in_the_error(c_vendor_fmu)


def test_replay_of_a_unit_with_discrete_inputs_says_which_input(vendor_pair, tmp_path):
    from master.replay import ReplayError, replay

    log = tmp_path / "pair.mcap"
    run_system(vendor_pair, 0.3, STEP, log_path=log)
    with pytest.raises(ReplayError, match=r"input 'b.b_in' is Boolean; replay drives Real inputs only"):
        replay(log, "b", tmp_path / "replay.mcap", system=vendor_pair)


PERCENT_UNIT = """
class Tpercent(UnitSlave):
    unit_name = "tpercent"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_output("y", 0.0, "m")

    def do_step(self, current_time, step_size):
        if current_time >= 0.2 - 1e-12:
            self.fail("load at 100% of %s %d %n")
        return True
"""


def test_pythonfmu_messages_keep_their_percent_signs(tmp_path):
    """pythonfmu passes its text as the logger's format string: it must not be expanded."""
    from master_test_units import build_test_unit

    fmu = build_test_unit("tpercent", tmp_path, tmp_path / "build", PERCENT_UNIT)
    system = System("percent")
    system.add_component(Component("p", str(fmu)))
    with pytest.raises(RunError) as caught:
        run_system(system, 1.0, STEP)
    assert "load at 100% of %s %d %n" in caught.value.fmu_message

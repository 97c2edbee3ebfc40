"""A flown log is a scenario run's log: same channels, same reports and QLC, plus the human's inputs."""

from __future__ import annotations

import json
import time

from flying import SCENARIO, Flight

from analysis.flight import Flight as FlightAnalysis
from master.logging import read_log, read_metadata
from upset.fly.loop import manual_variables
from upset.metrics import criteria_from_log
from upset.scenario import load_scenario
from upset.scenario_run import apply_values, run_scenario

PULL = 0.3                # column added at the takeover


def _wait_for_time(session, t: float) -> dict:
    last, end = -1, time.monotonic() + 30
    while time.monotonic() < end:
        last, text = session.link.next_state(last, timeout=0.5)
        state = json.loads(text)
        if state.get("t", -1.0) >= t:
            return state
    raise AssertionError(f"the flight did not reach t = {t} s")


def test_a_flown_log_has_the_scripted_runs_channels_reports_and_qlc(fly_session, tmp_path):
    session = fly_session(serve=False)
    flight = Flight(session, duration=2.0).start()
    state = _wait_for_time(session, 0.5)
    controls = state["controls"]
    session.link.set_controls({"column": controls["column"] + PULL, "wheel": controls["wheel"],
                               "pedal": controls["pedal"], "throttle": controls["throttle_1"],
                               "flap_lever": state["flap_lever"] * 3.141592653589793 / 180,
                               "gear_lever": controls["gear_lever"]})
    session.link.command({"command": "take_over"})
    flown_path = flight.join()[0].log_path
    scripted_path = tmp_path / "scripted.mcap"
    run_scenario(apply_values(load_scenario(SCENARIO), {}, None, 2.0), scripted_path, reuse="reinstantiate")
    flown, scripted = read_log(flown_path), read_log(scripted_path)
    assert set(flown) == set(scripted)
    for unit in scripted:
        extra = [c for c in flown[unit].columns if c not in scripted[unit].columns]
        assert extra == (manual_variables(session.controls) if unit == "pilot" else []), unit
    # the human's pull flies the airplane: pitching up harder than the scripted pilot's trimmed column
    assert flown["eom"]["q"].iloc[-1] > scripted["eom"]["q"].iloc[-1] + 0.01
    assert flown["eom"]["nz"].max() > 1.05
    # the same analysis: the summary with the scenario's recovery criteria, and the QLC envelopes
    analysis = FlightAnalysis.from_log(flown)
    summary = analysis.summary(criteria_from_log(read_metadata(flown_path)))
    assert summary.nz_max == flown["eom"]["nz"].max()
    qlc = analysis.qlc()
    assert len(qlc.envelopes) == 5 and not qlc.loss_of_control      # a gentle pull: no loss of control

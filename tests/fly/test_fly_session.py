"""The fly loop's commands over HTTP: event triggers, restart from the trim, pause, bad requests."""

from __future__ import annotations

import json
import math
import time
import urllib.error
import urllib.request

import pytest
from flying import SCENARIO, Flight

from master.logging import read_log
from upset.fly.loop import END, RESTART, FlyOptions, read_fly_record

EVENT = '\n[[event]]\ntime = "2 s"\ntarget = "propulsion.engine_failed_1"\nvalue = 1\n'


def _post(session, path: str, body: dict) -> int:
    request = urllib.request.Request(session.url.rstrip("/") + path, json.dumps(body).encode(),
                                     {"Content-Type": "application/json"}, method="POST")
    try:
        with urllib.request.urlopen(request, timeout=10) as response:
            return response.status
    except urllib.error.HTTPError as exc:
        return exc.code


def _get_json(session, path: str) -> dict:
    with urllib.request.urlopen(session.url.rstrip("/") + path, timeout=10) as response:
        return json.loads(response.read())


def _wait_for_time(session, t: float, timeout: float = 30.0) -> float:
    """Wait until the flight's published state reaches ``t`` [s]; returns the state's time."""
    end, last = time.monotonic() + timeout, -1
    while time.monotonic() < end:
        last, text = session.link.next_state(last, timeout=0.5)
        state = json.loads(text)
        if state.get("t", -1.0) >= t:
            return state["t"]
    raise AssertionError(f"the flight did not reach t = {t} s")


@pytest.fixture
def scenario_with_event(tmp_path):
    path = tmp_path / "s1_with_event.toml"
    system = SCENARIO.parent / "systems" / "default.ssd"
    text = SCENARIO.read_text(encoding="utf-8")
    text = text.replace('system = "systems/default.ssd"', f'system = "{system}"')
    path.write_text(text.replace("\n[recovery]", EVENT + "\n[recovery]"), encoding="utf-8")
    return path


def test_trigger_fires_an_armed_event_now_and_restart_flies_again_from_the_trim(fly_session,
                                                                                scenario_with_event):
    session = fly_session(scenario_with_event)
    setup = _get_json(session, "/setup")
    event = {"index": 0, "target": "propulsion.engine_failed_1", "value": 1, "time": None}   # armed
    assert setup["events"] == [event]
    flight = Flight(session, duration=3.0).start()
    _wait_for_time(session, 0.5)
    assert _post(session, "/command", {"command": "trigger", "index": 0}) == 204
    _wait_for_time(session, 1.5)
    assert _post(session, "/command", {"command": "restart"}) == 204
    _wait_for_time(session, 0.3)               # flight 2 (a new flight starts at t = 0 again)
    while session.records[-1].flight != 2:
        time.sleep(0.05)
    records = flight.join()
    assert [r.flight for r in records] == [1, 2]
    assert records[0].ended == RESTART and records[1].ended == "completed"
    first, second = (read_log(r.log_path)["propulsion"] for r in records)
    fired_at = read_fly_record(records[0].log_path)["events"][0]["t"]
    assert 0.5 <= fired_at < 1.5
    before, after = first[first["time"] <= fired_at], first[first["time"] > fired_at + 0.05]
    assert (before["thrust_1"] == before["thrust_2"]).all()            # same throttle, same engine
    assert (after["thrust_1"] < after["thrust_2"]).all()                # engine 1 failed: spooling down
    assert after["thrust_1"].iloc[-1] < 0.8 * before["thrust_1"].iloc[-1]
    assert first["time"].iloc[-1] < 3.0                                          # ended by the restart
    assert (second["thrust_1"] == second["thrust_2"]).all()   # armed: the event did not fire at its 2 s
    assert second["time"].iloc[-1] == pytest.approx(3.0)
    eom1, eom2 = (read_log(r.log_path)["eom"] for r in records)
    assert eom2.iloc[0].to_dict() == eom1.iloc[0].to_dict()                     # both from the trim


def test_pause_holds_the_flight_and_end_stops_it(fly_session):
    session = fly_session()
    flight = Flight(session, duration=20.0).start()
    _wait_for_time(session, 0.5)
    assert _post(session, "/command", {"command": "pause"}) == 204
    time.sleep(1.0)
    held = _wait_for_time(session, 0.0)
    time.sleep(0.5)
    assert _wait_for_time(session, 0.0) == held                                  # no progress while paused
    assert _post(session, "/command", {"command": "resume"}) == 204
    _wait_for_time(session, held + 0.5)
    assert _post(session, "/command", {"command": "end"}) == 204
    record = flight.join()[0]
    assert record.ended == END
    fly = read_fly_record(record.log_path)
    assert len(fly["pauses"]) == 1 and fly["pauses"][0]["wall_s"] >= 1.4
    # the 1.5 s pause is no lateness (counted, it would be a 1,500 ms late step and a resync)
    assert fly["pacing"]["worst_lateness_ms"] < 250.0 and fly["pacing"]["resyncs"] == 0


@pytest.mark.parametrize("path, body, message", [
    ("/input", {"controls": {"column": 3.0}}, "control 'column' = 3 outside [-1, 1]"),
    ("/input", {"controls": {"colum": 0.1}}, "control 'colum' is not one of"),
    ("/input", {"controls": {"wheel": "left"}}, "control 'wheel' = 'left' is not a finite number"),
    ("/command", {"command": "barrel roll"}, "command 'barrel roll' is not one of"),
    ("/command", {"command": "trigger", "index": 0}, "'index' 0 is not an event of this scenario"),
])
def test_bad_cockpit_requests_are_refused_naming_the_field(fly_session, path, body, message):
    session = fly_session()
    request = urllib.request.Request(session.url.rstrip("/") + path, json.dumps(body).encode(),
                                     {"Content-Type": "application/json"}, method="POST")
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(request, timeout=10)
    assert refused.value.code == 400
    assert message in refused.value.read().decode()
    assert session.link.controls()["column"] == 0.0           # nothing applied


def test_held_at_the_end_a_flight_offers_restart_then_end(fly_session):
    session = fly_session(hold_at_end=True)
    flight = Flight(session, duration=0.5).start()
    end = time.monotonic() + 30
    while not _over(session.link.last_state(), flight=1) and time.monotonic() < end:
        time.sleep(0.05)
    assert session.link.last_state()["ended"] == "completed"       # the page says the flight is over
    assert _post(session, "/command", {"command": "restart"}) == 204
    while not _over(session.link.last_state(), flight=2) and time.monotonic() < end:
        time.sleep(0.05)
    assert _post(session, "/command", {"command": "end"}) == 204
    records = flight.join()
    assert [(r.flight, r.ended) for r in records] == [(1, "completed"), (2, "completed")]


def _over(state: dict, flight: int) -> bool:
    return state.get("flight") == flight and "ended" in state


@pytest.mark.parametrize("options, message", [
    ({"speed": 0.0}, "--speed 0.0"), ({"speed": math.inf}, "--speed"),
    ({"realtime_priority": 120}, "--rt-priority 120"),
])
def test_bad_fly_options_are_refused_naming_the_option(options, message):
    with pytest.raises(ValueError, match=message):
        FlyOptions(**options)

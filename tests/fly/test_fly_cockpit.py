"""The cockpit page in headless Chromium: it shows the running flight, and its keys fly the airplane."""

from __future__ import annotations

import math
import re
import time

import numpy as np
import pytest
from flying import Flight

from master.logging import read_log
from upset.fly.loop import read_fly_record
from upset.fly.server import WEB_DIR

HUMAN_PHASE = 9          # upset_pilot.pilot.Phase.HUMAN
KEY_STEP = 0.05          # column per arrow-key press (cockpit.js STEP)

READ_PAGE = """return {t: document.getElementById('sim-time').textContent,
  pitch: document.getElementById('pitch').textContent, bank: document.getElementById('bank').textContent,
  heading: document.getElementById('heading').textContent,
  altitude: document.getElementById('altitude').textContent,
  pilot: document.getElementById('pilot-status').textContent};"""


def _open_cockpit(driver, session) -> None:
    """Load the page and wait until it has the scenario's set-up and its event stream is open."""
    driver.get(session.url)
    _wait(lambda: driver.find_element("id", "scenario").text == session.scenario.name
          and driver.find_element("id", "connection").text == "connected", "the page to connect")


def _wait(condition, what: str, timeout: float = 30.0) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _page_time(driver) -> float:
    text = driver.find_element("id", "sim-time").text
    return float(text) if text not in ("", "-") else -1.0


def _row_at(frame, t: float):
    index = int(np.argmin(np.abs(frame["time"].to_numpy() - t)))
    assert abs(frame["time"].iloc[index] - t) < 1e-6, f"no logged row at t = {t}"
    return frame.iloc[index]


def test_cockpit_page_shows_the_attitude_of_the_running_flight_as_logged(fly_session, chromium):
    session = fly_session()
    _open_cockpit(chromium, session)
    flight = Flight(session, duration=3.0).start()
    shown = []
    for moment in (0.8, 1.6, 2.4):
        _wait(lambda m=moment: _page_time(chromium) >= m, f"the page to show t >= {moment}")
        shown.append(chromium.execute_script(READ_PAGE))
    records = flight.join()
    eom = read_log(records[0].log_path)["eom"]
    for page in shown:
        row = _row_at(eom, float(page["t"]))
        assert float(page["pitch"]) == pytest.approx(math.degrees(row["theta"]), abs=0.051)
        assert float(page["bank"]) == pytest.approx(math.degrees(row["phi"]), abs=0.051)
        assert float(page["heading"]) == pytest.approx(math.degrees(row["psi"]) % 360.0, abs=0.051)
        assert float(page["altitude"]) == pytest.approx(row["altitude"] / 0.3048, abs=0.51)
        assert page["pilot"] == "SCRIPTED PILOT"
    assert len({page["t"] for page in shown}) == 3          # the page followed the flight


def test_arrow_key_takes_over_and_moves_the_column_in_the_log(fly_session, chromium):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    session = fly_session()
    _open_cockpit(chromium, session)
    flight = Flight(session, duration=3.0).start()
    _wait(lambda: _page_time(chromium) >= 1.0, "the flight to reach t = 1 s")
    ActionChains(chromium).send_keys(Keys.ARROW_DOWN * 3).perform()   # 3 x pull: +0.15 column
    records = flight.join()
    log = read_log(records[0].log_path)
    pilot = log["pilot"]
    fly = read_fly_record(records[0].log_path)
    assert len(fly["takeovers"]) == 1
    taken_at = fly["takeovers"][0]
    assert 1.0 <= taken_at < 3.0
    before = pilot[pilot["time"] <= taken_at]
    after = pilot[pilot["time"] >= taken_at + 0.5]
    assert (before["manual_control"] == 0).all() and (before["phase"] != HUMAN_PHASE).all()
    first_human = pilot["time"][pilot["manual_control"] == 1].iloc[0]
    assert first_human == pytest.approx(taken_at + session.scenario.step, abs=1e-9)
    scripted_column = before["column"].iloc[-1]               # s1 holds the trim column until t = 4 s
    assert (after["phase"] == HUMAN_PHASE).all()
    assert after["column"].iloc[-1] == pytest.approx(scripted_column + 3 * KEY_STEP, abs=1e-9)
    assert after["manual_column"].iloc[-1] == pytest.approx(scripted_column + 3 * KEY_STEP, abs=1e-9)
    controls = log["controls"]                                # and the elevator follows the column
    assert controls["elevator"].iloc[-1] < controls[controls["time"] <= taken_at]["elevator"].iloc[-1]


FAKE_GAMEPAD = """const pad = {axes: [0.0, 0.5, 0.0, 0.0], connected: true, id: 'test pad',
  mapping: 'standard', buttons: Array.from({length: 17}, () => ({pressed: false, value: 0}))};
navigator.getGamepads = () => [pad];"""


def test_gamepad_stick_takes_over_and_sets_the_column_through_the_gamepad_api(fly_session, chromium):
    session = fly_session()
    _open_cockpit(chromium, session)
    flight = Flight(session, duration=2.5).start()
    _wait(lambda: _page_time(chromium) >= 0.8, "the flight to reach t = 0.8 s")
    chromium.execute_script(FAKE_GAMEPAD)       # a stick pulled half way back (axis 1 = +0.5)
    records = flight.join()
    pilot = read_log(records[0].log_path)["pilot"]
    taken_at = read_fly_record(records[0].log_path)["takeovers"][0]
    scripted_column = pilot[pilot["time"] <= taken_at]["column"].iloc[-1]
    assert pilot["phase"].iloc[-1] == HUMAN_PHASE
    assert pilot["column"].iloc[-1] == pytest.approx(scripted_column + 0.5, abs=1e-9)
    scripted_wheel = pilot[pilot["time"] <= taken_at]["wheel"].iloc[-1]
    assert pilot["wheel"].iloc[-1] == pytest.approx(scripted_wheel)


def _js_names(constant: str) -> list[str]:
    text = (WEB_DIR / "cockpit.js").read_text(encoding="utf-8")
    body = re.search(rf"const {constant} = \[(.*?)\];", text, re.S).group(1)
    return re.findall(r'"([^"]+)"', body)


def test_the_pages_phase_and_upset_names_are_the_pilot_units_enums():
    from upset_pilot.pilot import Phase
    from upset_pilot.recognition import Upset

    assert _js_names("PHASES") == [p.name.lower().replace("_", " ") for p in Phase]
    assert [n.replace(" / ", " ").replace("-", " ") for n in _js_names("UPSETS")] == \
        [u.name.lower().replace("_", " ") for u in Upset]

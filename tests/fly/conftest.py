"""Fixtures of the flying tests: the built system, fly sessions, headless Chromium."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import pytest
from flying import CHROMIUM_FLAGS, SCENARIO, UNITS

from upset.fly.loop import FlyOptions, FlySession
from upset.scenario import load_scenario
from upset.scenario_run import apply_values


@pytest.fixture(scope="session")
def built_system(build_fmu) -> None:
    """Every FMU of the default system built (only what changed)."""
    for unit in UNITS:
        build_fmu(unit)


@pytest.fixture
def fly_session(built_system, tmp_path):
    """``make(scenario_path=SCENARIO, **options) -> FlySession`` (closed after the test)."""
    sessions: list[FlySession] = []

    def make(scenario_path: Path = SCENARIO, **options) -> FlySession:
        scenario = apply_values(load_scenario(scenario_path), {}, None, None)
        options.setdefault("port", 0)
        session = FlySession(scenario, tmp_path / f"fly{len(sessions)}", FlyOptions(**options)).start()
        sessions.append(session)
        return session

    yield make
    for session in sessions:
        session.close()


@pytest.fixture(scope="module")
def chromium():
    """A headless Chromium (Debian's chromium and chromium-driver) driven by selenium."""
    webdriver = pytest.importorskip("selenium.webdriver")
    binary, driver_path = shutil.which("chromium"), shutil.which("chromedriver")
    if binary is None or driver_path is None:
        pytest.skip("chromium and chromium-driver are not installed (test.sh installs them as root)")
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = binary
    profile = tempfile.mkdtemp(prefix="upset-chromium-")
    for flag in (*CHROMIUM_FLAGS, f"--user-data-dir={profile}"):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(driver_path), options=options)
    driver.set_page_load_timeout(30)
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)

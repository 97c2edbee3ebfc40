"""Helpers of the flying tests: the scenario flown, a flight in a background thread, Chromium's flags."""

from __future__ import annotations

import threading
from pathlib import Path

from upset.fly.loop import FlySession

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "s1_nagoya_deep_stall.toml"
UNITS = ("atmosphere", "eom", "aero", "propulsion", "controls", "mda", "pilot")
CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--disable-dev-shm-usage", "--window-size=1400,1000")


class Flight:
    """A :class:`FlySession` flown in a background thread (``start`` / ``join``)."""

    def __init__(self, session: FlySession, duration: float) -> None:
        self.session, self.duration = session, duration
        self.records: list = []
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._fly, daemon=True)

    def _fly(self) -> None:
        try:
            self.records = self.session.fly(self.duration)
        except BaseException as exc:  # noqa: BLE001 - re-raised in join
            self.error = exc

    def start(self) -> Flight:
        self.thread.start()
        return self

    def join(self, timeout: float = 60.0) -> list:
        self.thread.join(timeout)
        assert not self.thread.is_alive(), "the flight did not end"
        if self.error is not None:
            raise self.error
        return self.records

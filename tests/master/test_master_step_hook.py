"""The runner's step hook: called at every communication point, may end the run, apply an event now,
and rewrite a one-point time table (the input it drives changes from the next point)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from master.logging import RunLogger, read_log, read_metadata
from master.runner import Event, Simulation, TimeTable


def test_step_hook_is_called_once_per_communication_point_after_logging(chain, tmp_path):
    tables = [TimeTable("gain", "u", [0.0, 1.0], [0.0, 1.0])]
    simulation = Simulation(chain, 0.1, {"gain": {"k": 2.0}}, tables)
    writes: list[float] = []

    class CountingLogger(RunLogger):
        def write(self, channel, time, values) -> None:
            writes.append(time)
            super().write(channel, time, values)

    seen: list[tuple[float, int]] = []
    result = simulation.run(1.0, tmp_path / "hook.mcap", logger_factory=CountingLogger,
                            step_hook=lambda t: seen.append((t, len(writes))))
    assert [t for t, _ in seen] == pytest.approx(list(result.times))       # t = 0, 0.1, ..., 1.0
    units = len(chain.components)
    assert [count for _, count in seen] == [units * (k + 1) for k in range(len(seen))]   # logged first


def test_step_hook_returning_a_reason_ends_the_run_there_as_a_stop(chain, tmp_path):
    log = tmp_path / "ended.mcap"
    simulation = Simulation(chain, 0.1, timetables=[TimeTable("gain", "u", [0.0], [1.0])])
    result = simulation.run(1.0, log, step_hook=lambda t: "ended by the hook" if t >= 0.45 else None)
    assert result.steps == 5 and result.times[-1] == pytest.approx(0.5)
    assert result.stopped == "ended by the hook at t = 0.500 s"
    meta = read_metadata(log)
    assert meta["status"] == "stopped" and meta["stopped"] == result.stopped
    assert float(read_log(log)["gain"]["time"].iloc[-1]) == pytest.approx(0.5)   # the last point is logged


def test_apply_event_now_fires_an_armed_event_from_the_hook(chain):
    # an event at infinity never fires on its own; the hook fires it at t = 0.3: the gain's tunable k
    # is 10 from the next point on (y = k u, u = 1)
    simulation = Simulation(chain, 0.1, timetables=[TimeTable("gain", "u", [0.0], [1.0])],
                            events=[Event(math.inf, "gain", "k", 10.0)])
    result = simulation.run(1.0, step_hook=lambda t: simulation.apply_event_now(0, t)
                            if abs(t - 0.3) < 1e-9 else None)
    y = result.series("gain", "y")
    np.testing.assert_array_equal(y, np.where(result.times > 0.35, 10.0, 2.0))
    untouched = Simulation(chain, 0.1, timetables=[TimeTable("gain", "u", [0.0], [1.0])],
                           events=[Event(math.inf, "gain", "k", 10.0)]).run(1.0)
    np.testing.assert_array_equal(untouched.series("gain", "y"), 2.0)


def test_a_one_point_time_table_rewritten_by_the_hook_drives_its_input_from_the_next_point(chain):
    simulation = Simulation(chain, 0.1, {"gain": {"k": 1.0}}, [TimeTable("gain", "u", [0.0], [0.0], "step")])
    table = simulation.timetables[0]

    def hook(t: float) -> None:
        table.values[0] = round(10 * t)          # u(t + h) = the index of the point before

    result = simulation.run(0.5, step_hook=hook)
    np.testing.assert_array_equal(result.series("gain", "y"), [0.0, 0.0, 1.0, 2.0, 3.0, 4.0])

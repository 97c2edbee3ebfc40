"""A short flight keeps wall-clock pace (generous bounds: the machine is shared)."""

from __future__ import annotations

import time

from flying import Flight

from master.logging import read_metadata
from upset.fly.loop import read_fly_record

DURATION = 3.0            # s simulated, flown in real time


def test_short_flight_keeps_wall_clock_pace(fly_session):
    session = fly_session(serve=False)
    start = time.perf_counter()
    records = Flight(session, DURATION).start().join()
    wall = time.perf_counter() - start
    record = records[0]
    pacing = record.pacing
    assert record.steps == round(DURATION / session.scenario.step) + 1
    # paced: never faster than real time, and not much slower on a loaded 2-core machine
    assert DURATION <= pacing["wall_time"] <= DURATION + 0.75
    assert DURATION <= wall <= DURATION + 5.0                     # set-up included
    # late steps depend on the machine's load (bench/realtime.py measures them); bounded loosely here
    assert pacing["late_step_share"] < 0.6
    assert pacing["mean_lateness_ms"] < 10.0
    assert pacing["worst_lateness_ms"] < 250.0 and pacing["resyncs"] == 0
    assert 0.0 < pacing["cpu_share"] < 1.5
    # the figures are in the log's fly record too, with the run's own metadata
    assert read_fly_record(record.log_path)["pacing"]["points"] == pacing["points"]
    assert read_metadata(record.log_path)["mode"] == "fly"


def test_flight_at_twice_real_time_takes_half_the_wall_time(fly_session):
    session = fly_session(serve=False, speed=2.0)
    pacing = Flight(session, DURATION).start().join()[0].pacing
    assert DURATION / 2 <= pacing["wall_time"] <= DURATION / 2 + 0.75


def test_flight_under_the_realtime_scheduler_keeps_pace_or_says_why_not(fly_session):
    session = fly_session(serve=False, realtime_priority=10)
    record = Flight(session, DURATION).start().join()[0]
    assert record.scheduling == "SCHED_FIFO priority 10" or "refused" in record.scheduling
    assert DURATION <= record.pacing["wall_time"] <= DURATION + 0.75
    assert record.pacing["worst_lateness_ms"] < 250.0
    assert read_fly_record(record.log_path)["scheduling"] == record.scheduling

"""The wall-clock pacer on a simulated clock: deadlines, lateness, resynchronisation, pauses."""

from __future__ import annotations

import os

import pytest

from master.pacing import WallClockPacer, realtime_priority


class FakeClock:
    """A wall clock that advances only when the run works (``work``) or the pacer sleeps."""

    def __init__(self) -> None:
        self.now = 100.0
        self.slept: list[float] = []

    def clock(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.slept.append(seconds)
        self.now += seconds

    def work(self, seconds: float) -> None:
        self.now += seconds


def _pacer(clock: FakeClock, **options) -> WallClockPacer:
    return WallClockPacer(clock=clock.clock, sleep=clock.sleep, cpu_clock=lambda: 0.0, **options)


def test_pacer_sleeps_until_each_deadline_when_the_steps_are_fast():
    clock = FakeClock()
    pacer = _pacer(clock)
    for k in range(101):
        pacer(0.01 * k)
        clock.work(0.004)                       # 4 ms of work per 10 ms step
    report = pacer.report()
    assert clock.slept[0] == pytest.approx(0.006)
    assert all(s == pytest.approx(0.006) for s in clock.slept)
    assert report.late_points == 0 and report.worst_lateness_ms == 0.0
    assert report.wall_time == pytest.approx(1.004)     # 100 steps of 10 ms, then the last 4 ms of work


def test_pacer_counts_late_steps_and_the_worst_lateness_and_catches_up():
    clock = FakeClock()
    pacer = _pacer(clock, late_tolerance=0.002)
    for k in range(100):
        pacer(0.01 * k)
        clock.work(0.035 if k == 10 else 0.002)          # one 35 ms hiccup
    report = pacer.report()
    # the point after the hiccup is 25 ms late, the next 17 ms, then 9, then 1 (within tolerance)
    assert report.late_points == 3
    assert report.worst_lateness_ms == pytest.approx(25.0)
    assert report.late_step_share == pytest.approx(0.03)
    assert report.resyncs == 0


def test_pacer_resyncs_after_a_stall_instead_of_racing():
    clock = FakeClock()
    pacer = _pacer(clock, resync_after=0.25)
    pacer(0.0)
    clock.work(1.0)                                      # the machine stalls for a second
    pacer(0.01)
    clock.work(0.001)
    pacer(0.02)
    report = pacer.report()
    assert report.resyncs == 1 and report.late_points == 1
    assert report.worst_lateness_ms == pytest.approx(990.0)
    assert clock.slept[-1] == pytest.approx(0.009)       # paced again from the late point


def test_pacer_rebase_after_a_pause_counts_no_lateness():
    clock = FakeClock()
    pacer = _pacer(clock)
    pacer(0.0)
    clock.work(5.0)                                      # paused for 5 s
    pacer.rebase(0.01)
    pacer(0.01)
    assert pacer.report().late_points == 0


def test_pacer_runs_at_the_requested_speed():
    clock = FakeClock()
    pacer = _pacer(clock, speed=2.0)
    for k in range(11):
        pacer(0.01 * k)
    assert clock.now - 100.0 == pytest.approx(0.05)      # 0.1 s simulated in 0.05 s of wall time


@pytest.mark.parametrize("options, message", [
    ({"speed": 0.0}, "speed"), ({"speed": float("nan")}, "speed"),
    ({"late_tolerance": 0.5, "resync_after": 0.1}, "late_tolerance"),
])
def test_pacer_rejects_bad_settings_naming_them(options, message):
    with pytest.raises(ValueError, match=message):
        WallClockPacer(**options)


def test_realtime_priority_zero_leaves_the_scheduling_alone():
    with realtime_priority(0) as scheduling:
        assert scheduling == "normal scheduling"


@pytest.mark.skipif(not hasattr(os, "sched_setscheduler"), reason="no POSIX scheduling on this system")
def test_realtime_priority_is_applied_and_restored_or_refused_with_a_reason():
    before = os.sched_getscheduler(0)
    with realtime_priority(5) as scheduling:
        if scheduling == "SCHED_FIFO priority 5":
            assert os.sched_getscheduler(0) == os.SCHED_FIFO
        else:
            assert "refused" in scheduling
    assert os.sched_getscheduler(0) == before

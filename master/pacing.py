"""Wall-clock pacing of a fixed-step run: each communication point waits for its deadline.

A :class:`WallClockPacer` is called once per communication point (the runner's ``step_hook``,
:meth:`master.runner.Simulation.run`). Point ``t`` is due at wall time
``origin + (t - t_first) / speed``; a point reached early sleeps until then, a point reached late
is counted with its lateness. A point later than ``resync_after`` (the machine busy elsewhere,
a paused run) moves the origin so that the run goes on at pace from there instead of racing to
catch up.

Figures (:meth:`WallClockPacer.report`): ``late_step_share`` (share of points later than
``late_tolerance``), ``worst_lateness_ms``, ``mean_lateness_ms``, ``resyncs`` and ``cpu_share``
(process CPU seconds / wall seconds since the first point).

:func:`realtime_priority` runs the calling thread under the real-time scheduler (Linux
``SCHED_FIFO``) while the run is paced, so that other processes on a loaded machine do not delay
its wake-ups; it needs root or ``CAP_SYS_NICE`` and says what it did.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass


@dataclass(frozen=True)
class PacingReport:
    """How well a paced run kept its deadlines (lateness in ms, shares in [0, 1])."""

    points: int
    late_points: int
    late_step_share: float
    worst_lateness_ms: float
    mean_lateness_ms: float
    resyncs: int
    wall_time: float
    cpu_share: float

    def as_dict(self) -> dict[str, float]:
        return dict(self.__dict__)

    def describe(self) -> str:
        """One line for a terminal."""
        return (f"pacing: {self.late_points} of {self.points} steps late "
                f"({100 * self.late_step_share:.2f} %), worst {self.worst_lateness_ms:.1f} ms, "
                f"mean {self.mean_lateness_ms:.2f} ms, {self.resyncs} resyncs, "
                f"CPU {100 * self.cpu_share:.0f} % of wall time")


class WallClockPacer:
    """Holds a run to wall-clock pace: call it with each communication time ``t`` [s].

    ``speed``: simulated seconds per wall second (1 = real time). ``late_tolerance`` [s]: a point
    later than this counts as late. ``resync_after`` [s]: a point later than this moves the clock's
    origin (counted in ``resyncs``; its lateness still counts). ``clock``/``sleep``/``cpu_clock``
    are injectable for tests.
    """

    def __init__(self, speed: float = 1.0, late_tolerance: float = 0.002, resync_after: float = 0.25,
                 clock: Callable[[], float] = time.perf_counter, sleep: Callable[[float], None] = time.sleep,
                 cpu_clock: Callable[[], float] = time.process_time) -> None:
        if not (speed > 0 and math.isfinite(speed)):
            raise ValueError(f"pacing speed {speed!r} must be a positive number")
        if not (late_tolerance >= 0 and resync_after > late_tolerance):
            raise ValueError(f"pacing: need 0 <= late_tolerance ({late_tolerance}) < resync_after "
                             f"({resync_after})")
        self.speed, self.late_tolerance, self.resync_after = float(speed), late_tolerance, resync_after
        self._clock, self._sleep, self._cpu_clock = clock, sleep, cpu_clock
        self._origin: float | None = None       # wall time at which simulated time _t_origin is due
        self._t_origin = 0.0
        self._wall_start = self._cpu_start = 0.0
        self.points = self.late_points = self.resyncs = 0
        self.worst_lateness = self.total_lateness = 0.0

    def __call__(self, t: float) -> None:
        """Wait until point ``t`` is due; count it late when it is already past due."""
        now = self._clock()
        if self._origin is None:
            self._origin, self._t_origin = now, t
            self._wall_start, self._cpu_start = now, self._cpu_clock()
        self.points += 1
        due = self._origin + (t - self._t_origin) / self.speed
        if now < due:
            self._sleep(due - now)
            return
        lateness = now - due
        self.total_lateness += lateness
        self.worst_lateness = max(self.worst_lateness, lateness)
        if lateness > self.late_tolerance:
            self.late_points += 1
        if lateness > self.resync_after:
            self.rebase(t)
            self.resyncs += 1

    def rebase(self, t: float) -> None:
        """Make point ``t`` due now (after a pause: the run goes on at pace from here)."""
        self._origin, self._t_origin = self._clock(), t

    def report(self) -> PacingReport:
        """The figures so far."""
        wall = self._clock() - self._wall_start if self._origin is not None else 0.0
        cpu = self._cpu_clock() - self._cpu_start if self._origin is not None else 0.0
        points = max(self.points, 1)
        return PacingReport(self.points, self.late_points, self.late_points / points,
                            1e3 * self.worst_lateness, 1e3 * self.total_lateness / points, self.resyncs,
                            wall, cpu / wall if wall > 0 else 0.0)


@contextlib.contextmanager
def realtime_priority(priority: int) -> Iterator[str]:
    """Within the block, the calling thread runs under ``SCHED_FIFO`` at ``priority`` (1..99; 0: leave
    the scheduling as it is); yields a description of the scheduling in force. The earlier policy is
    restored at the end; where the system refuses (not root, not Linux) the thread runs as before."""
    if priority <= 0:
        yield "normal scheduling"
        return
    if not hasattr(os, "sched_setscheduler"):
        yield f"normal scheduling (SCHED_FIFO {priority} asked for: not available on this system)"
        return
    policy, parameters = os.sched_getscheduler(0), os.sched_getparam(0)
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (PermissionError, OSError) as exc:
        yield f"normal scheduling (SCHED_FIFO {priority} refused: {exc.strerror or exc})"
        return
    try:
        yield f"SCHED_FIFO priority {priority}"
    finally:
        os.sched_setscheduler(0, policy, parameters)

"""Benchmark: scenario 1 flown in real time (``upset fly``'s loop), 100 Hz, for 120 s of wall time.

What it does, in one process: loads ``scenarios/s1_nagoya_deep_stall.toml`` (duration set to
``--duration``, 120 s by default), trims it, and flies it through :class:`upset.fly.loop.FlySession`
exactly as ``upset fly`` does: the MCAP log on, the cockpit server up (no browser connected
unless you open the printed address), the FlightGear and motion-platform packets sent to two
UDP sockets of this process on 127.0.0.1 (``--no-outputs``: off), the scripted pilot flying.
The wall-clock pacer (:mod:`master.pacing`) counts every step later than 2 ms past its deadline.

Figures (``key: value``, recorded in ``bench/results/realtime.json`` unless ``--no-record``):
``late_step_share`` (late steps / steps, target < 0.01), ``worst_lateness_ms``,
``mean_lateness_ms`` and ``cpu_share`` (process CPU seconds / wall seconds: the headroom left).

Usage: ``.venv/bin/python bench/realtime.py [--duration 120] [--rt-priority N] [--no-outputs]
[--no-record]`` (``--rt-priority``: fly under SCHED_FIFO, as ``upset fly --rt-priority``).
"""

from __future__ import annotations

import argparse
import os
import socket
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT)]  # run as a script
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")   # as bench/closed_loop.py: BLAS threads cost more than they save

from machine import describe  # noqa: E402
from recording import Figures, add_record_option  # noqa: E402

from master.pacing import PacingReport  # noqa: E402
from upset.build import build_all  # noqa: E402
from upset.fly.loop import FlyOptions, FlySession  # noqa: E402
from upset.scenario import load_scenario  # noqa: E402
from upset.scenario_run import apply_values  # noqa: E402

SCENARIO = ROOT / "scenarios" / "s1_nagoya_deep_stall.toml"


def _sink() -> socket.socket:
    """A UDP socket on 127.0.0.1 that receives (and drops) the packets."""
    sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sink.bind(("127.0.0.1", 0))
    sink.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 16)
    return sink


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=120.0, help="seconds flown (default 120)")
    parser.add_argument("--rt-priority", type=int, default=0, metavar="N",
                        help="SCHED_FIFO priority of the flight (default 0: normal scheduling)")
    parser.add_argument("--no-outputs", action="store_true", help="no FlightGear / motion packets")
    add_record_option(parser)
    args = parser.parse_args(argv)
    build_all()
    scenario = apply_values(load_scenario(SCENARIO), {}, None, args.duration)
    sinks = [] if args.no_outputs else [_sink(), _sink()]
    options = FlyOptions(port=0, realtime_priority=args.rt_priority,
                         flightgear=sinks[0].getsockname() if sinks else None,
                         motion=sinks[1].getsockname() if sinks else None)
    with tempfile.TemporaryDirectory(prefix="bench-realtime-") as out:
        session = FlySession(scenario, Path(out), options).start()
        print(describe())
        print(f"flying {scenario.name} for {args.duration:g} s in real time; cockpit at {session.url}",
              flush=True)
        try:
            record = session.fly(args.duration)[0]
        finally:
            session.close()
            for sink in sinks:
                sink.close()
    report = PacingReport(**record.pacing)
    print(f"{record.steps} steps, {record.ended}; {record.scheduling}")
    print(report.describe())
    figures = Figures("realtime")
    figures.add("late_step_share", report.late_step_share, 4)
    figures.add("worst_lateness_ms", report.worst_lateness_ms, 1)
    figures.add("mean_lateness_ms", report.mean_lateness_ms, 2)
    figures.add("cpu_share", report.cpu_share, 3)
    figures.finish(record=not args.no_record)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

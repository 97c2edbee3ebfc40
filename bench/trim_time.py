"""Benchmark: wall time of a trim of the default system, and of ``upset build`` with nothing to do.

A trim (``upset.trim.trim``: about 25 one-step co-simulation runs) starts every ``upset run`` and
every campaign run without a cached trim. Timed here, in one process, each ``--repeat`` times:

* ``first``: the first trim in the process (it also builds the aero model, about 0.4 s);
* ``trim``: a trim after that (median), the figure a campaign worker pays per trim;
* ``fresh instances``: the same trim re-instantiating every FMU for every run (a pool that never
  keeps an instance), for the effect of ``master.instances.InstancePool``;
* ``build``: ``upset build`` in a new process when nothing changed (median of 3).

Condition: the default system, aero ``enhanced``, 3,000 m, 130 m/s, flaps and gear up.
Last line: ``trim_s: <median trim wall time>``, recorded in ``bench/results/trim_time.json`` unless
``--no-record``.
Run: ``.venv/bin/python bench/trim_time.py [--repeat 5] [--no-record]``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT)]

from machine import describe  # noqa: E402
from recording import Figures, add_record_option  # noqa: E402

from master.instances import InstancePool  # noqa: E402
from master.runner import Simulation  # noqa: E402
from master.ssp import read_ssd  # noqa: E402
from upset.build import build_all  # noqa: E402
from upset.trim import TrimRequest, trim  # noqa: E402

REQUEST = TrimRequest(altitude=3000.0, airspeed=130.0)


class NeverKeeps(InstancePool):
    """A pool that parks nothing: every run instantiates its FMUs (the behaviour before the pool)."""

    def park(self, name, info, slave, engine="fmi") -> bool:
        return False


def timed_trim(simulation: Simulation) -> float:
    t0 = time.perf_counter()
    trim(simulation, REQUEST)
    return time.perf_counter() - t0


def build_seconds() -> float:
    command = [sys.executable, "-c", "from upset.cli import main; raise SystemExit(main(['build']))"]
    t0 = time.perf_counter()
    subprocess.run(command, cwd=ROOT, check=True, capture_output=True)
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="trims per figure (median)")
    add_record_option(parser)
    args = parser.parse_args(argv)
    build_all()
    simulation = Simulation(read_ssd(ROOT / "build" / "default.ssp"), 0.01, {"aero": {"variant": "enhanced"}})
    first = timed_trim(simulation)
    reused = [timed_trim(simulation) for _ in range(args.repeat)]
    simulation.instance_pool = NeverKeeps()
    fresh = [timed_trim(simulation) for _ in range(args.repeat)]
    simulation.instance_pool = None
    builds = [build_seconds() for _ in range(3)]
    print(describe())
    print(f"first trim in the process   {first:6.2f} s")
    print(f"trim (median of {args.repeat})          {statistics.median(reused):6.2f} s   "
          f"(range {min(reused):.2f}-{max(reused):.2f})")
    print(f"trim, fresh instances        {statistics.median(fresh):6.2f} s   "
          f"(range {min(fresh):.2f}-{max(fresh):.2f})")
    print(f"upset build, nothing to do   {statistics.median(builds):6.2f} s")
    figures = Figures("trim_time")
    figures.add("trim_s", statistics.median(reused))
    figures.finish(record=not args.no_record)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The end of ``upset run``: the flight summary printed, the run report and figures written."""

from __future__ import annotations

from pathlib import Path

from analysis.flight import Flight
from analysis.report import write_run_report
from master.logging import read_log, read_metadata
from upset.metrics import criteria_from_log

#: the channel that carries the aircraft's state (the summary and the report need it)
AIRCRAFT_CHANNEL = "eom"


def report_scenario_run(log_path: Path, out: Path, write_report: bool = True, summary: bool = True) -> int:
    """Write the report of a scenario run's log into ``out``, list every file written (the report
    and each figure) and print the flight summary (unless ``summary`` is False); exit code 0."""
    tables = read_log(log_path)
    if AIRCRAFT_CHANNEL not in tables:
        print(f"  no '{AIRCRAFT_CHANNEL}' channel in the log (channels: {', '.join(sorted(tables))}): the "
              "flight summary and report need the aircraft's state and are skipped")
        return 0
    flight_summary = Flight.from_log(tables).summary(criteria_from_log(read_metadata(log_path)))
    if write_report:
        figures = out / "figures"
        page = write_run_report(log_path, out / "report.html", figure_dir=figures)
        for figure in sorted(figures.glob("*.png")):
            print(f"figure  {figure}")
        print(f"report  {page}")
    if summary:
        for name, value in flight_summary.as_display().items():
            print(f"  {name:<14} {value}")
    return 0

"""Scenario campaigns: sweeps and Monte Carlo over a base scenario, locally or on Dask.

::

    upset campaign FILE.toml [--workers N | --cluster local:N | --scheduler ADDRESS] [--out DIR]
    python -m master.campaign FILE.toml ...

See ``docs/campaigns.md`` for the file format, the seeds, resuming and the results table.
"""

from __future__ import annotations

import importlib

from master.campaign.execute import METRICS, RunRequest, execute_run, log_metrics, run_scenario_request
from master.campaign.spec import Campaign, CampaignError, Distribution, RunPlan, load_campaign

#: Names imported from master.campaign.orchestrate on first use: it imports pandas (0.5 s), which
#: neither ``upset run`` / ``upset build`` (they build the whole command line) nor a run needs.
_FROM_ORCHESTRATE = ("CampaignResult", "CampaignStateError", "DaskBackend", "LocalPoolBackend",
                     "SerialBackend", "make_backend", "run_campaign")


def __getattr__(name: str):
    if name in _FROM_ORCHESTRATE:
        return getattr(importlib.import_module("master.campaign.orchestrate"), name)
    raise AttributeError(f"module 'master.campaign' has no attribute '{name}'")

__all__ = [
    "METRICS", "Campaign", "CampaignError", "CampaignResult", "CampaignStateError", "DaskBackend",
    "Distribution", "LocalPoolBackend", "RunPlan", "RunRequest", "SerialBackend", "campaign_main",
    "execute_run", "load_campaign", "log_metrics", "make_backend", "run_campaign", "run_scenario_request",
]


def add_arguments(parser) -> None:
    """The options of ``upset campaign`` (shared by ``python -m master.campaign``)."""
    from pathlib import Path

    parser.add_argument("campaign", type=Path, help="campaign file (TOML)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="local process pool of N workers (default: one per core; 0 = in this process)")
    where.add_argument("--cluster", metavar="local:N", help="start a Dask LocalCluster of N worker processes")
    where.add_argument("--scheduler", metavar="ADDRESS", help="join a running Dask scheduler")
    parser.add_argument("--out", type=Path, help="output folder (default out/campaigns/<name>)")
    parser.add_argument("--retry-failed", action="store_true", help="run the failed runs again")
    parser.add_argument("--restart", action="store_true", help="discard earlier results in the folder")
    parser.add_argument("--reuse", choices=["reset", "reinstantiate"], default="reset",
                        help="keep each worker's FMU instances between runs (fmi2Reset, default) or not")
    parser.add_argument("--dry-run", action="store_true", help="print the planned runs and stop")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def campaign_main(argv: list[str] | None = None) -> int:
    """Entry point of ``upset campaign`` / ``python -m master.campaign``; returns the exit code."""
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog="upset campaign", description="Run or resume a scenario campaign.")
    add_arguments(parser)
    args = parser.parse_args(argv)
    return run_from_args(args, stream=sys.stderr)


def run_from_args(args, stream=None) -> int:
    """Run the campaign the parsed arguments describe (for ``master.cli``)."""
    import json
    import sys

    from master.campaign.orchestrate import CampaignStateError, run_campaign
    from master.scenario import ScenarioError

    stream = stream or sys.stderr
    try:
        campaign = load_campaign(args.campaign)
        if args.dry_run:
            for plan in campaign.plan():
                print(f"{plan.run_id}  seed={plan.seed}  {json.dumps(plan.values)}")
            print(f"{campaign.run_count} runs")
            return 0
        result = run_campaign(campaign, args.out, workers=args.workers, cluster=args.cluster,
                              scheduler=args.scheduler, retry_failed=args.retry_failed,
                              restart=args.restart, reuse=args.reuse, progress=not args.quiet)
    except (CampaignError, CampaignStateError, ScenarioError, ValueError) as exc:
        print(f"upset campaign: {exc}", file=stream)
        return 1
    ok = int((result.table["status"] == "ok").sum())
    recovered = int(result.table["recovered"].fillna(False).astype(bool).sum())
    print(f"{result.campaign.name}: {ok} ok, {result.failed} failed, {recovered} recovered "
          f"of {len(result.table)} runs ({len(result.executed)} run now)")
    print(f"table   {result.table_path}")
    for path in result.figures:
        print(f"figure  {path}")
    return 0 if result.failed == 0 else 2

"""Scenario campaigns: sweeps and Monte Carlo over a base scenario, locally or on Dask.

A campaign file (``docs/campaigns.md``) gives the base scenario, a grid and/or random distributions,
samples and a master seed; :func:`run_campaign` plans its runs and hands them to the master's
campaign engine (:mod:`master.campaign`) with the scenario run, the flight metrics, the trim phase
and the campaign figures (:func:`upset.campaign.runs.scenario_app`).
"""

from __future__ import annotations

from pathlib import Path

from master.campaign.engine import CampaignResult, CampaignStateError
from master.campaign.engine import run_campaign as run_engine
from master.campaign.records import RunFunction
from upset.campaign.runs import ScenarioRunRequest, scenario_app
from upset.campaign.spec import Campaign, CampaignError, Distribution, load_campaign
from upset.metrics import METRICS
from upset.paths import OUT_ROOT

DEFAULT_OUT_ROOT = OUT_ROOT / "campaigns"

__all__ = ["DEFAULT_OUT_ROOT", "METRICS", "Campaign", "CampaignError", "CampaignResult", "CampaignStateError",
           "Distribution", "ScenarioRunRequest", "load_campaign", "run_campaign"]


def run_campaign(campaign: Campaign | Path | str, out_dir: Path | str | None = None, *,
                 run_function: RunFunction | None = None, **options) -> CampaignResult:
    """Run (or resume) a scenario campaign into ``out_dir`` (default ``out/campaigns/<name>``).

    ``run_function(request)``: what one run does (default: fly the scenario on the real system,
    trimmed first); a module-level function, importable by name in the workers. ``options`` as in
    :func:`master.campaign.engine.run_campaign` (``workers``, ``cluster``, ``scheduler``, ``backend``,
    ``retry_failed``, ``restart``, ``reuse``, ``progress``, ``figures``, ``request_extra``).
    """
    if not isinstance(campaign, Campaign):
        campaign = load_campaign(campaign)
    out_dir = Path(out_dir) if out_dir is not None else DEFAULT_OUT_ROOT / campaign.name
    return run_engine(campaign, scenario_app(campaign, run_function), out_dir, **options)

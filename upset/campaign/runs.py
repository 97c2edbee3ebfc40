"""A scenario campaign's runs: the request, the run function, the trim phase, the campaign app.

A worker (local pool or Dask) flies each :class:`ScenarioRunRequest` with
:func:`run_scenario_request`: the base scenario (loaded once per worker) with the run's values, on
the real co-simulation. Before the runs, the trim phase trims every operating point the runs need
once, into the campaign's trim cache (``trims/``), so that no two workers trim the same point.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

from master.campaign.engine import CampaignApp, PreparePhase, RunPlan
from master.campaign.records import LOG_INSTANCE_KEY, RunFunction, RunRequest, error_text
from master.file_version import FileVersion, file_version
from upset.campaign.figures import figure_jobs
from upset.metrics import COLUMN_TYPES, EXTRA_COLUMNS, METRICS, log_metrics, row_extras
from upset.scenario import load_scenario
from upset.scenario_run import (
    _system,
    _trim_file,
    _trim_key,
    apply_values,
    prepared_simulation,
    run_parameters,
    run_scenario,
    trim_simulation,
    wants_trim,
)


@dataclass(frozen=True)
class ScenarioRunRequest(RunRequest):
    """A run of a scenario campaign: the base scenario file, the run settings, the trim cache."""

    scenario_path: str = ""
    duration: float | None = None
    trim: bool = True  # trim when the scenario's [initial] asks for it
    trim_ignores: tuple[str, ...] = ()  # targets/components whose values do not change the trim
    trim_dir: str | None = None  # campaign trim cache (one JSON file per operating point)


_SCENARIOS: dict[tuple[str, FileVersion], object] = {}


def base_scenario(path: str):
    """The base scenario, loaded once per worker (per path and
    :func:`master.file_version.file_version`)."""
    key = (path, file_version(path))
    if key not in _SCENARIOS:
        _SCENARIOS[key] = load_scenario(path)
    return _SCENARIOS[key]


def request_scenario(request: ScenarioRunRequest):
    """The scenario a request flies (base scenario with its values)."""
    return apply_values(base_scenario(request.scenario_path), request.values, request.seed,
                        request.duration)


def run_scenario_request(request: ScenarioRunRequest) -> dict:
    """The default run function: the base scenario with the request's values, on the real system."""
    metadata = {"campaign": request.campaign, LOG_INSTANCE_KEY: request.instance,
                "run_id": request.run_id, "run_index": str(request.index),
                "campaign_values": json.dumps(request.values, sort_keys=True)}
    return run_scenario(request_scenario(request), Path(request.log_path), metadata, request.reuse,
                        request.trim, tuple(request.trim_ignores), request.trim_dir)


def trim_key_of(request: ScenarioRunRequest) -> str | None:
    """The operating point a request still needs trimmed (None: no trim, or already in the cache).
    Reads modelDescriptions only."""
    if not request.trim:
        return None
    scenario = request_scenario(request)
    if not wants_trim(scenario):
        return None
    parameters, seed = run_parameters(scenario, _system(Path(scenario.system_path)))
    key = _trim_key(scenario, parameters, seed, tuple(request.trim_ignores))
    return None if _trim_file(request.trim_dir, key).exists() else key


def trim_job(request: ScenarioRunRequest, _payload: object = None) -> dict:
    """Worker job of the campaign's trim phase: trim the request's operating point into the cache."""
    start = time.perf_counter()
    try:
        simulation = prepared_simulation(request_scenario(request), request.reuse)
        display = trim_simulation(simulation, request_scenario(request), tuple(request.trim_ignores),
                                  request.trim_dir)
        return {"run_id": request.run_id, "ok": True, "display": display,
                "wall_time": time.perf_counter() - start}
    except Exception as exc:  # noqa: BLE001 - stored in the cache; the runs report it
        return {"run_id": request.run_id, "ok": False, "error": error_text(exc),
                "wall_time": time.perf_counter() - start}


def make_request(campaign, plan: RunPlan, out_dir: Path, reuse: str) -> ScenarioRunRequest:
    """The request of one planned run of ``campaign`` (:class:`upset.campaign.spec.Campaign`)."""
    return ScenarioRunRequest(
        campaign=campaign.name, index=plan.index, run_id=plan.run_id, values=plan.values, seed=plan.seed,
        log_path=str(out_dir / "logs" / f"{plan.run_id}.mcap"),
        result_path=str(out_dir / "runs" / f"{plan.run_id}.json"), reuse=reuse,
        scenario_path=str(campaign.scenario_path), duration=campaign.duration, trim=campaign.trim,
        trim_ignores=campaign.trim_ignores, trim_dir=str(out_dir / "trims"))


TRIM_PHASE = PreparePhase("trim", trim_key_of, trim_job)


@dataclass(frozen=True)
class _RequestMaker:
    """``make_request`` bound to one campaign (picklable: the campaign is plain data)."""

    campaign: object

    def __call__(self, plan: RunPlan, out_dir: Path, reuse: str) -> ScenarioRunRequest:
        return make_request(self.campaign, plan, out_dir, reuse)


def scenario_app(campaign, run_function: RunFunction | None = None) -> CampaignApp:
    """The campaign app of a scenario campaign: fly the scenario (or ``run_function``), the flight
    metrics, the trim phase (only with the default run function) and the campaign figures."""
    return CampaignApp(run=run_function or run_scenario_request, metrics=log_metrics, metric_names=METRICS,
                       make_request=_RequestMaker(campaign),
                       prepare=TRIM_PHASE if run_function is None else None,
                       row_extras=row_extras, extra_columns=EXTRA_COLUMNS, column_types=COLUMN_TYPES,
                       figures=figure_jobs)

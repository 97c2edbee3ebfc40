"""Run a campaign: plan, skip what is done, execute on a backend, collect, write table and figures.

The engine knows runs, records and backends; what a run *is* comes from the application as a
:class:`CampaignApp` (its run and metrics functions, how a plan becomes a request, an optional
preparation phase, its figures). A campaign is any object with ``name``, ``targets`` (the varied
names, the table's value columns), ``plan()`` (the :class:`RunPlan` s, in index order),
``digest()`` (changes when the runs would) and ``state()`` (what ``campaign.json`` records).

Output folder::

    campaign.json          the plan (every run's values and seed) and its digest
    runs/<run_id>.json     one result per finished run (written atomically by the worker)
    logs/<run_id>.mcap     the run logs
    results.parquet        one row per run (:mod:`master.campaign.results`)
    figures/*.png          the application's figures
"""

from __future__ import annotations

import json
import shutil
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import pandas as pd

from master.campaign.backends import Progress, make_backend
from master.campaign.records import (
    MetricsFunction,
    RunFunction,
    RunRequest,
    crash_record,
    execute_run,
    write_json_atomic,
)
from master.campaign.results import FigureJob, render_figure, results_frame, write_parquet

PLAN_FILE = "campaign.json"


class CampaignStateError(RuntimeError):
    """The output folder holds another campaign (or is unreadable); the message says what to do."""


@dataclass(frozen=True)
class RunPlan:
    """One run of a campaign: its index, id, grid point, sample and the values it sets."""

    index: int
    run_id: str
    grid_index: int
    sample: int
    values: dict[str, object]  # target name -> value, in the campaign's order
    seed: int | None  # the run's seed (None: the application's default)

    def key(self) -> str:
        """A stable text of what the run does (for resume checks)."""
        return json.dumps({"values": self.values, "seed": self.seed}, sort_keys=True)


class Campaign(Protocol):
    name: str

    @property
    def targets(self) -> list[str]: ...

    def plan(self) -> list[RunPlan]: ...

    def digest(self) -> str: ...

    def state(self) -> dict: ...


@dataclass(frozen=True)
class PreparePhase:
    """Work done once per key before the runs, in parallel (for example a steady state solved once
    per operating point and cached for every run that starts there).

    ``key_of(request)``: the key a request needs prepared, None when nothing is left to do for it;
    ``job(request, None)``: prepares it (on a worker) and returns ``{"run_id", "ok", "error"}``.
    """

    label: str
    key_of: Callable[[RunRequest], str | None]
    job: Callable[[RunRequest, object], dict]


@dataclass(frozen=True)
class CampaignApp:
    """What the application's runs are. Every callable is a module-level function (picklable)."""

    run: RunFunction
    metrics: MetricsFunction
    metric_names: tuple[str, ...]
    make_request: Callable[[RunPlan, Path, str], RunRequest]  # (plan, out_dir, reuse) -> request
    prepare: PreparePhase | None = None
    #: extra table columns computed from a run's record (None for a pending run)
    row_extras: Callable[[dict | None], dict] | None = None
    extra_columns: tuple[str, ...] = ()
    column_types: dict[str, str] = field(default_factory=dict)  # pandas dtypes by column
    #: (table, targets, figure folder) -> the figures to render
    figures: Callable[[pd.DataFrame, list[str], Path], list[FigureJob]] | None = None

    def crash(self, request: RunRequest) -> dict:
        """The record of a run that crashed its worker every time."""
        return crash_record(request, self.metric_names)


@dataclass
class CampaignResult:
    """What a campaign run produced."""

    campaign: Campaign
    out_dir: Path
    table: pd.DataFrame
    table_path: Path
    figures: list[Path]
    executed: list[str]  # run ids executed by this call (the others were already done)

    @property
    def failed(self) -> int:
        return int((self.table["status"] == "failed").sum())

    @property
    def completed(self) -> int:
        return int((self.table["status"] != "pending").sum())


def _plan_state(campaign: Campaign, plans: list[RunPlan]) -> dict:
    return {"campaign": campaign.name, **campaign.state(), "targets": campaign.targets,
            "run_count": len(plans), "digest": campaign.digest(),
            "runs": [{"run_id": p.run_id, "index": p.index, "values": p.values, "seed": p.seed}
                     for p in plans]}


def prepare_out_dir(campaign: Campaign, plans: list[RunPlan], out_dir: Path, restart: bool) -> None:
    """Create the folder or check it holds this same campaign (then its finished runs are kept)."""
    state_path = out_dir / PLAN_FILE
    state = _plan_state(campaign, plans)
    if state_path.exists() and not restart:
        try:
            old = json.loads(state_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise CampaignStateError(f"{state_path}: unreadable ({exc}); use --restart") from exc
        if old.get("digest") != state["digest"]:
            raise CampaignStateError(
                f"{out_dir} holds another version of campaign '{old.get('campaign')}' (the campaign file, "
                "what it runs or the master seed changed). Use another --out, or --restart to "
                "discard its runs.")
        return
    if restart:
        for sub in ("runs", "logs", "figures"):
            shutil.rmtree(out_dir / sub, ignore_errors=True)
    write_json_atomic(state_path, state)


def load_records(out_dir: Path, plans: list[RunPlan]) -> dict[int, dict]:
    """The finished runs' records in ``out_dir/runs`` by plan index."""
    records = {}
    for plan in plans:
        path = out_dir / "runs" / f"{plan.run_id}.json"
        if path.exists():
            try:
                record = json.loads(path.read_text(encoding="utf-8"))
            except ValueError:
                continue  # a torn file cannot exist (atomic writes), but never trust it: rerun
            if record.get("index") == plan.index:
                records[plan.index] = record
    return records


def _prepare_phase(phase: PreparePhase, requests: list[RunRequest], backend, progress: bool) -> None:
    """Run the preparation of every key the requests need once, in parallel."""
    todo: dict[str, RunRequest] = {}
    for request in requests:
        key = phase.key_of(request)
        if key is not None:
            todo.setdefault(key, request)
    if not todo:
        return
    if progress:
        sys.stderr.write(f"{phase.label}: {len(todo)} job(s) first\n")

    def crashed(request: RunRequest) -> dict:
        return {"run_id": request.run_id, "ok": False, "error": f"worker died during the {phase.label}"}

    for outcome in backend.map_unordered(list(todo.values()), None, job=phase.job, on_crash=crashed):
        if progress:
            state = "ok" if outcome["ok"] else f"failed: {outcome['error'][:200]}"
            sys.stderr.write(f"  {phase.label} for {outcome['run_id']}: {state}\n")


def _todo(plans: list[RunPlan], records: dict[int, dict], retry_failed: bool) -> list[RunPlan]:
    return [p for p in plans if p.index not in records
            or (retry_failed and records[p.index].get("status") == "failed")]


def run_campaign(campaign: Campaign, app: CampaignApp, out_dir: Path | str, *,
                 workers: int | None = None, cluster: str | None = None, scheduler: str | None = None,
                 backend=None, retry_failed: bool = False, restart: bool = False, reuse: str = "reset",
                 progress: bool = True, figures: bool = True,
                 request_extra: dict | None = None) -> CampaignResult:
    """Run (or resume) a campaign; returns the results table and where everything was written.

    * ``workers`` / ``cluster`` / ``scheduler``: the backend (see
      :func:`master.campaign.backends.make_backend`), or pass a ready ``backend`` (not closed here).
    * Finished runs (``runs/<id>.json`` present) are skipped; ``retry_failed`` reruns failed ones;
      ``restart`` discards every earlier result.
    * ``reuse``: ``reset`` keeps each worker's FMU instances between runs, ``reinstantiate`` not.
    * ``request_extra``: set into every request's ``extra`` (for injected run functions).
    """
    out_dir = Path(out_dir)
    plans = campaign.plan()
    prepare_out_dir(campaign, plans, out_dir, restart)
    records = load_records(out_dir, plans)
    todo = _todo(plans, records, retry_failed)
    requests = [app.make_request(plan, out_dir, reuse) for plan in todo]
    if request_extra:
        requests = [type(r)(**{**r.__dict__, "extra": dict(request_extra)}) for r in requests]
    own_backend = backend is None
    executed: list[str] = []
    todo_indices = {p.index for p in todo}
    kept = [r for i, r in records.items() if i not in todo_indices]
    bar = None
    try:
        try:
            if requests:
                backend = backend or make_backend(workers, cluster, scheduler)
                bar = Progress(len(plans), len(kept), sum(r.get("status") == "failed" for r in kept),
                               backend.workers, enabled=progress)
                if progress:
                    sys.stderr.write(f"campaign {campaign.name}: {len(requests)} of {len(plans)} runs to do "
                                     f"on {backend.name} ({backend.workers} workers), results in {out_dir}\n")
                if app.prepare is not None:
                    _prepare_phase(app.prepare, requests, backend, progress)
                bar.update(force=True)
                for record in backend.map_unordered(requests, app, job=execute_run, on_crash=app.crash):
                    records[int(record["index"])] = record
                    executed.append(record["run_id"])
                    bar.update(record)
        except BaseException:
            if own_backend and backend is not None:
                backend.close()  # first, so runs finishing while it shuts down reach the table
                backend = None
            raise
        finally:
            if bar is not None:
                bar.close()
            records.update(load_records(out_dir, plans))
            table = results_frame(list(records.values()), plans, campaign.targets, app)
            table_path = write_parquet(table, out_dir / "results.parquet")
        jobs = app.figures(table, campaign.targets, out_dir / "figures") if (figures and app.figures) else []
        figure_paths = render_figures(jobs, backend)
    finally:
        if own_backend and backend is not None:
            backend.close()
    return CampaignResult(campaign, out_dir, table, table_path, figure_paths, executed)


def render_figures(jobs: list[FigureJob], backend=None) -> list[Path]:
    """Render the campaign figures: on the backend's workers in parallel when it has more than one
    (the figures are the campaign's largest serial tail), else in this process."""
    if backend is None or backend.workers < 2 or len(jobs) < 2:
        return [Path(render_figure(job)) for job in jobs]

    def crashed(job: FigureJob) -> str:
        raise RuntimeError(f"the worker process died while rendering the campaign figure {job.path}")

    list(backend.map_unordered(jobs, None, job=render_figure, on_crash=crashed))
    return [Path(job.path) for job in jobs]

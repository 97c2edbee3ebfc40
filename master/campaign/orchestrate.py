"""Run a campaign: plan, skip what is done, execute on a backend, collect, write table and figures.

Output folder (default ``out/campaigns/<name>``)::

    campaign.json          the plan (every run's values and seed) and its digest
    runs/<run_id>.json     one result per finished run (written atomically by the worker)
    logs/<run_id>.mcap     the run logs
    results.parquet        one row per run (see master.campaign.results)
    figures/*.png          success rate against each varied target, peak distributions

Backends (:func:`make_backend`): ``serial`` (in this process, ``workers=0``), ``local`` (a
``ProcessPoolExecutor`` with the *spawn* context: pythonfmu embeds Python in-process, so a process
with FMUs loaded is never forked), ``dask`` (``--cluster local:N`` starts a ``LocalCluster`` of N
one-thread worker processes, ``--scheduler ADDRESS`` joins a running scheduler).
"""

from __future__ import annotations

import json
import math
import multiprocessing
import os
import shutil
import sys
import time
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from master.campaign.execute import RunFunction, RunRequest, execute_run, write_json_atomic
from master.campaign.results import FigureJob, figure_jobs, render_figure, results_frame, write_parquet
from master.campaign.spec import Campaign, RunPlan, load_campaign
from master.campaign.worker_exit import exit_without_teardown

PROJECT_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_OUT_ROOT = PROJECT_ROOT / "out" / "campaigns"
PLAN_FILE = "campaign.json"


class CampaignStateError(RuntimeError):
    """The output folder holds another campaign (or is unreadable); the message says what to do."""


# ------------------------------------------------------------------------------ progress
class Progress:
    """A one-line progress bar on stderr: runs done, failed, elapsed and time left."""

    def __init__(self, total: int, already: int, already_failed: int, workers: int, stream=None,
                 enabled: bool = True, width: int = 28) -> None:
        self.total, self.done, self.failed = total, already, already_failed
        self.start_done = already
        self.workers = max(1, workers)
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.width = width
        self.start = time.perf_counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last_print = -math.inf

    def line(self) -> str:
        elapsed = time.perf_counter() - self.start
        fresh = self.done - self.start_done
        left = self.total - self.done
        eta = elapsed / fresh * left if fresh else math.nan
        filled = int(self.width * self.done / self.total) if self.total else self.width
        bar = "#" * filled + "-" * (self.width - filled)
        eta_text = "?" if math.isnan(eta) else _clock(eta)
        return (f"[{bar}] {self.done}/{self.total} runs, {self.failed} failed, "
                f"{_clock(elapsed)} elapsed, {eta_text} left")

    def update(self, record: dict | None = None, force: bool = False) -> None:
        if record is not None:
            self.done += 1
            self.failed += record.get("status") == "failed"
        if not self.enabled:
            return
        now = time.perf_counter()
        finished = self.done >= self.total
        if self.tty:
            self.stream.write("\r" + self.line() + ("\n" if finished else ""))
        elif force or finished or now - self._last_print >= 5.0:
            self.stream.write(self.line() + "\n")
            self._last_print = now
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self.tty and self.done < self.total:
            self.stream.write("\n")
            self.stream.flush()


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


# ------------------------------------------------------------------------------ backends
class SerialBackend:
    """Runs in the calling process, one after the other (debugging, ``--workers 0``)."""

    name = "serial"
    workers = 1

    def map_unordered(self, requests: list[RunRequest], run_function, job=execute_run,
                      on_crash=None) -> Iterator[dict]:
        for request in requests:
            yield job(request, run_function)

    def close(self) -> None:
        pass


class LocalPoolBackend:
    """A process pool of ``workers`` spawned processes.

    When a worker process dies (a crash inside an FMU, out of memory) the pool breaks and every
    unfinished future fails. The runs that had started (their ``.started`` marker is left behind,
    see :func:`master.campaign.execute.execute_run`) are then rerun one at a time, each alone in a
    fresh one-worker pool: the one that crashes alone is recorded as failed, the others complete;
    then the pool restarts for the rest. After ``max_restarts`` breaks the campaign stops (resume
    to continue).
    """

    name = "local"

    def __init__(self, workers: int | None = None, context: str = "spawn", max_restarts: int = 10) -> None:
        self.workers = workers or os.cpu_count() or 1
        self.context = multiprocessing.get_context(context)
        self.max_restarts = max_restarts
        self.pool: ProcessPoolExecutor | None = None

    def _pool(self) -> ProcessPoolExecutor:
        if self.pool is None:
            self.pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=self.context,
                                            initializer=exit_without_teardown)
        return self.pool

    def _alone(self, request: RunRequest, run_function, job, on_crash) -> dict:
        pool = ProcessPoolExecutor(max_workers=1, mp_context=self.context, initializer=exit_without_teardown)
        try:
            return pool.submit(job, request, run_function).result()
        except BrokenProcessPool:
            _started_marker(request).unlink(missing_ok=True)
            return on_crash(request)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)

    def map_unordered(self, requests: list[RunRequest], run_function, job=execute_run,
                      on_crash=None) -> Iterator[dict]:
        """``job(request, run_function)`` for every request, results as they finish."""
        on_crash = on_crash or _crash_record
        remaining = {r.index: r for r in requests}
        restarts = 0
        while remaining:
            pool = self._pool()
            futures = {pool.submit(job, r, run_function): r for r in remaining.values()}
            pending = set(futures)
            broken: list[RunRequest] = []
            try:
                while pending:
                    finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for future in finished:
                        request = futures[future]
                        try:
                            record = future.result()
                        except BrokenProcessPool:
                            broken.append(request)
                            continue
                        remaining.pop(request.index, None)
                        yield record
            except BaseException:
                # Ctrl-C reaches the workers too; wait for them so no result file lands later
                self.close(cancel=True, wait=True)
                raise
            if not broken:
                continue
            self.close(cancel=True, wait=True)
            restarts += 1
            if restarts > self.max_restarts:
                raise RuntimeError(f"worker processes died {restarts} times; "
                                   f"{len(remaining)} runs not done (resume to retry)")
            started = [r for r in broken if _started_marker(r).exists()]
            for request in started or broken:  # no markers (not a run job): isolate every one
                _started_marker(request).unlink(missing_ok=True)
                remaining.pop(request.index, None)
                yield self._alone(request, run_function, job, on_crash)

    def close(self, cancel: bool = False, wait: bool | None = None) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=not cancel if wait is None else wait, cancel_futures=True)
            self.pool = None


def _started_marker(request: RunRequest) -> Path:
    from master.campaign.execute import started_marker

    return started_marker(request)


def _crash_record(request: RunRequest) -> dict:
    """The record of a run whose worker process died every time it ran it."""
    from master.campaign.execute import METRICS

    record = {"version": 1, "campaign": request.campaign, "index": request.index, "run_id": request.run_id,
              "values": request.values, "seed": request.seed, "status": "failed",
              "error": "the worker process died during this run, alone in its pool (a crash inside an "
                       "FMU or out of memory)",
              "traceback": "", "log_path": request.log_path, "metrics": dict.fromkeys(METRICS),
              "wall_time": None, "worker_pid": None}
    write_json_atomic(Path(request.result_path), record)
    return record


class DaskBackend:
    """A Dask distributed client: a new ``LocalCluster`` (``local_workers``) or a running scheduler."""

    name = "dask"

    def __init__(self, local_workers: int | None = None, scheduler: str | None = None) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - dask is an optional dependency
            raise RuntimeError("the dask backend needs 'dask[distributed]' (pip install "
                               "'upset-sim[cluster]')") from exc
        self.cluster = None
        if scheduler:
            self.client = Client(scheduler)
        else:
            self.cluster = LocalCluster(n_workers=local_workers or os.cpu_count() or 1, threads_per_worker=1,
                                        processes=True, dashboard_address=None, silence_logs=40)
            self.client = Client(self.cluster)
            # our own worker processes: they end as the local pool's do (worker_exit)
            from master.campaign.dask_setup import FastExitPlugin

            self.client.register_plugin(FastExitPlugin(), name="upset-fast-exit")
        info = self.client.scheduler_info()
        self.workers = max(1, sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()))

    def map_unordered(self, requests: list[RunRequest], run_function, job=execute_run,
                      on_crash=None) -> Iterator[dict]:
        from distributed import as_completed

        on_crash = on_crash or _crash_record
        token = f"{os.getpid()}-{time.time_ns()}"
        futures = [self.client.submit(job, r, run_function, key=f"upset-{job.__name__}-{r.run_id}-{token}",
                                      pure=False) for r in requests]
        by_key = {f.key: r for f, r in zip(futures, requests, strict=True)}
        try:
            for future in as_completed(futures):
                request = by_key[future.key]
                try:
                    record = future.result()
                except Exception as exc:  # noqa: BLE001 - KilledWorker: the run crashed its workers
                    if type(exc).__name__ != "KilledWorker":
                        raise
                    record = on_crash(request)
                yield record
        except BaseException:
            self.client.cancel(futures)
            raise

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def parse_cluster(text: str) -> int:
    """``local:N`` -> N (>= 1)."""
    kind, _, count = text.partition(":")
    if kind != "local" or not count.isdigit() or int(count) < 1:
        raise ValueError(f"--cluster {text!r}: expected local:N with N >= 1 (use --scheduler ADDRESS "
                         "to join a running Dask scheduler)")
    return int(count)


def make_backend(workers: int | None = None, cluster: str | None = None, scheduler: str | None = None):
    """The backend for the command-line choices (default: a local pool of one worker per core)."""
    if cluster and scheduler:
        raise ValueError("give --cluster or --scheduler, not both")
    if scheduler:
        return DaskBackend(scheduler=scheduler)
    if cluster:
        return DaskBackend(local_workers=parse_cluster(cluster))
    if workers == 0:
        return SerialBackend()
    return LocalPoolBackend(workers)


# ------------------------------------------------------------------------------ the campaign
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
    return {"campaign": campaign.name, "campaign_file": str(campaign.source_path),
            "scenario_file": str(campaign.scenario_path), "master_seed": campaign.master_seed,
            "samples": campaign.samples, "targets": campaign.targets, "run_count": len(plans),
            "digest": campaign.digest(),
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
                "its base scenario or the master seed changed). Use another --out, or --restart to "
                "discard its runs.")
        return
    if restart:
        for sub in ("runs", "logs", "figures"):
            shutil.rmtree(out_dir / sub, ignore_errors=True)
    write_json_atomic(state_path, state)


def _load_records(out_dir: Path, plans: list[RunPlan]) -> dict[int, dict]:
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


def _request(campaign: Campaign, plan: RunPlan, out_dir: Path, reuse: str) -> RunRequest:
    return RunRequest(campaign=campaign.name, index=plan.index, run_id=plan.run_id,
                      scenario_path=str(campaign.scenario_path), values=plan.values, seed=plan.seed,
                      duration=campaign.duration, log_path=str(out_dir / "logs" / f"{plan.run_id}.mcap"),
                      result_path=str(out_dir / "runs" / f"{plan.run_id}.json"), reuse=reuse,
                      trim=campaign.trim, trim_ignores=campaign.trim_ignores,
                      trim_dir=str(out_dir / "trims"))


def _trim_phase(requests: list[RunRequest], backend, progress: bool) -> None:
    """Trim every operating point the runs need once, in parallel, into the trim cache."""
    from master.campaign.execute import _trim_file, trim_job, trim_key_of

    todo: dict[str, RunRequest] = {}
    for request in requests:
        key = trim_key_of(request)
        if key is not None and not _trim_file(request.trim_dir, key).exists():
            todo.setdefault(key, request)
    if not todo:
        return
    if progress:
        sys.stderr.write(f"trimming {len(todo)} operating point(s) first\n")

    def crashed(request: RunRequest) -> dict:
        return {"run_id": request.run_id, "ok": False, "error": "worker died while trimming"}

    for outcome in backend.map_unordered(list(todo.values()), None, job=trim_job, on_crash=crashed):
        if progress:
            state = "ok" if outcome["ok"] else f"failed: {outcome['error'][:200]}"
            sys.stderr.write(f"  trim for {outcome['run_id']}: {state}\n")


def run_campaign(campaign: Campaign | Path | str, out_dir: Path | str | None = None, *,
                 workers: int | None = None, cluster: str | None = None, scheduler: str | None = None,
                 backend=None, run_function: RunFunction | None = None, retry_failed: bool = False,
                 restart: bool = False, reuse: str = "reset", progress: bool = True,
                 figures: bool = True, request_extra: dict | None = None) -> CampaignResult:
    """Run (or resume) a campaign; returns the results table and where everything was written.

    * ``workers`` / ``cluster`` / ``scheduler``: the backend (see :func:`make_backend`), or pass a
      ready ``backend`` (it is not closed here).
    * ``run_function(request)``: what one run does (default: fly the scenario on the real system);
      must be importable by name in the workers (a module-level function).
    * Finished runs (``runs/<id>.json`` present) are skipped; ``retry_failed`` reruns failed ones;
      ``restart`` discards every earlier result.
    * ``reuse``: ``reset`` keeps each worker's FMU instances between runs, ``reinstantiate`` not.
    """
    if not isinstance(campaign, Campaign):
        campaign = load_campaign(campaign)
    out_dir = Path(out_dir) if out_dir is not None else DEFAULT_OUT_ROOT / campaign.name
    plans = campaign.plan()
    prepare_out_dir(campaign, plans, out_dir, restart)
    records = _load_records(out_dir, plans)
    todo = [p for p in plans if p.index not in records
            or (retry_failed and records[p.index].get("status") == "failed")]
    requests = []
    for plan in todo:
        request = _request(campaign, plan, out_dir, reuse)
        if request_extra:
            request = RunRequest(**{**request.__dict__, "extra": dict(request_extra)})
        requests.append(request)
    own_backend = backend is None
    executed: list[str] = []
    todo_indices = {p.index for p in todo}
    kept = [r for i, r in records.items() if i not in todo_indices]
    done_before = len(kept)
    failed_before = sum(1 for r in kept if r.get("status") == "failed")
    bar = None
    try:
        try:
            if requests:
                backend = backend or make_backend(workers, cluster, scheduler)
                bar = Progress(len(plans), done_before, failed_before, backend.workers, enabled=progress)
                if progress:
                    sys.stderr.write(f"campaign {campaign.name}: {len(requests)} of {len(plans)} runs to do "
                                     f"on {backend.name} ({backend.workers} workers), results in {out_dir}\n")
                if run_function is None:
                    _trim_phase(requests, backend, progress)
                bar.update(force=True)
                for record in backend.map_unordered(requests, run_function):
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
            records.update(_load_records(out_dir, plans))
            table = results_frame(list(records.values()), plans, campaign.targets)
            table_path = write_parquet(table, out_dir / "results.parquet")
        jobs = figure_jobs(table, campaign.targets, out_dir / "figures") if figures else []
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

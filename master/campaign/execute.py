"""One campaign run inside a worker: the request, the default run function, metrics, result files.

A worker process (local pool or Dask) calls :func:`execute_run` for each request. It runs the
request's *run function* (default :func:`run_scenario_request`: the base scenario with the run's
values on the real co-simulation), then reads the run's MCAP log back and computes the row of the
results table (:func:`log_metrics`), and writes ``runs/<run_id>.json`` atomically (temporary file,
then ``os.replace``). A run that raises is recorded with its error; ``KeyboardInterrupt`` and
``SystemExit`` are not caught (they stop the campaign, which resumes later).

Per-worker caches (module globals live as long as the worker process): loaded base scenarios,
read systems and, through :mod:`master.runner`, extracted FMUs and parsed modelDescriptions. With
``reuse="reset"`` the instantiated FMUs themselves are kept between runs and reset with
``fmi2Reset`` (see :mod:`master.campaign.reuse`).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import time
import traceback
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

RESULT_VERSION = 1
#: metric columns of the results table, in order (SI: rad, m, s; nz in g)
METRICS = ("peak_alpha", "nz_min", "nz_max", "max_bank", "altitude_lost", "upset_onset", "recovered",
           "recovery_time", "qlc_count", "loss_of_control", "mda_limiting_fraction", "sim_end_time",
           "stopped")


@dataclass(frozen=True)
class RunRequest:
    """Everything a worker needs for one run (picklable; paths as strings)."""

    campaign: str
    index: int
    run_id: str
    scenario_path: str
    values: dict[str, object]
    seed: int | None
    duration: float | None
    log_path: str
    result_path: str
    reuse: str = "reset"  # "reset" | "reinstantiate"
    trim: bool = True  # trim when the scenario's [initial] asks for it and master.trim exists
    trim_ignores: tuple[str, ...] = ()  # targets/components whose values do not change the trim
    trim_dir: str | None = None  # campaign trim cache (one JSON file per operating point)
    extra: dict[str, object] = field(default_factory=dict)  # free for injected run functions


#: ``run_function(request)`` writes the run's MCAP log at ``request.log_path``; it may return a dict
#: of facts about the run (stored as ``run_info`` in the result file), or None.
RunFunction = Callable[[RunRequest], "dict | None"]


# ------------------------------------------------------------------------------ scenario + values
_SCENARIOS: dict[tuple[str, int], object] = {}


def base_scenario(path: str):
    """The base scenario, loaded once per worker (per path and modification time)."""
    from master.scenario import load_scenario

    key = (path, os.stat(path).st_mtime_ns)
    if key not in _SCENARIOS:
        _SCENARIOS[key] = load_scenario(path)
    return _SCENARIOS[key]


def apply_values(scenario, values: dict[str, object], seed: int | None, duration: float | None):
    """A copy of ``scenario`` with the run's values set (targets as in :class:`spec.Target`)."""
    from master.campaign.spec import Target

    parameters = copy.deepcopy(scenario.parameters)
    initial, recovery = dict(scenario.initial), dict(scenario.recovery)
    head = {"seed": scenario.seed, "duration": scenario.duration, "step": scenario.step}
    if duration is not None:
        head["duration"] = duration
    for name, value in values.items():
        target = Target.parse(name)
        if target.section == "scenario":
            head[target.variable] = int(value) if target.variable == "seed" else float(value)
        elif target.section == "initial":
            initial[target.variable] = float(value)
        elif target.section == "recovery":
            recovery[target.variable] = float(value)
        else:
            parameters.setdefault(target.component, {})[target.variable] = value
    if seed is not None and "scenario.seed" not in values:
        head["seed"] = int(seed)
    return replace(scenario, parameters=parameters, initial=initial, recovery=recovery, **head)


def run_parameters(scenario, system) -> tuple[dict[str, dict[str, object]], int | None]:
    """Unit parameters of a run and the seed to hand to the runner.

    The ``[initial]`` start values go first (``master.cli.initial_parameters``, the trim request
    until trim exists), then ``[parameters.*]``. The runner sets its ``seed`` into *every*
    component's Integer parameter ``seed``; when the campaign sets one component's seed
    (``atmosphere.seed``) the run seed is written explicitly into the others instead.
    """
    from master.interface import read_interface

    try:
        from master.cli import initial_parameters

        parameters = initial_parameters(dict(scenario.initial), system)
    except ImportError:  # pragma: no cover - the CLI is optional here
        parameters = {}
    for component, values in scenario.parameters.items():
        parameters.setdefault(component, {}).update(values)
    explicit = [c for c, values in scenario.parameters.items() if "seed" in values]
    if not explicit:
        return parameters, scenario.seed
    for name in system.components:
        if name in explicit:
            continue
        variable = read_interface(system.source_path(name)).variables.get("seed")
        if variable is not None and variable.type == "Integer" and variable.causality == "parameter":
            parameters.setdefault(name, {})["seed"] = int(scenario.seed)
    return parameters, None


_SYSTEMS: dict[tuple[str, int], object] = {}


def _system(path: Path):
    from master.ssp import read_ssd

    key = (str(path), path.stat().st_mtime_ns)
    if key not in _SYSTEMS:
        _SYSTEMS[key] = read_ssd(path)
    return _SYSTEMS[key]


_TRIMS: dict[str, tuple] = {}


def _trim_key(scenario, parameters: dict, seed: int | None, ignores: tuple[str, ...],
              sources: tuple[str, ...] = ()) -> str:
    """What a trim depends on: system, request, parameters (minus ``ignores``), inputs, seed
    (``"seed"`` in ``ignores`` leaves the seed out) and the FMU ``sources`` when units are swapped."""
    kept = {}
    for component, values in parameters.items():
        if component in ignores:
            continue
        kept[component] = {k: v for k, v in values.items() if f"{component}.{k}" not in ignores}
    seed = None if "seed" in ignores else seed
    return json.dumps([str(scenario.system_path), *sources, scenario.step, dict(scenario.initial), kept, seed,
                       [t.__dict__ for t in scenario.timetables], [e.__dict__ for e in scenario.events]],
                      sort_keys=True, default=str)


def wants_trim(scenario) -> bool:
    """A scenario asks for a trim when ``[initial]`` has altitude and airspeed and master.trim exists."""
    if not {"altitude", "airspeed"} <= dict(scenario.initial).keys():
        return False
    try:
        import master.trim  # noqa: F401
    except ImportError:
        return False
    return True


def _trim_file(trim_dir: str | Path, key: str) -> Path:
    return Path(trim_dir) / f"{hashlib.sha256(key.encode()).hexdigest()[:20]}.json"


class CampaignTrimError(RuntimeError):
    """The trim of a run's operating point failed (recorded once in the campaign's trim cache)."""


def trim_simulation(simulation, scenario, ignores: tuple[str, ...] = (),
                    trim_dir: str | Path | None = None) -> dict | None:
    """Trim ``simulation`` for the scenario's ``[initial]`` request (``master.trim``); sets the
    trimmed parameters and returns the trim's display values (None: the scenario wants no trim).

    Solutions are memoised per worker and, with ``trim_dir``, shared through one JSON file per
    operating point (:func:`_trim_key`), so a campaign trims each operating point once. A trim
    that failed is stored too and raised again as :class:`CampaignTrimError`.
    """
    if not wants_trim(scenario):
        return None
    from master.trim import TrimMapping, TrimRequest, trim, trim_parameters

    request = TrimRequest.from_mapping(dict(scenario.initial))
    # any simulation-like object is accepted (campaign tests use fakes without swaps)
    swapped = tuple(c.source for c in simulation.system.components.values()) if getattr(
        simulation, "swapped", False) else ()
    key = _trim_key(scenario, simulation.parameters, simulation.seed, ignores, swapped)
    cached = _trim_file(trim_dir, key) if trim_dir else None
    if key not in _TRIMS and cached is not None and cached.exists():
        data = json.loads(cached.read_text(encoding="utf-8"))
        if data.get("key") == key:
            _TRIMS[key] = (tuple(data["unknowns"]), data["display"]) if data.get("error") is None \
                else data["error"]
    if key not in _TRIMS:
        try:
            result = trim(simulation, request)
        except Exception as exc:
            _TRIMS[key] = f"trim failed: {_error_text(exc)}"
            if cached is not None:
                write_json_atomic(cached, {"key": key, "error": _TRIMS[key]})
            raise
        control = result.stabilizer if request.solve_for == "stabilizer" else result.column
        _TRIMS[key] = ((result.alpha, control, result.throttle), result.as_display())
        if cached is not None:
            write_json_atomic(cached, {"key": key, "unknowns": list(_TRIMS[key][0]),
                                       "display": _TRIMS[key][1], "error": None})
    if isinstance(_TRIMS[key], str):
        raise CampaignTrimError(_TRIMS[key])
    unknowns, display = _TRIMS[key]
    trimmed = trim_parameters(request, unknowns, TrimMapping())
    merged = {c: dict(v) for c, v in simulation.parameters.items()}
    for component, values in trimmed.items():
        merged.setdefault(component, {}).update(values)
    simulation.parameters = merged
    return display


def prepared_simulation(scenario, reuse: str = "reset", use: tuple = ()):
    """The runner's Simulation (or the reusing one) for a scenario, not yet trimmed.

    ``use``: :class:`master.runner.Swap` s replacing components' FMUs (``upset run --use``)."""
    from master.campaign.reuse import simulation_class

    system = _system(Path(scenario.system_path))
    parameters, seed = run_parameters(scenario, system)
    return simulation_class(reuse)(system, scenario.step, parameters, scenario.timetables,
                                   scenario.events, scenario.log_inputs, seed, use, scenario.stops)


def run_scenario(scenario, log_path: Path, metadata: dict[str, str] | None = None,
                 reuse: str = "reset", trim: bool = True, trim_ignores: tuple[str, ...] = (),
                 trim_dir: str | Path | None = None, use: tuple = (), progress=None) -> dict:
    """Fly a (modified) scenario on its system once, logging to ``log_path``; returns run facts.

    ``reuse="reset"`` keeps this worker's instantiated FMUs between runs (fmi2Reset);
    ``"reinstantiate"`` instantiates and frees them for every run, as ``upset run`` does.
    ``trim``: trim first (:func:`trim_simulation`) when the scenario asks for it; ``use``: FMU
    swaps; ``progress``: the runner's progress callback.
    """
    simulation = prepared_simulation(scenario, reuse, use)
    trimmed = trim_simulation(simulation, scenario, trim_ignores, trim_dir) if trim else None
    meta = {"scenario": scenario.name, "scenario_file": str(scenario.source_path),
            "system_file": str(scenario.system_path), "recovery": json.dumps(dict(scenario.recovery)),
            "initial": json.dumps(dict(scenario.initial)), "seed": str(scenario.seed)}
    if trimmed is not None:
        meta["trim"] = json.dumps(trimmed)
    meta.update(metadata or {})
    result = simulation.run(scenario.duration, Path(log_path), meta, record=False, progress=progress)
    return {"wall_time": result.wall_time, "steps": result.steps, "stopped": result.stopped,
            "reused_fmus": len(simulation.reused), "fresh_fmus": simulation.fresh,
            "simulation": type(simulation).__name__, "trim": trimmed}


def run_scenario_request(request: RunRequest) -> dict:
    """The default run function: the base scenario with the request's values, on the real system."""
    scenario = apply_values(base_scenario(request.scenario_path), request.values, request.seed,
                            request.duration)
    metadata = {"campaign": request.campaign, "run_id": request.run_id, "run_index": str(request.index),
                "campaign_values": json.dumps(request.values, sort_keys=True)}
    return run_scenario(scenario, Path(request.log_path), metadata, request.reuse, request.trim,
                        tuple(request.trim_ignores), request.trim_dir)


def request_scenario(request: RunRequest):
    """The scenario a request flies (base scenario with its values)."""
    return apply_values(base_scenario(request.scenario_path), request.values, request.seed,
                        request.duration)


def trim_key_of(request: RunRequest) -> str | None:
    """The operating point a request is trimmed at (None: no trim). Reads modelDescriptions only."""
    if not request.trim:
        return None
    scenario = request_scenario(request)
    if not wants_trim(scenario):
        return None
    parameters, seed = run_parameters(scenario, _system(Path(scenario.system_path)))
    return _trim_key(scenario, parameters, seed, tuple(request.trim_ignores))


def trim_job(request: RunRequest, run_function=None) -> dict:
    """Worker job of the campaign's trim phase: trim the request's operating point into the cache."""
    start = time.perf_counter()
    try:
        simulation = prepared_simulation(request_scenario(request), request.reuse)
        display = trim_simulation(simulation, request_scenario(request), tuple(request.trim_ignores),
                                  request.trim_dir)
        return {"run_id": request.run_id, "ok": True, "display": display,
                "wall_time": time.perf_counter() - start}
    except Exception as exc:  # noqa: BLE001 - stored in the cache; the runs report it
        return {"run_id": request.run_id, "ok": False, "error": _error_text(exc),
                "wall_time": time.perf_counter() - start}


# ------------------------------------------------------------------------------ metrics
def recovery_criteria(recovery: dict[str, float]):
    """A scenario's ``[recovery]`` limits (SI) as :class:`analysis.recovery.RecoveryCriteria`."""
    from analysis.recovery import RecoveryCriteria

    return RecoveryCriteria.from_mapping(dict(recovery))


def _criteria_from_log(meta: dict[str, str]):
    text = meta.get("recovery", "")
    try:
        recovery = json.loads(text) if text else {}
    except ValueError:
        import ast

        recovery = ast.literal_eval(text)  # older logs: repr(dict)
    return recovery_criteria(recovery)


def _plain(value: object) -> object:
    if isinstance(value, bool):
        return value
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def log_metrics(log_path: Path | str) -> dict[str, object]:
    """The results-table metrics of one run log (SI: rad, m, s)."""
    from analysis.flight import Flight
    from master.logging import read_log, read_metadata

    tables = read_log(log_path)
    flight = Flight.from_log(tables)
    if flight.time.size == 0:
        raise ValueError(f"run log {log_path} has no steps")
    meta = read_metadata(log_path)
    summary = flight.summary(_criteria_from_log(meta))
    qlc = flight.qlc()
    limiting = flight.get("mda.limiting_active", 0.0)
    return {
        "peak_alpha": summary.peak_alpha, "nz_min": summary.nz_min, "nz_max": summary.nz_max,
        "max_bank": summary.max_bank, "altitude_lost": summary.altitude_lost,
        "upset_onset": _plain(summary.upset_onset), "recovered": bool(summary.recovered),
        "recovery_time": _plain(summary.recovery_time), "qlc_count": int(qlc.count),
        "loss_of_control": bool(qlc.loss_of_control),
        "mda_limiting_fraction": float(limiting.mean()) if limiting.size else 0.0,
        "sim_end_time": float(flight.time[-1]),
        "stopped": meta.get("stopped") or None,  # the [[stop]] that ended the run, e.g. ground impact
    }


# ------------------------------------------------------------------------------ records
def write_json_atomic(path: Path, data: dict) -> None:
    """Write ``data`` as JSON to ``path`` atomically (temporary file in the folder, then replace)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8") as handle:
        json.dump(data, handle, indent=1, sort_keys=True, allow_nan=False, default=str)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)


def _error_text(exc: BaseException) -> str:
    text = f"{type(exc).__name__}: {exc}"
    return text if len(text) < 4000 else text[:4000] + " ..."


def started_marker(request: RunRequest) -> Path:
    """``runs/.<run_id>.started``: exists while the run is in progress (left behind by a crash)."""
    result = Path(request.result_path)
    return result.with_name(f".{result.stem}.started")


def execute_run(request: RunRequest, run_function: RunFunction | None = None) -> dict[str, object]:
    """Run one request, compute its metrics, write its result file; returns the record."""
    run_function = run_function or run_scenario_request
    marker = started_marker(request)
    marker.parent.mkdir(parents=True, exist_ok=True)
    marker.write_text(str(os.getpid()))
    start = time.perf_counter()
    error: str | None = None
    trace = ""
    info = None
    try:
        info = run_function(request)
    except Exception as exc:  # noqa: BLE001 - a failing run is recorded, the campaign goes on
        error, trace = _error_text(exc), traceback.format_exc(limit=8)
    metrics: dict[str, object] = dict.fromkeys(METRICS)
    metrics_error = None
    if Path(request.log_path).exists():
        try:
            metrics.update(log_metrics(request.log_path))
        except Exception as exc:  # noqa: BLE001 - e.g. a run that failed before its first step
            metrics_error = _error_text(exc)
    elif error is None:
        metrics_error = f"run function wrote no log at {request.log_path}"
    if error is None and metrics_error is not None:
        error = f"metrics: {metrics_error}"
    record = {
        "version": RESULT_VERSION, "campaign": request.campaign, "index": request.index,
        "run_id": request.run_id, "values": request.values, "seed": request.seed,
        "status": "failed" if error else "ok", "error": error, "traceback": trace,
        "log_path": request.log_path, "metrics": {k: _plain(v) for k, v in metrics.items()},
        "wall_time": time.perf_counter() - start, "worker_pid": os.getpid(),
        "run_info": info if isinstance(info, dict) else None,
    }
    write_json_atomic(Path(request.result_path), record)
    marker.unlink(missing_ok=True)
    return record


def request_dict(request: RunRequest) -> dict:
    return asdict(request)

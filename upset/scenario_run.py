"""One scenario run: a scenario's values applied, its system prepared and trimmed, flown and logged.

:func:`run_scenario` is what ``upset run`` and every campaign run do: the scenario's ``[initial]``
start values and ``[parameters.*]`` set into the components, the trim solved through the FMUs when
``[initial]`` asks for one (:mod:`upset.trim`; memoised per process and, for a campaign, in one
cache file per operating point), then the run on the master's :class:`~master.runner.Simulation`
with the scenario's time tables, events, stops and logged inputs.
"""

from __future__ import annotations

import copy
import errno
import hashlib
import json
import os
from dataclasses import replace
from pathlib import Path

from master.campaign.records import error_text, interrupted, write_json_atomic
from master.file_version import FileVersion, file_version
from master.interface import read_interface
from master.reuse import simulation_class
from master.ssp import read_ssd
from upset.scenario import Quantity, run_time_problem, seed_problem
from upset.scene import SceneRunLogger
from upset.targets import Target, unit_dimension
from upset.trim import TrimMapping, TrimRequest, trim, trim_parameters

#: scenario ``[initial]`` key -> (component, variable) set as a start value (until trim is solved).
INITIAL_TARGETS = {
    "altitude": ("eom", "init_altitude"), "airspeed": ("eom", "init_V_tas"),
    "flight_path": ("eom", "init_theta"), "heading": ("eom", "init_psi"),
    "north": ("eom", "init_north"), "east": ("eom", "init_east"), "mass": ("eom", "mass"),
    "cg_frac_mac": ("aero", "cg_frac_mac"),
}


def initial_parameters(initial: dict[str, float], system) -> dict[str, dict[str, object]]:
    """Start values from a scenario's ``[initial]`` table for the components that have them."""
    out: dict[str, dict[str, object]] = {}
    for key, value in initial.items():
        target = INITIAL_TARGETS.get(key)
        if target is None or target[0] not in system.components:
            continue
        variables = read_interface(system.source_path(target[0])).variables
        if target[1] in variables:
            out.setdefault(target[0], {})[target[1]] = float(value)
    return out


def apply_values(scenario, values: dict[str, object], seed: int | None, duration: float | None):
    """A copy of ``scenario`` with the run's values set (targets as in :class:`spec.Target`)."""
    parameters = copy.deepcopy(scenario.parameters)
    initial, recovery = dict(scenario.initial), dict(scenario.recovery)
    head = {"seed": scenario.seed, "duration": scenario.duration, "step": scenario.step}
    if duration is not None:
        head["duration"] = duration
    for name, value in values.items():
        target = Target.parse(name)
        if target.section == "scenario":
            head[target.variable] = _seed(value) if target.variable == "seed" else float(value)
        elif target.section == "initial":
            initial[target.variable] = float(value)
        elif target.section == "recovery":
            recovery[target.variable] = float(value)
        else:
            parameters.setdefault(target.component, {})[target.variable] = value
    if seed is not None and "scenario.seed" not in values:
        head["seed"] = seed
    problem = seed_problem(head["seed"]) or run_time_problem(head["duration"], head["step"])
    if problem:
        field_path = "scenario.seed" if problem.startswith("seed") else \
            "scenario.step" if problem.startswith("step") else "scenario.duration"
        raise scenario.error(field_path, problem)
    return replace(scenario, parameters=parameters, initial=initial, recovery=recovery, **head)


class ParameterUnitError(ValueError):
    """A unit parameter set with a quantity of another dimension than the unit its FMU declares."""


def check_parameter_units(system, parameters: dict[str, dict[str, object]]) -> None:
    """Every quantity given with a unit (:class:`upset.scenario.Quantity`) has the dimension of the
    unit the FMU's modelDescription declares for that parameter; raises ParameterUnitError."""
    for component, values in parameters.items():
        if component not in system.components:
            continue
        variables = None
        for name, value in values.items():
            if not isinstance(value, Quantity):
                continue
            if variables is None:
                variables = read_interface(system.source_path(component)).variables
            declared = variables[name].unit if name in variables else None
            wanted = unit_dimension(declared)
            if wanted is not None and wanted != value.dimension:
                raise ParameterUnitError(
                    f"{component}.{name} = '{value.text}': that is a {value.dimension}, but the FMU of "
                    f"'{component}' declares {name} in '{declared}' (a {wanted})")


def _seed(value: object) -> object:
    """An integral seed value as int (a float such as 3.0 from a table); anything else as it is,
    for :func:`upset.scenario.seed_problem` to name."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


def run_parameters(scenario, system) -> tuple[dict[str, dict[str, object]], int | None]:
    """Unit parameters of a run and the seed to hand to the runner.

    The ``[initial]`` start values go first (``initial_parameters``, the trim request
    until trim exists), then ``[parameters.*]``. The runner sets its ``seed`` into *every*
    component's Integer parameter ``seed``; when the campaign sets one component's seed
    (``atmosphere.seed``) the run seed is written explicitly into the others instead.
    """
    parameters = initial_parameters(dict(scenario.initial), system)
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


_SYSTEMS: dict[tuple[str, FileVersion], object] = {}


def _system(path: Path):
    key = (str(path), file_version(path))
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
    """A scenario asks for a trim when ``[initial]`` has altitude and airspeed and upset.trim exists."""
    return {"altitude", "airspeed"} <= dict(scenario.initial).keys()


def _trim_file(trim_dir: str | Path, key: str) -> Path:
    return Path(trim_dir) / f"{hashlib.sha256(key.encode()).hexdigest()[:20]}.json"


class CampaignTrimError(RuntimeError):
    """The trim of a run's operating point failed (recorded once in the campaign's trim cache)."""


def trim_simulation(simulation, scenario, ignores: tuple[str, ...] = (),
                    trim_dir: str | Path | None = None) -> dict | None:
    """Trim ``simulation`` for the scenario's ``[initial]`` request (``upset.trim``); sets the
    trimmed parameters and returns the trim's display values (None: the scenario wants no trim).

    Solutions are memoised per worker and, with ``trim_dir``, shared through one JSON file per
    operating point (:func:`_trim_key`), so a campaign trims each operating point once. A trim
    that failed is stored too and raised again as :class:`CampaignTrimError`.
    """
    if not wants_trim(scenario):
        return None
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
            if interrupted():  # an interrupt that a unit turned into an error: not the trim's fault
                raise KeyboardInterrupt(f"interrupted during the trim ({error_text(exc)})") from None
            _TRIMS[key] = f"trim failed: {error_text(exc)}"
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
    system = _system(Path(scenario.system_path))
    parameters, seed = run_parameters(scenario, system)
    check_parameter_units(system, parameters)
    return simulation_class(reuse)(system, scenario.step, parameters, scenario.timetables,
                                   scenario.events, scenario.log_inputs, seed, use, scenario.stops)


def scenario_metadata(scenario, trimmed: dict | None) -> dict[str, str]:
    """The run log's metadata of a scenario run (what the reports and the recovery criteria read)."""
    meta = {"scenario": scenario.name, "scenario_file": str(scenario.source_path),
            "system_file": str(scenario.system_path), "recovery": json.dumps(dict(scenario.recovery)),
            "initial": json.dumps(dict(scenario.initial)), "seed": str(scenario.seed)}
    if trimmed is not None:
        meta["trim"] = json.dumps(trimmed, sort_keys=True)  # the same bytes from the memo or the cache
    return meta


class RunFailedError(RuntimeError):
    """A run failed; its partial log is kept beside the previous complete one (named in the message)."""


class RunInterruptedError(RuntimeError):
    """A run was interrupted (SIGINT): its log is closed at the last step, kept as ``.partial``."""


class DiskFullError(RuntimeError):
    """No space was left for the run log (the message names the file)."""


def partial_path(log_path: Path) -> Path:
    """``<name>.mcap.partial``: where a run logs until it completes."""
    return log_path.with_name(log_path.name + ".partial")


def run_logged(simulation, duration: float, log_path: Path, meta: dict[str, str], progress):
    """Run into ``<log>.partial`` and rename it to ``log_path`` once complete, so that a failed run
    never replaces an earlier complete log; a failed run's partial log stays for diagnosis."""
    partial = partial_path(log_path)
    log_path.parent.mkdir(parents=True, exist_ok=True)
    try:
        result = simulation.run(duration, partial, meta, record=False, progress=progress,
                                logger_factory=SceneRunLogger)  # the log also carries the 3D scene
    except KeyboardInterrupt:
        raise
    except OSError as exc:
        if exc.errno != errno.ENOSPC:
            raise
        raise DiskFullError(f"no space left on the device for the run log {partial} (kept as far as it "
                            f"got; the previous log {log_path}, if any, is unchanged)") from None
    except Exception as exc:
        if not partial.exists():
            raise
        raise RunFailedError(f"{type(exc).__name__}: {exc} (the partial log of the failed run is kept at "
                             f"{partial}; the previous log {log_path}, if any, is unchanged)") from exc
    if getattr(result, "interrupted", None):
        raise RunInterruptedError(f"{result.interrupted}: the log of the interrupted run is kept at "
                                  f"{partial}; the previous log {log_path}, if any, is unchanged")
    os.replace(partial, log_path)
    return result


def run_scenario(scenario, log_path: Path, metadata: dict[str, str] | None = None,
                 reuse: str = "reset", trim: bool = True, trim_ignores: tuple[str, ...] = (),
                 trim_dir: str | Path | None = None, use: tuple = (), progress=None,
                 should_interrupt=None) -> dict:
    """Fly a (modified) scenario on its system once, logging to ``log_path``; returns run facts.

    ``reuse="reset"`` keeps this worker's instantiated FMUs between runs (fmi2Reset);
    ``"reinstantiate"`` instantiates and frees them for every run, as ``upset run`` does.
    ``trim``: trim first (:func:`trim_simulation`) when the scenario asks for it; ``use``: FMU
    swaps; ``progress``: the runner's progress callback; ``should_interrupt()``: a reason text ends the
    run at that step (:class:`RunInterruptedError`, the log kept as ``.partial``).
    """
    simulation = prepared_simulation(scenario, reuse, use)
    simulation.should_interrupt = should_interrupt
    trimmed = trim_simulation(simulation, scenario, trim_ignores, trim_dir) if trim else None
    meta = scenario_metadata(scenario, trimmed)
    meta.update(metadata or {})
    result = run_logged(simulation, scenario.duration, Path(log_path), meta, progress)
    return {"wall_time": result.wall_time, "steps": result.steps, "stopped": result.stopped,
            "terminated": result.terminated,
            "initialization_warning": result.initialization.warning(),
            "reused_fmus": len(simulation.reused), "fresh_fmus": simulation.fresh,
            "simulation": type(simulation).__name__, "trim": trimmed}



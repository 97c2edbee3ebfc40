"""One scenario run: a scenario's values applied, its system prepared and trimmed, flown and logged.

:func:`run_scenario` is what ``upset run`` and every campaign run do: the scenario's ``[initial]``
start values and ``[parameters.*]`` set into the components, the trim solved through the FMUs when
``[initial]`` asks for one (:mod:`upset.trim`; memoised per process and, for a campaign, in one
cache file per operating point), then the run on the master's :class:`~master.runner.Simulation`
with the scenario's time tables, events, stops and logged inputs.
"""

from __future__ import annotations

import copy
import hashlib
import json
from dataclasses import replace
from pathlib import Path

from master.campaign.records import error_text, write_json_atomic
from master.interface import read_interface
from master.reuse import simulation_class
from master.ssp import read_ssd
from upset.scene import SceneRunLogger
from upset.targets import Target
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


_SYSTEMS: dict[tuple[str, int], object] = {}


def _system(path: Path):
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
    result = simulation.run(scenario.duration, Path(log_path), meta, record=False, progress=progress,
                            logger_factory=SceneRunLogger)  # the log also carries the 3D scene
    return {"wall_time": result.wall_time, "steps": result.steps, "stopped": result.stopped,
            "reused_fmus": len(simulation.reused), "fresh_fmus": simulation.fresh,
            "simulation": type(simulation).__name__, "trim": trimmed}



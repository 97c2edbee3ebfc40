"""Replay one component of an earlier run: its inputs fed from the run's log, nothing else flown.

The thesis ran its motion drive algorithm over recorded flights; this does the same for any unit
(or a third-party FMU swapped in for it). Each input of the component that the system connects to
another component's output becomes a step time table of that output's logged samples (held over
each communication step, unit conversions of the connection applied), so the unit sees exactly
what it saw in the run. Parameters, step and seed are taken from the log's metadata.
"""

from __future__ import annotations

import json
from pathlib import Path

from master.checks import check_system
from master.interface import read_interface
from master.logging import read_log, read_metadata
from master.runner import RunResult, Simulation, Swap, TimeTable
from master.ssp import Component, System, read_ssd


class ReplayError(ValueError):
    """The log cannot drive the component (names the log, the component and what is missing)."""


def recorded_inputs(tables: dict, metadata: dict[str, str], system: System, component: str,
                    source: str = "the log") -> list[TimeTable]:
    """Step time tables for ``component``'s connected inputs from the logged source outputs
    (``tables``, ``metadata``: :func:`master.logging.read_log` / ``read_metadata`` of ``source``)."""
    fmus = {name: read_interface(system.source_path(name)) for name in system.components}
    conversions = check_system(system, fmus).conversions
    step = float(metadata.get("step") or 0.0)
    timetables = []
    for connection in system.connections:
        if connection.end_element != component:
            continue
        end = fmus[component].variables[connection.end_connector]
        if end.type != "Real":
            raise ReplayError(f"{source}: input '{component}.{connection.end_connector}' is {end.type}; "
                              "replay drives Real inputs only")
        frame = tables.get(connection.start_element)
        if frame is None or connection.start_connector not in frame:
            raise ReplayError(f"{source}: no logged '{connection.start_element}.{connection.start_connector}'"
                              f" to drive input '{component}.{connection.end_connector}'")
        conversion = conversions.get(connection)
        scale, offset = (conversion.scale, conversion.offset) if conversion else (1.0, 0.0)
        # sample k holds from half a step before t_k: time lookups are immune to round-off
        times = [t - 0.5 * step for t in frame["time"].tolist()]
        values = [scale * v + offset for v in frame[connection.start_connector].tolist()]
        timetables.append(TimeTable(component, connection.end_connector, times, values, "step"))
    if not timetables:
        raise ReplayError(f"component '{component}' has no connected inputs in system '{system.name}'")
    return timetables


def replay(log_path: Path | str, component: str, out_path: Path | str, *, system: System | None = None,
           use: tuple[Swap, ...] = ()) -> RunResult:
    """Run ``component`` alone over the log of an earlier run, logging to ``out_path`` (MCAP).

    ``system`` defaults to the run's system file (metadata ``system_file``); ``use`` swaps the
    component's FMU (its name map renames the replayed inputs and the run's parameters)."""
    log_path = Path(log_path)
    if not log_path.is_file():
        raise ReplayError(f"run log {log_path} does not exist")
    metadata, tables = read_metadata(log_path), read_log(log_path)
    if system is None:
        if not metadata.get("system_file"):
            raise ReplayError(f"{log_path}: no 'system_file' in the metadata; give the system it ran on "
                              "(the 'system' argument)")
        system = read_ssd(metadata["system_file"])
    if component not in system.components:
        raise ReplayError(f"{log_path}: component '{component}' not in system '{system.name}' "
                          f"(components: {', '.join(system.components)})")
    inputs = recorded_inputs(tables, metadata, system, component, str(log_path))
    alone = System(f"replay_{component}", base_dir=system.base_dir, start_time=system.start_time)
    original = system.components[component]
    alone.add_component(Component(component, original.source, bindings=list(original.bindings)))
    parameters = json.loads(metadata.get("parameters") or "{}").get(component, {})
    seed = int(metadata["seed"]) if metadata.get("seed") else None
    simulation = Simulation(alone, float(metadata["step"]), {component: parameters}, inputs, seed=seed,
                            use=use)
    last = max(float(tables[c.start_element]["time"].iloc[-1]) for c in system.connections
               if c.end_element == component)
    steps = round((last - system.start_time) / simulation.step)
    meta = {"replay_of": str(log_path), "replayed_component": component}
    return simulation.run(steps * simulation.step, Path(out_path), meta, record=False)

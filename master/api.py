"""A small Python API for master scripts: load, set parameters, trim, run, read the log; campaigns.

Everything the command line does, for a script or a notebook::

    from master import api

    scenario = api.load_scenario("scenarios/s1_nagoya_deep_stall.toml")
    scenario = api.set_parameters(scenario, {"pilot.reaction_delay": "3 s", "aero.variant": "original_hold"})
    run = api.run(scenario, "out/s1_delay3.mcap", trim=True)      # trims first when [initial] asks
    print(run.summary.as_display(), run.metrics["qlc_count"])
    tables = api.read_log(run.log_path)                            # {unit: pandas.DataFrame}

    result = api.run_campaign("scenarios/campaigns/s1_pilots.toml", workers=2)
    print(result.table[["run_id", "pilot.reaction_delay", "recovered"]])

Values are SI numbers or ``"value unit"`` strings, targets are dotted (``component.variable``,
``initial.altitude``, ``recovery.hold_time``, ``scenario.seed``), exactly as in campaign files.

:func:`run` loads the FMUs into *this* process (pythonfmu embeds Python in-process): do not fork
this process afterwards (``multiprocessing`` with the ``fork`` start method); campaigns use
spawned workers for that reason.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from master.campaign import CampaignResult, load_campaign, run_campaign  # noqa: F401 - re-exported
from master.campaign.execute import apply_values, log_metrics, run_scenario
from master.campaign.spec import Target
from master.logging import read_log, read_metadata  # noqa: F401 - re-exported
from master.scenario import Scenario, load_scenario  # noqa: F401 - re-exported

__all__ = ["RunOutcome", "flight", "load_campaign", "load_scenario", "load_system", "read_log",
           "read_metadata", "run", "run_campaign", "set_parameters", "summary", "trim", "value_in_si"]


def load_system(path: Path | str):
    """A system structure: ``.ssd``, ``.ssp`` (extracted) or the project's TOML system format."""
    path = Path(path)
    if path.suffix == ".ssp":
        from master.ssp import read_ssp

        return read_ssp(path)
    if path.suffix == ".toml":
        from master.system_file import load_system_toml

        return load_system_toml(path)
    from master.ssp import read_ssd

    return read_ssd(path)


def value_in_si(value: object, target: str) -> object:
    """A value for a target: numbers and plain strings as they are, quantity strings in SI."""
    from master.campaign.spec import _dimension
    from master.scenario import _is_quantity_like, parse_quantity

    if isinstance(value, str) and _is_quantity_like(value):
        dimension = _dimension(Target.parse(target))
        number, got = parse_quantity(value, dimension)
        if dimension is not None and got != dimension:
            raise ValueError(f"{target}: '{value}' is a {got}, expected a {dimension}")
        return number
    return value


def set_parameters(scenario: Scenario, values: dict[str, object], seed: int | None = None) -> Scenario:
    """A copy of ``scenario`` with dotted targets set (``{"pilot.reaction_delay": "2 s"}``).

    ``seed`` replaces the scenario's seed (set into every component's Integer ``seed``).
    """
    return apply_values(scenario, {name: value_in_si(v, name) for name, v in values.items()}, seed, None)


def simulation(scenario: Scenario, reuse: bool = False):
    """A :class:`master.runner.Simulation` prepared for the scenario (parameters, inputs, seed)."""
    from master.campaign.execute import prepared_simulation

    return prepared_simulation(scenario, "reset" if reuse else "reinstantiate")


def trim(scenario: Scenario):
    """Trim the scenario's system for its ``[initial]`` request through the FMUs.

    Returns :class:`master.trim.TrimResult` (alpha, pitch, stabilizer, column, elevator, throttle,
    residual and the parameters that start a run in trim). Raises ``NotImplementedError`` when
    ``master.trim`` is not available and ``master.trim.TrimError`` when no trim exists.
    """
    try:
        from master.trim import TrimRequest
        from master.trim import trim as solve
    except ImportError as exc:  # pragma: no cover - trim is part of the project now
        raise NotImplementedError("master.trim is not available in this version") from exc
    return solve(simulation(scenario), TrimRequest.from_mapping(dict(scenario.initial)))


@dataclass
class RunOutcome:
    """A finished run: its log, the analysis summary and the campaign metrics of that log."""

    log_path: Path
    info: dict
    metrics: dict

    @property
    def summary(self):
        """:class:`analysis.recovery.RunSummary` of the log (peaks, altitude lost, recovery)."""
        return summary(self.log_path)


def run(scenario: Scenario | Path | str, log_path: Path | str, *, values: dict[str, object] | None = None,
        seed: int | None = None, duration: float | None = None, trim: bool = True,
        metadata: dict[str, str] | None = None) -> RunOutcome:
    """Fly a scenario once (in this process) and log it to ``log_path`` (MCAP).

    ``values`` / ``seed`` as in :func:`set_parameters`; ``duration`` [s] shortens or lengthens the
    run; ``trim`` trims first when the scenario's ``[initial]`` has altitude and airspeed.
    Raises :class:`master.runner.RunError` when an FMU fails (the log is closed first).
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    in_si = {n: value_in_si(v, n) for n, v in (values or {}).items()}
    scenario = apply_values(scenario, in_si, seed, duration)
    log_path = Path(log_path)
    info = run_scenario(scenario, log_path, metadata, reuse="reinstantiate", trim=trim)
    return RunOutcome(log_path, info, log_metrics(log_path))


def flight(log_path: Path | str):
    """:class:`analysis.flight.Flight` of a run log (signals on the EOM's time base)."""
    from analysis.flight import Flight

    return Flight.from_log(read_log(log_path))


def summary(log_path: Path | str):
    """:class:`analysis.recovery.RunSummary` of a run log, with the scenario's recovery criteria."""
    from master.campaign.execute import _criteria_from_log

    return flight(log_path).summary(_criteria_from_log(read_metadata(log_path)))

"""Campaign files (TOML): a base scenario, a grid and/or random distributions, samples, a master seed.

The format is documented in ``docs/campaigns.md``. :func:`load_campaign` validates the whole file
and raises one :class:`CampaignError` listing every problem with file, line, field and the nearest
valid name (the located-issue helpers of :mod:`upset.scenario` are reused). :meth:`Campaign.plan`
expands it into :class:`RunPlan` s, one per run, fully determined by the file and its master seed:

* run ``i`` is grid point ``i // samples`` and sample ``k = i % samples``;
* the random draws of sample ``k`` for target ``x`` come from
  ``numpy.random.SeedSequence(master_seed, spawn_key=(k, 1, crc32(x)))``, so every grid point sees
  the same draws of sample ``k`` (common random numbers: a sweep compares like with like) and adding
  a distribution does not change the draws of the others;
* the run seed (set into every component's Integer parameter ``seed``) of sample ``k`` is the first
  31-bit word of ``SeedSequence(master_seed, spawn_key=(k, 0))`` unless ``seeds = "scenario"`` (keep
  the base scenario's seed) or ``scenario.seed`` is itself a grid or random target.

Nothing depends on the worker count, the backend or the order in which runs finish.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from master.campaign.engine import RunPlan
from master.interface import read_interface
from master.ssp import read_ssd
from upset.scenario import (
    INITIAL_KEYS,
    RECOVERY_KEYS,
    UNITS,
    ScenarioError,
    ScenarioIssue,
    _lookup_line,
    field_lines,
    file_name_problem,
    is_quantity_like,
    load_scenario,
    nearest,
    parse_quantity,
    suggest_unit,
)
from upset.targets import Target, dimension_of, unit_dimension

DISTRIBUTIONS = ("uniform", "normal", "choice")
#: keys of each distribution table (``unit`` converts plain numbers; ``integer`` rounds the draw)
DISTRIBUTION_KEYS = {
    "uniform": ("distribution", "low", "high", "unit", "integer"),
    "normal": ("distribution", "mean", "std", "low", "high", "unit", "integer"),
    "choice": ("distribution", "values", "weights", "unit"),
}
CAMPAIGN_KEYS = ("name", "description", "scenario", "samples", "seed", "seeds", "duration", "trim",
                 "trim_ignores")
SECTIONS = ("campaign", "grid", "random", "notes")
SEED_MODES = ("derived", "scenario")
#: scenario fields a campaign may vary (``scenario.<key>``)
SCENARIO_TARGETS = ("seed", "duration", "step")
#: the largest run seed (FMI Integer is int32)
SEED_MASK = 0x7FFFFFFF


class CampaignError(ValueError):
    """Every problem found in a campaign file, one per line of the message (``.issues``)."""

    def __init__(self, issues: list[ScenarioIssue]) -> None:
        self.issues = sorted(issues, key=lambda issue: issue.line or 0)
        if len(self.issues) == 1:
            text = str(self.issues[0])
        else:
            text = f"{len(self.issues)} errors in campaign file:\n" + "\n".join(
                f"  {issue}" for issue in self.issues)
        super().__init__(text)


@dataclass(frozen=True)
class Distribution:
    """A random distribution over one target; numbers in SI (converted from ``unit``)."""

    kind: str
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    std: float | None = None
    values: tuple = ()
    weights: tuple[float, ...] | None = None
    integer: bool = False

    def draw(self, rng: np.random.Generator) -> object:
        """One draw (a Python number or the chosen value)."""
        if self.kind == "uniform":
            if self.integer:
                return int(rng.integers(int(self.low), int(self.high), endpoint=True))
            return float(rng.uniform(self.low, self.high))
        if self.kind == "normal":
            value = float(rng.normal(self.mean, self.std))
            if self.low is not None or self.high is not None:  # clipped normal
                value = float(np.clip(value, -math.inf if self.low is None else self.low,
                                      math.inf if self.high is None else self.high))
            return int(round(value)) if self.integer else value
        index = int(rng.choice(len(self.values), p=None if self.weights is None else list(self.weights)))
        value = self.values[index]
        return value.item() if isinstance(value, np.generic) else value


@dataclass
class Campaign:
    """A validated campaign file."""

    name: str
    description: str
    source_path: Path
    scenario_path: Path
    samples: int
    master_seed: int
    seeds: str
    grid: dict[str, list[object]]
    random: dict[str, Distribution]
    duration: float | None = None
    trim: bool = True
    trim_ignores: tuple[str, ...] = ()
    field_lines: dict[str, int] = field(default_factory=dict, repr=False)

    @property
    def targets(self) -> list[str]:
        """Every varied target, grid first, in file order."""
        return list(self.grid) + list(self.random)

    @property
    def grid_points(self) -> list[dict[str, object]]:
        """The Cartesian product of the grid axes (one empty point when there is no grid)."""
        names = list(self.grid)
        return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*self.grid.values())]

    @property
    def run_count(self) -> int:
        return len(self.grid_points) * self.samples

    def sample_seed(self, sample: int) -> int:
        """The run seed of sample ``sample`` (31 bits, from the master seed)."""
        state = np.random.SeedSequence(self.master_seed, spawn_key=(sample, 0)).generate_state(1)
        return int(state[0]) & SEED_MASK

    def sample_draws(self, sample: int) -> dict[str, object]:
        """The random values of sample ``sample``, one independent stream per target."""
        draws = {}
        for name, distribution in self.random.items():
            stream = np.random.SeedSequence(self.master_seed,
                                            spawn_key=(sample, 1, zlib.crc32(name.encode())))
            draws[name] = distribution.draw(np.random.default_rng(stream))
        return draws

    def plan(self) -> list[RunPlan]:
        """Every run of the campaign, in index order."""
        runs = []
        width = max(4, len(str(max(self.run_count - 1, 0))))
        points = self.grid_points
        draws = [self.sample_draws(k) for k in range(self.samples)]
        varies_seed = "scenario.seed" in self.targets
        for g, point in enumerate(points):
            for k in range(self.samples):
                index = g * self.samples + k
                seed = None if (self.seeds == "scenario" or varies_seed) else self.sample_seed(k)
                runs.append(RunPlan(index, f"r{index:0{width}d}", g, k, {**point, **draws[k]}, seed))
        return runs

    def fmu_identity(self) -> dict[str, str]:
        """GUID of each component's FMU in the base scenario's system ('missing' when not built)."""
        try:
            scenario_system = load_scenario(self.scenario_path, check_files=False).system_path
            system = read_ssd(scenario_system)
        except Exception:  # noqa: BLE001 - no readable system: nothing to identify
            return {}
        identity = {}
        for name in system.components:
            try:
                identity[name] = read_interface(system.source_path(name)).guid
            except Exception:  # noqa: BLE001
                identity[name] = "missing"
        return identity

    def state(self) -> dict:
        """What ``campaign.json`` records besides the plan: the files, the master seed, the samples."""
        return {"campaign_file": str(self.source_path), "scenario_file": str(self.scenario_path),
                "master_seed": self.master_seed, "samples": self.samples}

    def digest(self) -> str:
        """sha256 of the planned runs, the run settings, the FMUs' GUIDs and the base scenario text
        (a rebuilt FMU is another model: its results are not mixed with the old ones)."""
        settings = {"duration": self.duration, "trim": self.trim, "trim_ignores": list(self.trim_ignores),
                    "fmus": self.fmu_identity()}
        text = (json.dumps([r.key() for r in self.plan()]) + json.dumps(settings, sort_keys=True)
                + self.scenario_path.read_text(encoding="utf-8"))
        return hashlib.sha256(text.encode()).hexdigest()


# -- validation ----------------------------------------------------------------------------------
class _Check:
    def __init__(self, path: Path, lines: dict[str, int]) -> None:
        self.path, self.lines = path, lines
        self.issues: list[ScenarioIssue] = []
        self.targets: _Targets | None = None  # the base scenario's parameters, once known

    def add(self, field_path: str, message: str, suggestion: str | None = None) -> None:
        self.issues.append(ScenarioIssue(str(self.path), _lookup_line(self.lines, field_path), field_path,
                                         message, suggestion))

    def unknown(self, table: dict, valid: tuple[str, ...], prefix: str) -> None:
        for key in table:
            if key not in valid:
                path = f"{prefix}.{key}" if prefix else key
                self.add(path, f"unknown key '{key}' (valid: {', '.join(valid)})", nearest(key, valid))


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


class _Targets:
    """What the base scenario's system accepts: components, their parameters and units."""

    def __init__(self, scenario) -> None:
        self.components: dict[str, dict | None] = {}
        try:
            system = read_ssd(scenario.system_path)
        except Exception:  # noqa: BLE001 - an unreadable system is reported when the run starts
            self.system_known = False
            return
        self.system_known = True
        for name in system.components:
            try:
                variables = read_interface(system.source_path(name)).variables
                self.components[name] = {v.name: v for v in variables.values() if v.causality == "parameter"}
            except Exception:  # noqa: BLE001 - FMU not built yet: names are checked at run time
                self.components[name] = None

    def variable(self, component: str, name: str):
        table = self.components.get(component)
        return None if table is None else table.get(name)


def _check_target(check: _Check, name: object, path: str, targets: _Targets) -> Target | None:
    if not isinstance(name, str) or "." not in name or name.startswith(".") or name.endswith("."):
        check.add(path, f"target {name!r} is not 'component.variable', 'initial.<key>', "
                  "'recovery.<key>' or 'scenario.<key>'")
        return None
    target = Target.parse(name)
    sections = {"scenario": SCENARIO_TARGETS, "initial": tuple(INITIAL_KEYS),
                "recovery": tuple(RECOVERY_KEYS)}
    if target.section in sections:
        valid = sections[target.section]
        if target.variable not in valid:
            check.add(path, f"'{target.variable}' is not a {target.section} key a campaign can vary "
                      f"(valid: {', '.join(valid)})", nearest(target.variable, valid))
            return None
        return target
    if not targets.system_known:
        return target
    if target.component not in targets.components:
        check.add(path, f"no component '{target.component}' in the base scenario's system "
                  f"(components: {', '.join(targets.components)})", nearest(target.component,
                                                                           list(targets.components)))
        return None
    parameters = targets.components[target.component]
    if parameters is not None and target.variable not in parameters:
        check.add(path, f"component '{target.component}' has no parameter '{target.variable}'",
                  nearest(target.variable, list(parameters)))
        return None
    return target


def _value(check: _Check, raw: object, target: Target, path: str, unit_factor: float = 1.0) -> object:
    """A grid value or distribution bound -> SI (numbers scaled by ``unit``, quantities converted)."""
    if isinstance(raw, bool):
        return raw
    if _is_number(raw):
        if not math.isfinite(raw):
            check.add(path, f"must be finite, got {raw!r}")
            return None
        return raw * unit_factor if unit_factor != 1.0 else raw
    if isinstance(raw, str):
        if not is_quantity_like(raw):
            return raw  # a plain string (String parameter such as a model variant)
        try:
            value, got = parse_quantity(raw, dimension_of(target))
        except ValueError as exc:
            check.add(path, str(exc), getattr(exc, "suggestion", None))
            return None
        wanted = dimension_of(target)
        if wanted is not None and got != wanted:
            check.add(path, f"'{raw}' is a {got}, expected a {wanted} for {target.name}")
            return None
        variable = check.targets.variable(target.component, target.variable) if (
            check.targets is not None and target.section == "parameter") else None
        declared = unit_dimension(variable.unit) if variable is not None else None
        if declared is not None and declared != got:
            check.add(path, f"'{raw}' is a {got}, but the FMU of '{target.component}' declares "
                      f"{target.variable} in '{variable.unit}' (a {declared})")
            return None
        return value
    check.add(path, f"expected a number, a 'value unit' string, a string or a boolean, got "
              f"{type(raw).__name__} {raw!r}")
    return None


def _unit_factor(check: _Check, table: dict, path: str) -> float | None:
    unit = table.get("unit")
    if unit is None:
        return 1.0
    if not isinstance(unit, str) or unit not in UNITS:
        check.add(f"{path}.unit", f"unknown unit {unit!r} (known: {', '.join(UNITS)})",
                  suggest_unit(str(unit)))
        return None
    return UNITS[unit][1]


_KIND_OK = {
    "Real": lambda v: _is_number(v),
    "Integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "Enumeration": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "Boolean": lambda v: isinstance(v, bool) or v in (0, 1),
    "String": lambda v: isinstance(v, str),
}


def _check_kind(check: _Check, target: Target | None, values: list[object], path: str,
                targets: _Targets) -> bool:
    """Values of a unit parameter must fit its FMU type (an Integer takes integers, ...)."""
    if target is None or target.section != "parameter":
        return True
    variable = targets.variable(target.component, target.variable)
    if variable is None or variable.type not in _KIND_OK:
        return True
    bad = [v for v in values if not _KIND_OK[variable.type](v)]
    if bad:
        hint = " (use integer = true for a random integer)" if variable.type == "Integer" else ""
        check.add(path, f"{target.name} is {variable.type} in its FMU; {bad[0]!r} does not fit{hint}")
        return False
    return True


def _grid(check: _Check, data: dict, targets: _Targets) -> dict[str, list[object]]:
    section = data.get("grid", {})
    if not isinstance(section, dict):
        check.add("grid", "must be a table [grid] of target = [values]")
        return {}
    grid = {}
    for name, raw in section.items():
        path = f"grid.{name}"
        target = _check_target(check, name, path, targets)
        if isinstance(raw, dict):  # { from = ..., to = ..., num = N, unit = ... }: evenly spaced
            check.unknown(raw, ("from", "to", "num", "unit"), path)
            factor = _unit_factor(check, raw, path)
            num = raw.get("num")
            if not (isinstance(num, int) and not isinstance(num, bool) and num >= 1):
                check.add(f"{path}.num", f"expected an integer >= 1, got {num!r}")
                continue
            if target is None or factor is None or "from" not in raw or "to" not in raw:
                if "from" not in raw or "to" not in raw:
                    check.add(path, "an evenly spaced axis needs 'from', 'to' and 'num'")
                continue
            lo = _value(check, raw["from"], target, f"{path}.from", factor)
            hi = _value(check, raw["to"], target, f"{path}.to", factor)
            if _is_number(lo) and _is_number(hi):
                values = [float(v) for v in np.linspace(lo, hi, num)]
                if _check_kind(check, target, values, path, targets):
                    grid[name] = values
            elif lo is not None and hi is not None:
                check.add(path, "'from' and 'to' must be numbers or quantities")
            continue
        if not isinstance(raw, list) or not raw:
            check.add(path, "must be a non-empty array of values or a table {from, to, num}")
            continue
        values = [_value(check, item, target, f"{path}[{k}]") if target else None
                  for k, item in enumerate(raw)]
        if target is not None and all(v is not None for v in values):
            if len({json.dumps(v) for v in values}) != len(values):
                check.add(path, "grid values must be distinct")
                continue
            if _check_kind(check, target, values, path, targets):
                grid[name] = values
    return grid


def _positive_or_none(check: _Check, value: object, path: str) -> None:
    if value is not None and (not _is_number(value) or value <= 0):
        check.add(path, f"must be a positive number, got {value!r}")


def _distribution(check: _Check, table: object, target: Target | None, path: str) -> Distribution | None:
    if not isinstance(table, dict):
        check.add(path, f"must be a table {{ distribution = \"{'|'.join(DISTRIBUTIONS)}\", ... }}")
        return None
    kind = table.get("distribution")
    if kind not in DISTRIBUTIONS:
        check.add(f"{path}.distribution", f"distribution {kind!r} is not one of {', '.join(DISTRIBUTIONS)}",
                  nearest(str(kind), DISTRIBUTIONS))
        return None
    check.unknown(table, DISTRIBUTION_KEYS[kind], path)
    factor = _unit_factor(check, table, path)
    if target is None or factor is None:
        return None
    integer = table.get("integer", False)
    if not isinstance(integer, bool):
        check.add(f"{path}.integer", f"expected true or false, got {integer!r}")
        return None

    def number(key: str, required: bool) -> float | None:
        if key not in table:
            if required:
                check.add(f"{path}.{key}", f"missing required key '{key}' for a {kind} distribution")
            return None
        value = _value(check, table[key], target, f"{path}.{key}", factor)
        if value is not None and not _is_number(value):
            check.add(f"{path}.{key}", f"must be a number or a quantity, got {table[key]!r}")
            return None
        return None if value is None else float(value)

    if kind == "uniform":
        low, high = number("low", True), number("high", True)
        if low is None or high is None:
            return None
        if not high > low:
            check.add(f"{path}.high", f"high ({table['high']!r}) must be above low ({table['low']!r})")
            return None
        return Distribution(kind, low=low, high=high, integer=integer)
    if kind == "normal":
        mean, std = number("mean", True), number("std", True)
        low, high = number("low", False), number("high", False)
        if mean is None or std is None:
            return None
        if not std > 0:
            check.add(f"{path}.std", f"std must be positive, got {table['std']!r}")
            return None
        if low is not None and high is not None and not high > low:
            check.add(f"{path}.high", f"high ({table['high']!r}) must be above low ({table['low']!r})")
            return None
        return Distribution(kind, low=low, high=high, mean=mean, std=std, integer=integer)
    raw_values = table.get("values")
    if not isinstance(raw_values, list) or not raw_values:
        check.add(f"{path}.values", "a choice needs a non-empty array 'values'")
        return None
    values = [_value(check, v, target, f"{path}.values[{k}]", factor) for k, v in enumerate(raw_values)]
    if any(v is None for v in values):
        return None
    weights = table.get("weights")
    if weights is not None:
        if not (isinstance(weights, list) and len(weights) == len(values)
                and all(_is_number(w) and w >= 0 for w in weights) and sum(weights) > 0):
            check.add(f"{path}.weights", f"weights must be {len(values)} numbers >= 0 with a positive sum")
            return None
        total = float(sum(weights))
        weights = tuple(float(w) / total for w in weights)
    return Distribution(kind, values=tuple(values), weights=weights)


def _random(check: _Check, data: dict, targets: _Targets, grid: dict) -> dict[str, Distribution]:
    section = data.get("random", {})
    if not isinstance(section, dict):
        check.add("random", "must be a table of [random.\"target\"] distribution tables")
        return {}
    result = {}
    for name, table in section.items():
        path = f"random.{name}"
        target = _check_target(check, name, path, targets)
        if name in grid:
            check.add(path, f"'{name}' is already a grid axis; vary a target in one place only")
            continue
        distribution = _distribution(check, table, target, path)
        if distribution is not None and distribution.kind != "choice":
            sample = [int(distribution.low or 0) if distribution.integer else 0.5]
            if not _check_kind(check, target, sample, path, targets):
                continue
        if distribution is not None and distribution.kind == "choice" and \
                not _check_kind(check, target, list(distribution.values), path, targets):
            continue
        if distribution is not None:
            result[name] = distribution
    return result


def load_campaign(path: Path | str) -> Campaign:
    """Read and validate a campaign file; raises :class:`CampaignError` listing every problem.

    The base scenario is loaded (and validated) too; its errors are raised as they are.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CampaignError([ScenarioIssue(str(path), None, "", f"cannot read campaign file: {exc}")]) \
            from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CampaignError([ScenarioIssue(str(path), None, "", f"TOML syntax error: {exc}")]) from None
    lines = field_lines(text)
    check = _Check(path, lines)
    check.unknown(data, SECTIONS, "")
    head = data.get("campaign")
    if not isinstance(head, dict):
        check.add("campaign", "missing section [campaign] (name, scenario, samples, seed)")
        raise CampaignError(check.issues)
    check.unknown(head, CAMPAIGN_KEYS, "campaign")
    name = head.get("name")
    if not isinstance(name, str) or file_name_problem(name):
        problem = file_name_problem(name) if isinstance(name, str) else f"expected a string, got {name!r}"
        check.add("campaign.name", f"{problem} (it names the output folder)")
    description = head.get("description", "")
    if not isinstance(description, str):
        check.add("campaign.description", f"expected a string, got {description!r}")
    samples = head.get("samples", 1)
    if not (isinstance(samples, int) and not isinstance(samples, bool) and samples >= 1):
        check.add("campaign.samples", f"expected an integer >= 1, got {samples!r}")
        samples = 1
    seed = head.get("seed", 0)
    if not (isinstance(seed, int) and not isinstance(seed, bool) and seed >= 0):
        check.add("campaign.seed", f"the master seed must be an integer >= 0, got {seed!r}")
        seed = 0
    seeds = head.get("seeds", "derived")
    if seeds not in SEED_MODES:
        check.add("campaign.seeds", f"{seeds!r} is not one of {', '.join(SEED_MODES)}",
                  nearest(str(seeds), SEED_MODES))
    duration = None
    if "duration" in head:
        raw = head["duration"]
        try:
            duration = float(raw) if _is_number(raw) else parse_quantity(str(raw), "time")[0]
            if not duration > 0:
                raise ValueError(f"must be positive, got {raw!r}")
        except ValueError as exc:
            check.add("campaign.duration", str(exc), getattr(exc, "suggestion", None))
            duration = None
    trim = head.get("trim", True)
    if not isinstance(trim, bool):
        check.add("campaign.trim", f"expected true or false, got {trim!r}")
    trim_ignores = head.get("trim_ignores", [])
    if not (isinstance(trim_ignores, list) and all(isinstance(t, str) and t for t in trim_ignores)):
        check.add("campaign.trim_ignores", "expected an array of targets ('pilot.reaction_delay') or "
                  "components ('pilot') whose values do not change the trim")
        trim_ignores = []
    scenario_raw = head.get("scenario")
    scenario = None
    if not isinstance(scenario_raw, str):
        check.add("campaign.scenario", "missing the base scenario file (a path relative to this file)")
    else:
        scenario_path = (path.parent / scenario_raw).resolve()
        if not scenario_path.exists():
            check.add("campaign.scenario", f"scenario file '{scenario_raw}' not found ({scenario_path})")
        else:
            try:
                scenario = load_scenario(scenario_path)
            except ScenarioError as exc:
                check.add("campaign.scenario", "the base scenario is invalid:\n    "
                          + "\n    ".join(str(i) for i in exc.issues))
    if scenario is None:
        raise CampaignError(check.issues)
    targets = _Targets(scenario)
    check.targets = targets
    grid = _grid(check, data, targets)
    random = _random(check, data, targets, grid)
    if check.issues:
        raise CampaignError(check.issues)
    return Campaign(name=name, description=description, source_path=path.resolve(),
                    scenario_path=scenario.source_path, samples=samples, master_seed=seed, seeds=seeds,
                    grid=grid, random=random, duration=duration, trim=trim,
                    trim_ignores=tuple(trim_ignores), field_lines=lines)

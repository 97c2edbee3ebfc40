"""TOML scenario files: load, convert quantities to SI, validate the structure.

The format is documented with a full example in ``docs/scenario_format.md``. ``load_scenario``
returns a :class:`Scenario` or raises one :class:`ScenarioError` listing every problem found, each
with the file, line, dotted field path and, for a misspelt name, the nearest valid one.

Component and variable names are not known here: the master checks them against the FMUs and can
report a bad one at its line with :meth:`Scenario.error`.
"""

from __future__ import annotations

import difflib
import json
import math
import os
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

# -- units -------------------------------------------------------------------------------------
FT = 0.3048  # m, exact (international foot)
NMI = 1852.0  # m, exact (international nautical mile)
LB = 0.45359237  # kg, exact (avoirdupois pound)
G0 = 9.80665  # m/s2, standard gravity (exact, CGPM 1901)
LBF = LB * G0  # N
SLUG = LBF / FT  # kg: 1 lbf s2/ft
DEG = math.pi / 180.0  # rad

ANGLE, LENGTH, SPEED, TIME, MASS, FORCE, RATE = "angle", "length", "speed", "time", "mass", "force", \
    "angular rate"
FRACTION, LOAD_FACTOR = "fraction", "load factor"

#: unit symbol -> (dimension, factor to SI). "g" is a load factor (2.5 g -> 2.5, as the ICD's nz [1]).
UNITS: dict[str, tuple[str, float]] = {
    "deg": (ANGLE, DEG), "rad": (ANGLE, 1.0),
    "ft": (LENGTH, FT), "m": (LENGTH, 1.0),
    "kt": (SPEED, NMI / 3600.0), "m/s": (SPEED, 1.0), "ft/min": (SPEED, FT / 60.0),
    "s": (TIME, 1.0), "min": (TIME, 60.0),
    "lb": (MASS, LB), "kg": (MASS, 1.0), "slug": (MASS, SLUG),
    "%": (FRACTION, 0.01), "g": (LOAD_FACTOR, 1.0),
    "N": (FORCE, 1.0), "lbf": (FORCE, LBF),
    "deg/s": (RATE, DEG), "rad/s": (RATE, 1.0),
}
SI_UNIT = {ANGLE: "rad", LENGTH: "m", SPEED: "m/s", TIME: "s", MASS: "kg", FORCE: "N", RATE: "rad/s",
           FRACTION: "1", LOAD_FACTOR: "1"}

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_QUANTITY = re.compile(rf"^\s*({_NUMBER})\s*(\S.*?)?\s*$")
INTERPOLATIONS = ("linear", "step")
_NAME = re.compile(r"[A-Za-z0-9_.-]+")
#: seeds are FMI Integers (int32) and the campaign derives them with 31 bits: 0 .. 2**31 - 1
SEED_MAX = 2**31 - 1
#: the longest run and the smallest step a scenario may ask for [s]
DURATION_MAX = 86_400.0
STEP_MIN = 1e-6


class Quantity(float):
    """A value converted to SI from a 'value unit' string, remembering the string and its dimension
    (so that it can be checked against the unit an FMU declares for the parameter it sets)."""

    text: str
    dimension: str

    def __new__(cls, value: float, text: str, dimension: str) -> Quantity:
        quantity = super().__new__(cls, value)
        quantity.text, quantity.dimension = text, dimension
        return quantity

    def __reduce__(self) -> tuple:
        return (Quantity, (float(self), self.text, self.dimension))


def file_name_problem(name: str) -> str | None:
    """Why ``name`` cannot name files and folders (None: it can): empty, '.', '..', or a character
    other than letters, digits, '_', '-', '.'."""
    if not name or name.strip(".") == "":
        return f"{name!r} cannot name a file or folder"
    if not _NAME.fullmatch(name):
        return f"'{name}' must be letters, digits, '_', '-' or '.'"
    return None


def run_time_problem(duration: float, step: float) -> str | None:
    """Why a run of ``duration`` at ``step`` [s] cannot be flown (None: it can)."""
    if not 0 < duration <= DURATION_MAX:
        return f"duration {duration:g} s is outside (0, {DURATION_MAX:g}] s"
    if step > duration:
        return f"step {step:g} s is longer than the duration {duration:g} s"
    if not step >= STEP_MIN:
        return f"step {step:g} s is below the smallest step {STEP_MIN:g} s"
    steps = round(duration / step)
    if abs(steps * step - duration) > 1e-9 * max(duration, 1.0):
        return (f"step {step:g} s does not divide the duration {duration:g} s "
                f"({duration / step:.6g} steps; e.g. duration {steps * step:g} s)")
    return None


def seed_problem(seed: object) -> str | None:
    """Why ``seed`` is not a seed (None: it is one): an integer in [0, SEED_MAX]."""
    if isinstance(seed, bool) or not isinstance(seed, int):
        return f"seed {seed!r} is not an integer"
    if not 0 <= seed <= SEED_MAX:
        return f"seed {seed} is outside [0, {SEED_MAX}] (2**31 - 1)"
    return None


# -- errors ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ScenarioIssue:
    """One problem in a scenario file."""

    file: str
    line: int | None
    field: str
    message: str
    suggestion: str | None = None

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        hint = f" (did you mean '{self.suggestion}'?)" if self.suggestion else ""
        subject = f"{self.field}: " if self.field else ""
        return f"{where}: {subject}{self.message}{hint}"


class ScenarioError(ValueError):
    """Every problem found in a scenario file, one per line of the message."""

    def __init__(self, issues: list[ScenarioIssue]) -> None:
        self.issues = sorted(issues, key=lambda issue: issue.line or 0)  # stable: file order
        if len(self.issues) == 1:
            text = str(self.issues[0])
        else:
            text = f"{len(self.issues)} errors in scenario file:\n" + "\n".join(
                f"  {issue}" for issue in self.issues)
        super().__init__(text)


def nearest(name: str, candidates: list[str] | tuple[str, ...] | set[str]) -> str | None:
    """The closest valid name (difflib), or None when nothing is close."""
    matches = difflib.get_close_matches(name, sorted(candidates), n=1, cutoff=0.6)
    return matches[0] if matches else None


# -- data --------------------------------------------------------------------------------------
@dataclass
class TimeTable:
    """Scripted input: ``component.variable`` follows ``values`` [SI] at ``times`` [s]."""

    component: str
    variable: str
    times: list[float]
    values: list[float]
    interpolation: str  # 'linear' | 'step'
    field: str = field(default="", compare=False)  # e.g. "timetable[0]", for error messages


@dataclass
class Event:
    """At ``time`` [s] set ``component.variable`` to ``value`` (SI for numbers)."""

    time: float
    component: str
    variable: str
    value: float | int | str
    field: str = field(default="", compare=False)  # e.g. "event[2]"


@dataclass(frozen=True)
class Stop:
    """End the run when output ``component.variable`` is above ``above`` or below ``below`` (SI)."""

    component: str
    variable: str
    above: float | None
    below: float | None
    reason: str
    field: str = field(default="", compare=False)  # e.g. "stop[0]"


@dataclass
class Scenario:
    """A validated scenario, every quantity in SI."""

    name: str
    description: str
    source_path: Path
    system_path: Path
    duration: float
    step: float
    seed: int
    parameters: dict[str, dict[str, object]]
    timetables: list[TimeTable]
    events: list[Event]
    initial: dict[str, float]
    recovery: dict[str, float]
    log_inputs: list[str]
    field_lines: dict[str, int] = field(default_factory=dict, repr=False, compare=False)
    stops: list[Stop] = field(default_factory=list)

    def line_of(self, field_path: str) -> int | None:
        """Line of a dotted field in the source file (or of its closest enclosing table)."""
        return _lookup_line(self.field_lines, field_path)

    def error(self, field_path: str, message: str, candidates: list[str] | None = None,
              name: str | None = None) -> ScenarioError:
        """A ScenarioError at ``field_path`` (for checks the master makes against the FMUs).

        ``candidates`` are the valid names; the nearest to ``name`` (default: the last part of
        the field path) is suggested.
        """
        wrong = name if name is not None else re.split(r"[.\[]", field_path)[-1]
        suggestion = nearest(wrong, candidates) if candidates else None
        issue = ScenarioIssue(str(self.source_path), self.line_of(field_path), field_path, message,
                              suggestion)
        return ScenarioError([issue])


# -- key specifications ------------------------------------------------------------------------
@dataclass(frozen=True)
class _Key:
    """What one key accepts: a kind, a dimension for quantities, a range in SI, a default."""

    kind: str  # "quantity" | "str" | "int"
    dimension: str | None = None
    low: float | None = None
    high: float | None = None
    required: bool = False
    default: Any = None
    positive: bool = False


SCENARIO_KEYS = {
    "name": _Key("str", required=True),
    "description": _Key("str", default=""),
    "system": _Key("str", default="systems/default.ssd"),
    "duration": _Key("quantity", TIME, required=True, positive=True),
    "step": _Key("quantity", TIME, default=0.01, positive=True),
    "seed": _Key("int", default=0, low=0, high=SEED_MAX),
}
INITIAL_KEYS = {
    "altitude": _Key("quantity", LENGTH, low=0.0),
    "airspeed": _Key("quantity", SPEED, positive=True),
    "flight_path": _Key("quantity", ANGLE, low=-90 * DEG, high=90 * DEG),
    "flaps": _Key("quantity", ANGLE, low=0.0, high=50 * DEG),
    "gear": _Key("quantity", FRACTION, low=0.0, high=1.0),
    "mass": _Key("quantity", MASS, positive=True),
    "cg_frac_mac": _Key("quantity", FRACTION, low=-0.5, high=1.5),
    "heading": _Key("quantity", ANGLE, low=-360 * DEG, high=360 * DEG),
    "north": _Key("quantity", LENGTH),
    "east": _Key("quantity", LENGTH),
}
RECOVERY_KEYS = {
    "pitch_min": _Key("quantity", ANGLE, low=-90 * DEG, high=90 * DEG),
    "pitch_max": _Key("quantity", ANGLE, low=-90 * DEG, high=90 * DEG),
    "bank_max": _Key("quantity", ANGLE, low=0.0, high=180 * DEG),
    "alpha_max": _Key("quantity", ANGLE, low=-90 * DEG, high=90 * DEG),
    "flight_path_min": _Key("quantity", ANGLE, low=-90 * DEG, high=90 * DEG),
    "airspeed_min": _Key("quantity", SPEED, low=0.0),
    "airspeed_max": _Key("quantity", SPEED, positive=True),
    "roll_rate_max": _Key("quantity", RATE, positive=True),
    "pitch_rate_max": _Key("quantity", RATE, positive=True),
    "nz_min": _Key("quantity", LOAD_FACTOR),
    "nz_max": _Key("quantity", LOAD_FACTOR),
    "altitude_min": _Key("quantity", LENGTH),
    "hold_time": _Key("quantity", TIME, positive=True),
    "after_time": _Key("quantity", TIME, low=0.0),
}
TIMETABLE_KEYS = ("target", "points", "interpolation", "unit")
EVENT_KEYS = ("time", "target", "value")
STOP_KEYS = ("target", "above", "below", "reason")
LOG_KEYS = ("inputs",)
SECTIONS = ("scenario", "initial", "parameters", "timetable", "event", "stop", "recovery", "log", "notes")


# -- line numbers ------------------------------------------------------------------------------
def _split_key(text: str) -> list[str]:
    """Dotted TOML key -> parts, honouring quoted parts ("a.b" stays one part)."""
    parts, current, quote = [], "", None
    for char in text.strip():
        if quote:
            if char == quote:
                quote = None
            else:
                current += char
        elif char in "\"'":
            quote = char
        elif char == ".":
            parts.append(current.strip())
            current = ""
        else:
            current += char
    parts.append(current.strip())
    return parts


def _scan_value(text: str, depth: int, string: str | None) -> tuple[int, str | None]:
    """Track bracket depth and open multi-line strings over one line of a TOML value."""
    i = 0
    while i < len(text):
        if string:
            end = text.find(string, i)
            if end < 0:
                return depth, string
            i, string = end + 3, None
            continue
        char = text[i]
        if char == "#":
            break
        if text.startswith('"""', i) or text.startswith("'''", i):
            string = text[i:i + 3]
            i += 3
            continue
        if char in "\"'":
            j = i + 1
            while j < len(text) and text[j] != char:
                j += 2 if (char == '"' and text[j] == "\\") else 1
            i = j + 1
            continue
        if char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
        i += 1
    return depth, string


def _key_end(line: str) -> int:
    """Index of the '=' that ends the key of a key/value line (outside quotes), or -1."""
    quote = None
    for i, char in enumerate(line):
        if quote:
            if char == quote:
                quote = None
        elif char in "\"'":
            quote = char
        elif char == "=":
            return i
    return -1


def field_lines(text: str) -> dict[str, int]:
    """Dotted field path ('timetable[1].points', 'parameters.aero.variant') -> 1-based line."""
    lines: dict[str, int] = {}
    table: list[str] = []
    array_counts: dict[str, int] = {}
    depth, string = 0, None
    for number, raw in enumerate(text.splitlines(), start=1):
        if depth > 0 or string:
            depth, string = _scan_value(raw, depth, string)
            continue
        stripped = raw.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if stripped.startswith("["):
            is_array = stripped.startswith("[[")
            inner = stripped[2:stripped.find("]]")] if is_array else stripped[1:stripped.find("]")]
            table = _header_path(_split_key(inner), is_array, array_counts)
            for k in range(1, len(table) + 1):
                lines.setdefault(".".join(table[:k]), number)
            lines[".".join(table)] = number
            continue
        split = _key_end(stripped)
        if split < 0:
            continue
        path = table + _split_key(stripped[:split])
        for k in range(1, len(path) + 1):
            lines.setdefault(".".join(path[:k]), number)
        depth, string = _scan_value(stripped[split + 1:], 0, None)
    return lines


def _header_path(parts: list[str], is_array: bool, array_counts: dict[str, int]) -> list[str]:
    """Table header parts -> path with the current index of every array of tables in it."""
    path: list[str] = []
    for k, part in enumerate(parts):
        plain = ".".join(parts[:k + 1])
        if is_array and k == len(parts) - 1:
            array_counts[plain] = array_counts.get(plain, -1) + 1
        if plain in array_counts:
            path.append(f"{part}[{array_counts[plain]}]")
        else:
            path.append(part)
    return path


def _lookup_line(lines: dict[str, int], field_path: str) -> int | None:
    """Line of a field, falling back to its enclosing key or table."""
    path = field_path
    while path:
        if path in lines:
            return lines[path]
        cut = max(path.rfind("."), path.rfind("["))
        if cut <= 0:
            break
        path = path[:cut]
    return lines.get(path)


# -- quantities --------------------------------------------------------------------------------
#: frequent spellings that difflib cannot map onto the unit table
_UNIT_ALIASES = {"sec": "s", "secs": "s", "second": "s", "seconds": "s", "mins": "min", "minute": "min",
                 "minutes": "min", "degree": "deg", "degrees": "deg", "radian": "rad", "radians": "rad",
                 "kts": "kt", "knot": "kt", "knots": "kt", "kn": "kt", "feet": "ft", "foot": "ft",
                 "meter": "m", "meters": "m", "metre": "m", "metres": "m", "fpm": "ft/min",
                 "lbs": "lb", "pound": "lb", "pounds": "lb", "kgs": "kg", "percent": "%", "pct": "%",
                 "deg/sec": "deg/s", "rad/sec": "rad/s", "mps": "m/s"}


class UnitError(ValueError):
    """An unknown unit symbol, with the nearest known one when there is one."""

    def __init__(self, message: str, suggestion: str | None) -> None:
        super().__init__(message)
        self.suggestion = suggestion


def suggest_unit(unit: str, dimension: str | None = None) -> str | None:
    """The known unit closest to a misspelt one ('sec' -> 's', 'knots' -> 'kt'), preferring units
    of the expected dimension when it is known."""
    if unit.lower() in _UNIT_ALIASES:
        return _UNIT_ALIASES[unit.lower()]
    exact_case = {u.lower(): u for u in UNITS}
    if unit.lower() in exact_case:
        return exact_case[unit.lower()]
    same_dimension = [u for u, (dim, _) in UNITS.items() if dim == dimension]
    return (nearest(unit, same_dimension) if same_dimension else None) or nearest(unit, list(UNITS))


def parse_quantity(text: str, dimension: str | None = None) -> tuple[float, str]:
    """'150 kt' -> (77.1666..., 'speed'). Raises ValueError for a malformed string or unit
    (a UnitError with the nearest unit, of ``dimension`` when given, for an unknown one)."""
    match = _QUANTITY.match(text)
    if not match:
        raise ValueError(f"'{text}' is not a quantity 'value unit'")
    number, unit = match.group(1), match.group(2)
    if not unit:
        raise ValueError(f"'{text}' has no unit (write a plain number for SI)")
    if unit not in UNITS:
        raise UnitError(f"unknown unit '{unit}' in '{text}' (known: {', '.join(UNITS)})",
                        suggest_unit(unit, dimension))
    dimension, factor = UNITS[unit]
    return float(number) * factor, dimension


def is_quantity_like(text: str) -> bool:
    """A string meant as a quantity: a number then one unit word ("12 s", "25 %", "3 sec")."""
    match = _QUANTITY.match(text)
    return bool(match and match.group(2) and " " not in match.group(2))


def _a(noun: str) -> str:
    """The noun with its indefinite article."""
    return ("an " if noun[0] in "aeiou" else "a ") + noun


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


class _Checker:
    """Collects issues while converting one parsed file."""

    def __init__(self, file: Path, lines: dict[str, int]) -> None:
        self.file = file
        self.lines = lines
        self.issues: list[ScenarioIssue] = []

    def add(self, field_path: str, message: str, suggestion: str | None = None) -> None:
        self.issues.append(ScenarioIssue(str(self.file), _lookup_line(self.lines, field_path),
                                         field_path, message, suggestion))

    def unknown_keys(self, table: dict, valid: list[str] | tuple[str, ...], prefix: str) -> None:
        for key in table:
            if key not in valid:
                self.add(f"{prefix}.{key}" if prefix else key, f"unknown key '{key}'"
                         f" (valid: {', '.join(valid)})", nearest(key, valid))

    def table(self, data: dict, key: str, prefix: str = "") -> dict:
        """The sub-table ``key`` of ``data`` ({} if absent or not a table, with an issue)."""
        value = data.get(key, {})
        if not isinstance(value, dict):
            self.add(f"{prefix}{key}", f"must be a table [{prefix}{key}], got {type(value).__name__}")
            return {}
        return value

    def quantity(self, value: object, dimension: str | None, field_path: str) -> float | None:
        """A number (SI) or a 'value unit' string of the given dimension, in SI."""
        if _is_number(value):
            result = float(value)
        elif isinstance(value, str):
            try:
                result, got = parse_quantity(value, dimension)
            except ValueError as exc:
                self.add(field_path, str(exc), getattr(exc, "suggestion", None))
                return None
            if dimension is not None and got != dimension:
                self.add(field_path, f"'{value}' is {_a(got)}, expected {_a(dimension)} "
                         f"(e.g. a number in {SI_UNIT[dimension]} or a string with a {dimension} unit)")
                return None
        else:
            self.add(field_path, f"expected a number or a 'value unit' string, got "
                     f"{type(value).__name__} {value!r}")
            return None
        if not math.isfinite(result):
            self.add(field_path, f"must be finite, got {value!r}")
            return None
        return result

    def keyed(self, table: dict, specs: dict[str, _Key], prefix: str) -> dict[str, Any]:
        """Convert every key of a section with fixed keys; missing optional keys are omitted."""
        self.unknown_keys(table, list(specs), prefix)
        result: dict[str, Any] = {}
        for key, spec in specs.items():
            path = f"{prefix}.{key}"
            if key not in table:
                if spec.required:
                    self.add(path, f"missing required key '{key}'")
                elif spec.default is not None:
                    result[key] = spec.default
                continue
            value = self._convert(table[key], spec, path)
            if value is not None:
                result[key] = value
        return result

    def _convert(self, raw: object, spec: _Key, path: str) -> Any:
        if spec.kind == "str":
            if not isinstance(raw, str):
                self.add(path, f"expected a string, got {type(raw).__name__} {raw!r}")
                return None
            return raw
        if spec.kind == "int":
            if not isinstance(raw, int) or isinstance(raw, bool):
                self.add(path, f"expected an integer, got {type(raw).__name__} {raw!r}")
                return None
            value: float = raw
        else:
            if isinstance(raw, bool) and spec.dimension == FRACTION:
                raw = int(raw)
            value = self.quantity(raw, spec.dimension, path)
            if value is None:
                return None
        if spec.positive and not value > 0:
            self.add(path, f"must be positive, got {raw!r}")
            return None
        if (spec.low is not None and value < spec.low) or (spec.high is not None and value > spec.high):
            self.add(path, f"{raw!r} is outside [{_show(spec.low, spec, '-inf')}, "
                     f"{_show(spec.high, spec, 'inf')}]")
            return None
        return value


def _show(limit: float | None, spec: _Key, unbounded: str) -> str:
    """A range limit for a message, in deg for angles."""
    if limit is None:
        return unbounded
    if spec.kind == "int":
        return str(int(limit))
    if spec.dimension == ANGLE:
        return f"{limit / DEG:g} deg"
    unit = SI_UNIT.get(spec.dimension or "", "")
    return f"{limit:g} {unit}".strip()


# -- sections ----------------------------------------------------------------------------------
def _target(check: _Checker, raw: object, path: str) -> tuple[str, str] | None:
    """'component.variable' -> (component, variable)."""
    if not isinstance(raw, str):
        check.add(path, f"expected a string 'component.variable', got {type(raw).__name__} {raw!r}")
        return None
    component, dot, variable = raw.partition(".")
    if not dot or not component.strip() or not variable.strip():
        check.add(path, f"'{raw}' is not 'component.variable'")
        return None
    return component.strip(), variable.strip()


def _parameter_value(check: _Checker, raw: object, path: str) -> object:
    """A unit parameter: number (SI), quantity string (to SI), plain string, bool, or JSON text."""
    if isinstance(raw, bool) or _is_number(raw):
        if isinstance(raw, float) and not math.isfinite(raw):
            check.add(path, f"must be finite, got {raw!r}")
        return raw
    if isinstance(raw, str):
        if is_quantity_like(raw):
            value = check.quantity(raw, None, path)
            return None if value is None else Quantity(value, raw, parse_quantity(raw)[1])
        return raw
    if isinstance(raw, list | dict):
        try:
            return json.dumps(raw, allow_nan=False)
        except (TypeError, ValueError) as exc:
            check.add(path, f"cannot be JSON-encoded: {exc}")
            return None
    check.add(path, f"unsupported value type {type(raw).__name__} {raw!r}")
    return None


def _parameters(check: _Checker, data: dict) -> dict[str, dict[str, object]]:
    section = check.table(data, "parameters")
    result: dict[str, dict[str, object]] = {}
    for component, variables in section.items():
        path = f"parameters.{component}"
        if not isinstance(variables, dict):
            check.add(path, f"must be a table [parameters.{component}] of variable = value, "
                      f"got {type(variables).__name__}")
            continue
        values = {}
        for variable, raw in variables.items():
            value = _parameter_value(check, raw, f"{path}.{variable}")
            if value is not None:
                values[variable] = value
        result[component] = values
    return result


def _array_of_tables(check: _Checker, data: dict, key: str) -> list[dict]:
    items = data.get(key, [])
    if isinstance(items, dict):
        check.add(key, f"write [[{key}]] (an array of tables), not [{key}]")
        return []
    if not isinstance(items, list) or not all(isinstance(item, dict) for item in items):
        check.add(key, f"must be an array of tables [[{key}]]")
        return []
    return items


def _timetables(check: _Checker, data: dict) -> list[TimeTable]:
    tables = []
    seen: dict[tuple[str, str], str] = {}
    for index, item in enumerate(_array_of_tables(check, data, "timetable")):
        prefix = f"timetable[{index}]"
        check.unknown_keys(item, TIMETABLE_KEYS, prefix)
        for key in ("target", "points"):
            if key not in item:
                check.add(f"{prefix}.{key}", f"missing required key '{key}'")
        target = _target(check, item["target"], f"{prefix}.target") if "target" in item else None
        interpolation = item.get("interpolation", "linear")
        if interpolation not in INTERPOLATIONS:
            check.add(f"{prefix}.interpolation", f"'{interpolation}' is not one of "
                      f"{', '.join(INTERPOLATIONS)}", nearest(str(interpolation), INTERPOLATIONS))
        scale = _table_unit(check, item.get("unit"), f"{prefix}.unit")
        points = _points(check, item.get("points"), f"{prefix}.points") if "points" in item else None
        if target and target in seen:
            check.add(f"{prefix}.target", f"'{'.'.join(target)}' is already driven by {seen[target]}")
        if target:
            seen.setdefault(target, prefix)
        if target and points is not None and scale is not None and interpolation in INTERPOLATIONS:
            times = [t for t, _ in points]
            values = [v * scale for _, v in points]
            tables.append(TimeTable(target[0], target[1], times, values, interpolation, prefix))
    return tables


def _table_unit(check: _Checker, unit: object, path: str) -> float | None:
    """The factor to SI of a time table's optional 'unit' key (1 when absent)."""
    if unit is None:
        return 1.0
    if not isinstance(unit, str) or unit not in UNITS:
        check.add(path, f"unknown unit {unit!r} (known: {', '.join(UNITS)})", suggest_unit(str(unit)))
        return None
    return UNITS[unit][1]


def _points(check: _Checker, raw: object, path: str) -> list[tuple[float, float]] | None:
    """[[t, v], ...] with t >= 0 [s] strictly increasing and finite numbers."""
    if not isinstance(raw, list) or not raw:
        check.add(path, "must be a non-empty array of [time, value] pairs")
        return None
    points = []
    ok = True
    for k, point in enumerate(raw):
        if not (isinstance(point, list) and len(point) == 2 and all(map(_is_number, point))):
            check.add(f"{path}[{k}]", f"point {point!r} is not a pair [time, value] of numbers")
            ok = False
            continue
        t, v = float(point[0]), float(point[1])
        if not (math.isfinite(t) and math.isfinite(v)):
            check.add(f"{path}[{k}]", f"point {point!r} is not finite")
            ok = False
            continue
        if t < 0:
            check.add(f"{path}[{k}]", f"time {point[0]!r} s is negative")
            ok = False
        if points and t <= points[-1][0]:
            check.add(f"{path}[{k}]", f"times must increase strictly: {point[0]!r} s after "
                      f"{points[-1][0]!r} s")
            ok = False
        points.append((t, v))
    return points if ok else None


def _events(check: _Checker, data: dict, duration: float | None) -> list[Event]:
    events = []
    for index, item in enumerate(_array_of_tables(check, data, "event")):
        prefix = f"event[{index}]"
        check.unknown_keys(item, EVENT_KEYS, prefix)
        for key in EVENT_KEYS:
            if key not in item:
                check.add(f"{prefix}.{key}", f"missing required key '{key}'")
        time = check.quantity(item["time"], TIME, f"{prefix}.time") if "time" in item else None
        if time is not None and time < 0:
            check.add(f"{prefix}.time", f"time {item['time']!r} is negative")
            time = None
        if time is not None and duration is not None and time > duration:
            check.add(f"{prefix}.time", f"time {item['time']!r} is after the end of the run "
                      f"({duration:g} s)")
            time = None
        target = _target(check, item["target"], f"{prefix}.target") if "target" in item else None
        value = None
        if "value" in item:
            raw = item["value"]
            if isinstance(raw, list | dict):
                check.add(f"{prefix}.value", "must be a number, a quantity string or a string")
            else:
                value = _parameter_value(check, int(raw) if isinstance(raw, bool) else raw,
                                         f"{prefix}.value")
        if time is not None and target and value is not None:
            events.append(Event(time, target[0], target[1], value, prefix))
    events.sort(key=lambda e: e.time)  # stable: same-time events keep file order
    return events


def _stops(check: _Checker, data: dict) -> list[Stop]:
    stops = []
    for index, item in enumerate(_array_of_tables(check, data, "stop")):
        prefix = f"stop[{index}]"
        check.unknown_keys(item, STOP_KEYS, prefix)
        if "target" not in item:
            check.add(f"{prefix}.target", "missing required key 'target' (an output 'component.variable')")
        if ("above" in item) == ("below" in item):
            check.add(prefix, "give exactly one of 'above' and 'below'")
        thresholds = {}
        for key in ("above", "below"):
            value = check.quantity(item[key], None, f"{prefix}.{key}") if key in item else None
            if value is not None:
                thresholds[key] = value
        target = _target(check, item["target"], f"{prefix}.target") if "target" in item else None
        reason = item.get("reason", "stop condition")
        if not isinstance(reason, str) or not reason.strip():
            check.add(f"{prefix}.reason", f"must be a non-empty string, got {reason!r}")
            continue
        if target and len(thresholds) == 1:
            stops.append(Stop(target[0], target[1], thresholds.get("above"), thresholds.get("below"),
                              reason.strip(), prefix))
    return stops


def _log_inputs(check: _Checker, data: dict) -> list[str]:
    section = check.table(data, "log")
    check.unknown_keys(section, LOG_KEYS, "log")
    inputs = section.get("inputs", [])
    if not isinstance(inputs, list):
        check.add("log.inputs", "must be an array of 'component.variable' strings")
        return []
    result = []
    for k, item in enumerate(inputs):
        target = _target(check, item, f"log.inputs[{k}]")
        if target:
            result.append(".".join(target))
    return result


def _check_run_times(check: _Checker, run: dict[str, Any]) -> None:
    duration, step = run.get("duration"), run.get("step")
    if duration is not None and step is not None:
        problem = run_time_problem(duration, step)
        if problem:
            check.add("scenario.step" if problem.startswith("step") else "scenario.duration", problem)


# -- entry point -------------------------------------------------------------------------------
def _syntax_error(path: Path, exc: tomllib.TOMLDecodeError, text: str) -> ScenarioError:
    """tomllib's message '... (at line L, column C)' as an issue at line L."""
    match = re.search(r"\(at line (\d+), column (\d+)\)", str(exc))
    line = int(match.group(1)) if match else None
    if line is None and "end of document" in str(exc):
        line = max(1, len(text.splitlines()))
    message = re.sub(r"\s*\(at line \d+, column \d+\)", "", str(exc))
    if match:
        message += f" (column {match.group(2)})"
    return ScenarioError([ScenarioIssue(str(path), line, "", f"TOML syntax error: {message}")])


def load_scenario(path: Path | str, *, check_files: bool = True) -> Scenario:
    """Read, convert to SI and validate a scenario file; raises ScenarioError listing all problems.

    ``check_files=False`` skips the check that the system file exists (e.g. before it is built).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError([ScenarioIssue(str(path), None, "", "scenario file not found")]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError([ScenarioIssue(str(path), None, "", f"cannot read: {exc}")]) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _syntax_error(path, exc, text) from None
    lines = field_lines(text)
    check = _Checker(path, lines)
    check.unknown_keys(data, SECTIONS, "")
    if "scenario" not in data:
        check.add("scenario", "missing section [scenario]")
    run = check.keyed(check.table(data, "scenario"), SCENARIO_KEYS, "scenario")
    if "name" in run and file_name_problem(run["name"]):
        check.add("scenario.name", f"{file_name_problem(run['name'])} (it names the log and figure files)")
    _check_run_times(check, run)
    initial = check.keyed(check.table(data, "initial"), INITIAL_KEYS, "initial")
    recovery = check.keyed(check.table(data, "recovery"), RECOVERY_KEYS, "recovery")
    parameters = _parameters(check, data)
    timetables = _timetables(check, data)
    events = _events(check, data, run.get("duration"))
    stops = _stops(check, data)
    log_inputs = _log_inputs(check, data)
    system_path = (path.parent / run["system"]).resolve() if "system" in run else None
    if check_files and system_path is not None and not system_path.exists():
        check.add("scenario.system", f"system file '{run['system']}' not found ({system_path})")
    if check.issues:
        raise ScenarioError(check.issues)
    return Scenario(
        name=run["name"], description=run["description"], source_path=path.resolve(),
        system_path=system_path, duration=run["duration"], step=run["step"], seed=run["seed"],
        parameters=parameters, timetables=timetables, events=events, initial=initial,
        recovery=recovery, log_inputs=log_inputs, field_lines=lines, stops=stops,
    )


# -- writing -----------------------------------------------------------------------------------
def _toml_value(value: object) -> str:
    """A TOML literal for a bool, int, float, string or list of them (strings JSON-quoted)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(item) for item in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def _toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


def dump_scenario(scenario: Scenario, directory: Path | str) -> str:
    """The scenario as TOML text in SI, for a file in ``directory`` (system path made relative)."""
    system = Path(os.path.relpath(scenario.system_path, Path(directory).resolve())).as_posix()
    out = ["[scenario]"]
    head = {"name": scenario.name, "description": scenario.description, "system": system,
            "duration": scenario.duration, "step": scenario.step, "seed": scenario.seed}
    out += [f"{key} = {_toml_value(value)}" for key, value in head.items()]
    for section, values in (("initial", scenario.initial), ("recovery", scenario.recovery)):
        if values:
            out += ["", f"[{section}]"] + [f"{k} = {_toml_value(v)}" for k, v in values.items()]
    for component, variables in scenario.parameters.items():
        out += ["", f"[parameters.{_toml_key(component)}]"]
        out += [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in variables.items()]
    for table in scenario.timetables:
        points = [[t, v] for t, v in zip(table.times, table.values, strict=True)]
        out += ["", "[[timetable]]", f"target = {_toml_value(table.component + '.' + table.variable)}",
                f"interpolation = {_toml_value(table.interpolation)}", f"points = {_toml_value(points)}"]
    for event in scenario.events:
        out += ["", "[[event]]", f"time = {_toml_value(event.time)}",
                f"target = {_toml_value(event.component + '.' + event.variable)}",
                f"value = {_toml_value(event.value)}"]
    for stop in scenario.stops:
        out += ["", "[[stop]]", f"target = {_toml_value(stop.component + '.' + stop.variable)}"]
        limits = (("above", stop.above), ("below", stop.below))
        out += [f"{key} = {_toml_value(value)}" for key, value in limits if value is not None]
        out += [f"reason = {_toml_value(stop.reason)}"]
    if scenario.log_inputs:
        out += ["", "[log]", f"inputs = {_toml_value(scenario.log_inputs)}"]
    return "\n".join(out) + "\n"

# cython: annotation_typing=False
"""Scripted control inputs: time tables of the pilot's controls.

A script is a JSON object whose keys are control names (``column``, ``wheel``,
``pedal``, ``stab_trim_cmd``, ``speedbrake_handle``, ``flap_lever``,
``gear_lever``, ``throttle`` for all four engines or ``throttle_1`` ..
``throttle_4``), ``pitch_target`` (a flight-director pitch profile [rad] that
the pilot tracks with the column) or ``bank_target`` (the flight director's roll
bar [rad], tracked with the wheel; 0 holds the wings level). Each value is a list of ``[time_s, value]``
pairs, strictly increasing in time; values are linearly interpolated and held
after the last point. A value may be the string ``"trim"``: the control's value in
the trimmed start (so a script can leave the trim and come back to it without
knowing the trim solution). Controls absent from the script hold their trim value.
"""

from __future__ import annotations

import json

CONTROL_NAMES: tuple[str, ...] = (
    "column", "wheel", "pedal", "stab_trim_cmd", "speedbrake_handle", "flap_lever", "gear_lever",
    "throttle_1", "throttle_2", "throttle_3", "throttle_4",
)
SCRIPT_KEYS: tuple[str, ...] = (*CONTROL_NAMES, "throttle", "pitch_target", "bank_target")


class ScriptError(ValueError):
    """The script text is not a valid control script; the message names the key."""


class TimeTable:
    """Piecewise-linear time table, held constant outside its first and last point (times [s]
    strictly increasing, values in the control's unit)."""

    def __init__(self, times: tuple[float, ...], values: tuple[float, ...]) -> None:
        self.times = tuple(times)
        self.values = tuple(values)
        self.first_time, self.last_time = self.times[0], self.times[-1]
        self.first_value, self.last_value = self.values[0], self.values[-1]

    def __call__(self, t: float) -> float:
        return self.at(t)

    def __repr__(self) -> str:
        return f"TimeTable(times={self.times!r}, values={self.values!r})"

    def at(self, t: float) -> float:
        """The value at time ``t`` [s]: linear between the points around ``t``, held outside."""
        if t <= self.first_time:
            return self.first_value
        if t >= self.last_time:
            return self.last_value
        times = self.times
        i = 0
        later = times[1]
        while later <= t:                        # i: the last point at or before t
            i += 1
            later = times[i + 1]
        earlier = times[i]
        low, high = self.values[i], self.values[i + 1]
        f = (t - earlier) / (later - earlier)
        return low + f * (high - low)


class ControlScript:
    """The scripted part of a run: a time table per control."""

    def __init__(self, tables: dict[str, TimeTable]) -> None:
        self.tables = tables

    @classmethod
    def from_json(cls, text: str, trim: dict[str, float] | None = None) -> ControlScript:
        """Parse the JSON script text (empty text means no script); ``trim`` gives the values of
        ``"trim"`` entries per control name (``throttle`` for the four throttles)."""
        trim = trim or {}
        if not text.strip():
            return cls({})
        try:
            raw = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ScriptError(f"pilot script is not valid JSON: {exc}") from exc
        if not isinstance(raw, dict):
            raise ScriptError("pilot script must be a JSON object of time tables")
        tables: dict[str, TimeTable] = {}
        for key, points in raw.items():
            if key not in SCRIPT_KEYS:
                raise ScriptError(f"pilot script: unknown control '{key}' (known: {', '.join(SCRIPT_KEYS)})")
            table = _table_from_points(key, points, trim.get(key, trim.get(key.rstrip("_1234"))))
            if key == "throttle":
                for n in range(1, 5):
                    tables.setdefault(f"throttle_{n}", table)
            else:
                tables[key] = table
        return cls(tables)

    def table(self, name: str) -> TimeTable | None:
        """The time table of control ``name``, None if it is not scripted."""
        return self.tables.get(name)

    def value(self, name: str, t: float, default: float) -> float:
        """Scripted value of control ``name`` at time ``t``, or ``default`` if not scripted."""
        table = self.tables.get(name)
        return default if table is None else table(t)

    def has(self, name: str) -> bool:
        return name in self.tables


def _table_from_points(key: str, points: object, trim_value: float | None = None) -> TimeTable:
    if not isinstance(points, list) or not points:
        raise ScriptError(f"pilot script: '{key}' must be a non-empty list of [time, value] pairs")
    times, values = [], []
    for i, pair in enumerate(points):
        if isinstance(pair, list) and len(pair) == 2 and pair[1] == "trim":
            if trim_value is None:
                raise ScriptError(f"pilot script: '{key}' point {i}: no trim value known for '{key}'")
            pair = [pair[0], trim_value]
        if not (isinstance(pair, list) and len(pair) == 2
                and all(isinstance(x, (int, float)) for x in pair)):
            raise ScriptError(f"pilot script: '{key}' point {i} must be [time, value], got {pair!r}")
        if times and pair[0] <= times[-1]:
            raise ScriptError(f"pilot script: '{key}' times must increase strictly (point {i}: {pair[0]})")
        times.append(float(pair[0]))
        values.append(float(pair[1]))
    return TimeTable(tuple(times), tuple(values))

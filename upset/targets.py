"""Dotted targets of scenario values (``pilot.reaction_delay``, ``initial.altitude``, ``scenario.seed``).

A target names where a value goes: a component's parameter, a key of the scenario's ``[initial]``
or ``[recovery]`` table, or a scenario field. Campaign files, ``upset run --set`` and the Python API
use the same targets and the same quantity strings (``"2 s"``, ``"45 deg"``), converted to SI.
"""

from __future__ import annotations

from dataclasses import dataclass

from upset.scenario import (
    INITIAL_KEYS,
    RECOVERY_KEYS,
    SCENARIO_KEYS,
    UNITS,
    Quantity,
    is_quantity_like,
    parse_quantity,
)

SECTIONS = ("scenario", "initial", "recovery")


@dataclass(frozen=True)
class Target:
    """Where a value goes: ``section`` is scenario | initial | recovery | parameter."""

    name: str  # as written: "pilot.reaction_delay", "initial.altitude", "scenario.seed"
    section: str
    component: str
    variable: str

    @classmethod
    def parse(cls, name: str) -> Target:
        head, _, tail = name.partition(".")
        if head in SECTIONS:
            return cls(name, head, "", tail)
        return cls(name, "parameter", head, tail)


def dimension_of(target: Target) -> str | None:
    """The dimension a quantity for this target must have (None: any, converted to SI)."""
    keys = {"initial": INITIAL_KEYS, "recovery": RECOVERY_KEYS, "scenario": SCENARIO_KEYS}.get(target.section)
    return None if keys is None else keys[target.variable].dimension


def unit_dimension(unit: str | None) -> str | None:
    """The dimension of a unit an FMU declares ('s' -> time); None for no unit or one not known here."""
    return UNITS[unit][0] if unit in UNITS else None


def value_in_si(value: object, target: str) -> object:
    """A value for a target: numbers and plain strings as they are, quantity strings in SI (for a
    unit parameter a :class:`~upset.scenario.Quantity`, checked against the FMU's unit at run time)."""
    if isinstance(value, str) and is_quantity_like(value):
        parsed = Target.parse(target)
        dimension = dimension_of(parsed)
        number, got = parse_quantity(value, dimension)
        if dimension is not None and got != dimension:
            raise ValueError(f"{target}: '{value}' is a {got}, expected a {dimension}")
        return Quantity(number, value, got) if parsed.section == "parameter" else number
    return value

"""The one set of display units of the figures, the summary and the reports.

The data stay SI everywhere (logs, tables, metrics); what a person reads is converted here:
angles in deg (rates deg/s, deg/s2), speeds in kt, lengths and altitudes in m, load factors in g,
every other unit as it is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

RAD_TO_DEG = 180.0 / math.pi
MS_TO_KT = 1.0 / 0.514444


@dataclass(frozen=True)
class DisplayUnit:
    """A display unit: its name and the factor that turns a value in the SI unit into it."""

    name: str
    factor: float = 1.0


#: SI unit (as the modelDescriptions and logs write it) -> display unit.
DISPLAY_UNITS: dict[str, DisplayUnit] = {
    "rad": DisplayUnit("deg", RAD_TO_DEG),
    "rad/s": DisplayUnit("deg/s", RAD_TO_DEG),
    "rad/s2": DisplayUnit("deg/s2", RAD_TO_DEG),
    "m/s": DisplayUnit("kt", MS_TO_KT),
    "m": DisplayUnit("m"),
    "g": DisplayUnit("g"),
}


def display_unit(si_unit: str) -> DisplayUnit:
    """The display unit of a value in ``si_unit`` (the unit itself, factor 1, when not converted)."""
    return DISPLAY_UNITS.get(si_unit, DisplayUnit(si_unit))


def to_display(value: float, si_unit: str) -> tuple[float, str]:
    """``value`` in ``si_unit`` as (number, unit name) in the display unit."""
    unit = display_unit(si_unit)
    return value * unit.factor, unit.name


def unit_label(name: str, si_unit: str) -> str:
    """An axis or column label ``name [display unit]`` (just ``name`` for a unitless value)."""
    unit = display_unit(si_unit).name
    return f"{name} [{unit}]" if unit and unit != "1" else name

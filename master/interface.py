"""What the master needs from an FMU's modelDescription: variables, units, direct feedthrough."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

#: SI base units in the order of FMI 2.0 ``BaseUnit`` attributes.
BASE_UNIT_NAMES = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


class InterfaceError(ValueError):
    """An FMU cannot be read or lacks what the master needs; the message names the FMU."""


@dataclass(frozen=True)
class UnitDef:
    """An FMI/SSP unit: SI value = factor * value + offset, dimension = base-unit exponents."""

    name: str
    exponents: tuple[int, ...]  # in BASE_UNIT_NAMES order
    factor: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class Variable:
    """One scalar variable of an FMU."""

    name: str
    value_reference: int
    type: str  # Real, Integer, Boolean, String, Enumeration
    causality: str
    variability: str
    unit: str | None = None
    start: str | None = None


@dataclass
class FmuInterface:
    """The interface of one FMU: variables by name, units, and each output's feedthrough inputs."""

    path: Path
    model_identifier: str
    guid: str
    variables: dict[str, Variable]
    units: dict[str, UnitDef]
    #: output name -> input names it depends on directly (all inputs when undeclared).
    feedthrough: dict[str, tuple[str, ...]] = field(default_factory=dict)
    generation_tool: str = ""

    def names(self, causality: str | None = None) -> list[str]:
        return [n for n, v in self.variables.items() if causality is None or v.causality == causality]

    def outputs(self, type_: str) -> list[Variable]:
        return [v for v in self.variables.values() if v.causality == "output" and v.type == type_]

    @property
    def has_feedthrough(self) -> bool:
        return any(self.feedthrough.values())

    def feedthrough_inputs(self) -> set[str]:
        """Inputs that reach at least one output within the same step."""
        return {name for deps in self.feedthrough.values() for name in deps}


def _unit_def(unit) -> UnitDef:
    base = unit.baseUnit
    return UnitDef(unit.name, tuple(int(getattr(base, n)) for n in BASE_UNIT_NAMES),
                   float(base.factor), float(base.offset))


def read_interface(path: Path | str) -> FmuInterface:
    """Read an FMU's modelDescription (cached per path and modification time)."""
    path = Path(path).resolve()
    if not path.exists():
        raise InterfaceError(f"FMU {path} does not exist (build it with 'upset build')")
    return _read_interface_cached(path, path.stat().st_mtime_ns)


@lru_cache(maxsize=64)
def _read_interface_cached(path: Path, _mtime: int) -> FmuInterface:
    from fmpy import read_model_description

    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:  # fmpy raises assorted exceptions on bad archives
        raise InterfaceError(f"FMU {path}: cannot read modelDescription.xml: {exc}") from exc
    if not str(md.fmiVersion).startswith("2."):
        raise InterfaceError(f"FMU {path} is an FMI {md.fmiVersion} FMU; this master runs FMI 2.0 "
                             "co-simulation FMUs only")
    if md.coSimulation is None:
        raise InterfaceError(f"FMU {path} does not support co-simulation")
    variables = {
        v.name: Variable(v.name, v.valueReference, v.type, v.causality, v.variability,
                         v.unit if v.type == "Real" else None, v.start)
        for v in md.modelVariables
    }
    inputs = tuple(n for n, v in variables.items() if v.causality == "input")
    feedthrough = {}
    for unknown in md.outputs:
        deps = unknown.dependencies
        feedthrough[unknown.variable.name] = inputs if deps is None else tuple(
            d.name for d in deps if d.causality == "input")
    for name, v in variables.items():  # outputs missing from ModelStructure: assume all inputs
        if v.causality == "output" and name not in feedthrough:
            feedthrough[name] = inputs
    # a Unit without BaseUnit says nothing about its dimension: leave it to the fallbacks
    units = {u.name: _unit_def(u) for u in md.unitDefinitions if u.baseUnit is not None}
    return FmuInterface(path, md.coSimulation.modelIdentifier, md.guid, variables, units,
                        feedthrough, md.generationTool or "")

"""What the master needs from an FMU's modelDescription: variables, units, direct feedthrough.

FMI 2.0 and FMI 3.0 co-simulation FMUs are read alike. An FMI 3.0 variable gets the master's type
name of its FMI 2.0 counterpart (``Float64`` -> ``Real``, ``Int32`` -> ``Integer``; ``Boolean`` and
``String`` keep theirs) and its own type name in :attr:`Variable.fmi_type`. A variable the master
cannot exchange (another FMI 3.0 type, an array, a clock or a clocked variable) keeps its FMI
type and says why in :attr:`Variable.unsupported`; the checks and the runner refuse to use it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from master.file_version import FileVersion, file_version

#: FMI 3.0 types the master exchanges, by the name of their FMI 2.0 counterpart.
FMI3_TYPES = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean", "String": "String"}
#: The types a connection, a start value or the log can carry (FMI 2.0 names).
EXCHANGED_TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")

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
    #: Enumeration items as (name, value) pairs, in declaration order (empty for other types)
    items: tuple[tuple[str, int], ...] = ()
    #: the type name in the modelDescription (``Float64`` for an FMI 3.0 ``Real``)
    fmi_type: str = ""
    #: why the master cannot exchange this variable (None: it can)
    unsupported: str | None = None
    #: the modelDescription's description of the variable ('' when it has none)
    description: str = ""

    def item_value(self, name: str) -> int | None:
        """The value of the Enumeration item ``name``, or None."""
        return next((value for item, value in self.items if item == name), None)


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
    #: "2.0" or "3.0"
    fmi_version: str = "2.0"

    def names(self, causality: str | None = None) -> list[str]:
        return [n for n, v in self.variables.items() if causality is None or v.causality == causality]

    def outputs(self, type_: str) -> list[Variable]:
        """The outputs of master type ``type_`` that the master can exchange."""
        return [v for v in self.variables.values()
                if v.causality == "output" and v.type == type_ and v.unsupported is None]

    def unsupported_outputs(self) -> list[Variable]:
        """Outputs the master can neither connect nor log."""
        return [v for v in self.variables.values() if v.causality == "output" and v.unsupported]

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
    """Read an FMU's modelDescription (cached per path and :func:`master.file_version.file_version`)."""
    path = Path(path).resolve()
    if not path.exists():
        raise InterfaceError(f"FMU {path} does not exist (is it built?)")
    return _read_interface_cached(path, file_version(path))


@lru_cache(maxsize=64)
def _read_interface_cached(path: Path, _version: FileVersion) -> FmuInterface:
    from fmpy import read_model_description

    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:  # fmpy raises assorted exceptions on bad archives
        raise InterfaceError(f"FMU {path}: cannot read modelDescription.xml: {exc}") from exc
    if md.coSimulation is None:
        raise InterfaceError(f"FMU {path} does not support co-simulation")
    version = "3.0" if str(md.fmiVersion).startswith("3") else "2.0"
    if version == "2.0" and not str(md.fmiVersion).startswith("2"):
        raise InterfaceError(f"FMU {path} is an FMI {md.fmiVersion} FMU; this master runs FMI 2.0 and "
                             "3.0 co-simulation FMUs")
    variables = {v.name: _variable(v, version) for v in md.modelVariables}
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
                        feedthrough, md.generationTool or "", version)


def _items(v) -> tuple[tuple[str, int], ...]:
    declared = getattr(v, "declaredType", None)
    return tuple((item.name, int(item.value)) for item in getattr(declared, "items", None) or ())


def _unsupported(v, version: str) -> str | None:
    """Why the master cannot exchange the modelDescription variable ``v`` (None: it can)."""
    if version == "2.0":
        return None
    if v.type == "Clock":
        return "FMI 3.0 clocks are not supported"
    if getattr(v, "clocks", None):
        return "FMI 3.0 clocked variables are not supported"
    if getattr(v, "dimensions", None):
        return "FMI 3.0 arrays are not supported (scalar variables only)"
    if v.type == "Enumeration":
        return "FMI 3.0 Enumeration (Int64) variables are not supported"
    if v.type not in FMI3_TYPES:
        return (f"FMI 3.0 type {v.type} is not supported "
                f"(supported: {', '.join(FMI3_TYPES)})")
    return None


def _variable(v, version: str) -> Variable:
    """The master's view of one modelDescription variable."""
    unsupported = _unsupported(v, version)
    type_ = v.type if version == "2.0" or unsupported else FMI3_TYPES[v.type]
    return Variable(v.name, v.valueReference, type_, v.causality, v.variability,
                    v.unit if type_ == "Real" else None,
                    None if v.start is None else str(v.start), _items(v), v.type, unsupported,
                    v.description or "")

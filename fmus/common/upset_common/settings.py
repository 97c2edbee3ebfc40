"""Settings fields that carry what an FMU parameter needs (unit, range, description).

A core declares its settings dataclass with :func:`setting` fields; the facade declares one
parameter per such field with ``UnitSlave.add_parameters_from``, so each name is written once.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any


def setting(default: Any, description: str, unit: str = "1", low: float = -math.inf,
            high: float = math.inf, tunable: bool = False) -> Any:
    """A dataclass field with a default and the parameter metadata of an FMU facade.

    ``unit`` is the SI unit of the value (``"1"`` dimensionless), ``low`` / ``high`` the
    accepted range (inclusive), ``tunable`` whether it may change during a run."""
    metadata = {"description": description, "unit": unit, "low": float(low), "high": float(high),
                "tunable": tunable}
    return dataclasses.field(default=default, metadata=metadata)

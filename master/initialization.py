"""Initialization mode: connection sweeps until the connected values settle, and what they reached.

Between ``fmi2EnterInitializationMode`` and ``fmi2ExitInitializationMode`` the master propagates
the start outputs along every connection (one Gauss-Seidel sweep, :meth:`Simulation._propagate`)
until no exchanged value changes by more than :data:`INITIALIZATION_TOLERANCE` (relative, and
absolute near zero) in a sweep. A loop through units that compute outputs from inputs in
initialization mode (a state unit's derivative output, fed back through a feedthrough unit)
settles geometrically; one that does not within :data:`INITIALIZATION_SWEEPS` is not an error -
the run starts from the last sweep - but the :class:`InitializationReport` says so and names the
value that moved most, and the run log keeps it (metadata record ``initialization``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: Connection sweeps in initialization mode: at least the first (a value passes a state unit's
#: output, a feedthrough unit and a state unit's input before it is seen again), at most the second.
INITIALIZATION_SWEEPS = (2, 32)
#: Largest change of an exchanged value in the last sweep for it to count as settled: relative to
#: the value, and absolute for values near zero.
INITIALIZATION_TOLERANCE = 1e-12


@dataclass(frozen=True)
class InitializationReport:
    """How initialization mode ended.

    ``sweeps`` made; ``settled`` when the last one changed no value by more than the tolerance;
    ``variable`` (``unit.variable``) is the value furthest from that in the last sweep, ``change``
    its change and ``value`` its value then, in the variable's unit ('' and 0.0 for a system
    without exchanged values)."""

    sweeps: int
    settled: bool
    variable: str
    change: float
    value: float

    def metadata(self) -> dict[str, str]:
        """The report as the run log's ``initialization`` metadata record (text values)."""
        return {"sweeps": str(self.sweeps), "settled": "true" if self.settled else "false",
                "variable": self.variable, "change": repr(self.change), "value": repr(self.value),
                "tolerance": repr(INITIALIZATION_TOLERANCE)}

    def warning(self) -> str | None:
        """A sentence for the user when the values did not settle, else None."""
        if self.settled:
            return None
        return (f"initialization did not settle in {self.sweeps} sweeps: '{self.variable}' still "
                f"changed by {self.change:.3g} (to {self.value:.6g}) in the last one; "
                f"the run starts from there")


def sweep_until_settled(values: np.ndarray, sweep: Callable[[], None],
                        name_of: Callable[[int], str]) -> InitializationReport:
    """Call ``sweep`` (which updates ``values`` in place) until no entry of ``values`` changes by
    more than the tolerance, between :data:`INITIALIZATION_SWEEPS` times; ``name_of(i)`` names
    entry ``i`` for the report."""
    least, most = INITIALIZATION_SWEEPS
    excess = np.zeros(0)
    before = values.copy()
    for count in range(1, most + 1):
        np.copyto(before, values)
        sweep()
        # how far each change is beyond the tolerance (numpy.allclose's test, written out);
        # NaN (a non-finite start value) counts as not settled
        excess = np.abs(values - before) - INITIALIZATION_TOLERANCE * (1.0 + np.abs(before))
        if count >= least and not np.any(np.isnan(excess) | (excess > 0.0)):
            break
    if values.size == 0:
        return InitializationReport(count, True, "", 0.0, 0.0)
    worst = int(np.argmax(np.where(np.isnan(excess), np.inf, excess)))
    settled = not (np.isnan(excess[worst]) or excess[worst] > 0.0)
    return InitializationReport(count, settled, name_of(worst), float(abs(values[worst] - before[worst])),
                                float(values[worst]))

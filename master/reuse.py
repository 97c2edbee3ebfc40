"""Keep a worker's instantiated FMUs between runs (``fmi2Reset`` instead of re-instantiating).

:class:`ReusingSimulation` is the runner's :class:`master.runner.Simulation` with the process's
:class:`master.instances.InstancePool`: each run parks its healthy instances there and the next run
of the same system takes them back (the campaign tests check that
logs are byte-identical to fresh instances).
"""

from __future__ import annotations

from master.instances import InstancePool
from master.runner import Simulation

#: The instances parked by this process's runs.
PROCESS_POOL = InstancePool()


class ReusingSimulation(Simulation):
    """A :class:`master.runner.Simulation` whose FMU instances are reused across runs."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("instance_pool", PROCESS_POOL)
        super().__init__(*args, **kwargs)


def pool_size() -> int:
    """Number of parked FMU instances in this process."""
    return len(PROCESS_POOL)


def clear_pool() -> None:
    """Free every parked instance (fmi2FreeInstance)."""
    PROCESS_POOL.close()


def simulation_class(reuse: str) -> type[Simulation]:
    """``ReusingSimulation`` for ``reuse="reset"``, the runner's Simulation for ``"reinstantiate"``."""
    if reuse not in ("reset", "reinstantiate"):
        raise ValueError(f"reuse {reuse!r} is not 'reset' or 'reinstantiate'")
    return ReusingSimulation if reuse == "reset" else Simulation

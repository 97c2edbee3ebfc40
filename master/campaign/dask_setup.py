"""Set-up of the Dask workers of a campaign's own ``LocalCluster`` (imported with the Dask backend only)."""

from __future__ import annotations

from distributed import WorkerPlugin

from master.campaign.worker_exit import exit_without_teardown


class FastExitPlugin(WorkerPlugin):
    """Every worker, restarted ones too, ends with :func:`exit_without_teardown` (see there why)."""

    def setup(self, worker) -> None:  # noqa: ARG002 - the WorkerPlugin interface
        exit_without_teardown()


def dask_setup(worker) -> None:  # noqa: ARG001 - Dask's preload interface
    """``dask worker ADDRESS --nthreads 1 --preload master.campaign.dask_setup``: the same exit for
    workers started by hand to join a campaign through its scheduler address."""
    exit_without_teardown()

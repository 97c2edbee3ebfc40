"""How campaign worker processes end: ``os._exit`` after their exit handlers, no interpreter teardown.

Imported by every local-pool worker (its initializer), so it imports nothing heavy.
"""

from __future__ import annotations

import atexit
import logging
import os
import sys


def exit_without_teardown() -> None:
    """When this worker process ends, leave with ``os._exit`` after the other ``atexit`` handlers
    instead of tearing the interpreter down (the local pool's initializer; the Dask plugin's set-up).

    * Speed: tearing down a process with seven FMUs' modules and tables loaded takes about 0.6 s,
      and the campaign waits for its workers to end.
    * Safety: torn down, a Dask worker with FMU instances parked by :mod:`master.reuse`
      aborted in glibc ("free(): corrupted unsorted chunks") after Python had finalised.

    Nothing in a worker needs the teardown: each run closes its log and writes its result file
    before it returns. Registered when the worker starts, this handler runs after those
    registered later (``atexit`` runs last-in, first-out), such as the runner's removal of the
    extracted FMUs.
    """
    def leave() -> None:
        logging.shutdown()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(0)

    atexit.register(leave)

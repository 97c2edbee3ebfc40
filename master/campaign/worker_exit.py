"""How campaign worker processes end: ``os._exit`` after their exit handlers, no interpreter teardown,
and with their parent when it dies.

Imported by every local-pool worker (its initializer), so it imports nothing heavy.
"""

from __future__ import annotations

import atexit
import ctypes
import logging
import os
import signal
import sys
import threading
import time

PR_SET_PDEATHSIG = 1  # linux/prctl.h
#: how often the watchdog thread checks that the parent process is alive [s]
PARENT_CHECK_INTERVAL = 0.5


def exit_without_teardown() -> None:
    """When this worker process ends, leave with ``os._exit`` after the other ``atexit`` handlers
    instead of tearing the interpreter down (the local pool's initializer; the Dask plugin's set-up).

    * Speed: tearing down a process with seven FMUs' modules and tables loaded takes about 0.6 s,
      and the campaign waits for its workers to end.
    * Safety: torn down, a Dask worker with FMU instances parked by :mod:`master.reuse`
      aborted in glibc ("free(): corrupted unsorted chunks") after Python had finalised.

    Nothing in a worker needs the teardown: each run closes its log and writes its result file
    before it returns. Registered when the worker starts, this handler runs after those
    registered later (``atexit`` runs last-in, first-out).
    """
    def leave() -> None:
        logging.shutdown()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(0)

    atexit.register(leave)


def die_with_parent() -> None:
    """End this worker process as soon as the process that started it dies (even by SIGKILL).

    A watchdog thread checks every :data:`PARENT_CHECK_INTERVAL` seconds that the parent process
    is still the one that started this worker and leaves with ``os._exit`` when it is not: an
    orphaned worker would otherwise go on with the queued runs and write their results into a
    folder that another campaign may own by then. On Linux the kernel's parent-death signal
    (``prctl(PR_SET_PDEATHSIG, SIGKILL)``) ends it at once as well.
    """
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the watchdog is enough
            pass
    if os.getppid() != parent or parent == 1:  # the parent died before prctl took effect
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_CHECK_INTERVAL)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()

"""FMU instances of one process: extraction, the logger callback, instantiation and the instance pool.

The runner (:mod:`master.runner`) instantiates every FMU at the start of a run and frees it at the
end. Given an :class:`InstancePool`, it parks each healthy instance at the end of a run instead
(after ``fmi2Terminate``) and the next run of the same FMU takes it back with ``fmi2Reset``, which
returns it to the *instantiated* state. That skips fmpy's library binding and the FMU's own
instantiation: about 30 ms per run for the default system of seven units (a trim of about 25
one-step runs: 1.5 -> 0.7 s, ``bench/trim_time.py``). A trim and a campaign worker use one.
pythonfmu's reset builds a fresh Python slave object, so no state leaks from one run to the next
(``tests/campaign/test_campaign_real.py`` checks byte-identical logs,
``tests/system/test_trim_b747.py`` identical trims).

A unit that failed is neither parked nor, for pythonfmu FMUs, freed (see :func:`free_instance`).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import tempfile
from collections import deque
from pathlib import Path

from master.interface import FmuInterface

#: instance name -> the message store of the simulation that owns it (see fmu_callbacks).
LOG_SINKS: dict[str, dict[str, deque]] = {}
_CALLBACKS: list = []
_EXTRACTED: dict[tuple[Path, int, int], str] = {}
#: environment variable naming the folder of extracted FMUs (default: the user's cache folder)
FMU_CACHE_ENV = "FMI_MASTER_FMU_CACHE"


def fmu_callbacks():
    """The one fmi2CallbackFunctions of the process (kept alive for good: FMUs keep its address).

    Its logger stores each message under the instance name in the message store of the
    simulation that instantiated it (:data:`LOG_SINKS`), so errors can quote the FMU's own words.
    """
    if _CALLBACKS:
        return _CALLBACKS[0]
    from fmpy.fmi2 import defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

    def on_log(env, instance, status, category, message) -> None:
        name = instance.decode("utf-8", "replace") if instance else "?"
        text = message.decode("utf-8", "replace") if message else ""
        sink = LOG_SINKS.get(name)
        if sink is not None:
            sink.setdefault(name, deque(maxlen=20)).append((status, text))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(on_log)
    callbacks.allocateMemory = defaultCallbacks.allocateMemory
    callbacks.freeMemory = defaultCallbacks.freeMemory
    # No fmpy.logging.addLoggerProxy: it keeps ONE process-wide pointer to the last Python logger
    # it wrapped, so after any other fmpy user (simulate_fmu, a test) installs its own and frees
    # it, our FMUs' messages jump into freed memory (seen as a segfault in fmi2SetReal's error
    # path). Without it the message arrives as the unformatted format string: pythonfmu passes
    # its text that way; C FMUs using printf arguments show their format string.
    _CALLBACKS.extend([callbacks, on_log])
    return callbacks


def fmu_cache_root() -> Path:
    """Where extracted FMUs are kept: ``$FMI_MASTER_FMU_CACHE``, else
    ``$XDG_CACHE_HOME/fmi-master/fmus`` (default ``~/.cache/fmi-master/fmus``)."""
    if os.environ.get(FMU_CACHE_ENV):
        return Path(os.environ[FMU_CACHE_ENV])
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "fmi-master" / "fmus"


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def extract_once(fmu: Path) -> str:
    """The extracted folder of an FMU, shared by every process of the user: one folder per FMU
    content (sha256) in :func:`fmu_cache_root`, extracted into a temporary folder beside it and
    renamed into place when complete, so a crash leaves no half-extracted FMU and no temporary
    folder behind to clean up; memoised per process (per path, size and modification time)."""
    from fmpy import extract

    stat = fmu.stat()
    key = (fmu, stat.st_size, stat.st_mtime_ns)
    if key not in _EXTRACTED:
        root = fmu_cache_root()
        target = root / f"{_sha256(fmu)[:32]}_{fmu.stem}"
        if not target.is_dir():
            root.mkdir(parents=True, exist_ok=True)
            scratch = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=root))
            try:
                extract(str(fmu), unzipdir=str(scratch / "fmu"))
                try:
                    os.rename(scratch / "fmu", target)
                except OSError:  # another process renamed its copy first: use that one
                    if not target.is_dir():
                        raise
            finally:
                shutil.rmtree(scratch, ignore_errors=True)
        _EXTRACTED[key] = str(target)
    return _EXTRACTED[key]


def new_instance(name: str, info: FmuInterface, logging_on: bool = True):
    """A freshly instantiated fmpy ``FMU2Slave`` of ``info``'s FMU named ``name`` (raises on failure)."""
    from fmpy.fmi2 import FMU2Slave

    slave = FMU2Slave(guid=info.guid, unzipDirectory=extract_once(info.path),
                      modelIdentifier=info.model_identifier, instanceName=name)
    slave.instantiate(callbacks=fmu_callbacks(), loggingOn=logging_on)
    return slave


def free_instance(slave, info: FmuInterface, failed: bool) -> None:
    """``fmi2FreeInstance`` of ``slave``, except for a failed pythonfmu instance (leaked on purpose).

    pythonfmu 0.7 releases its Python objects when a Python exception escapes
    (handle_py_exception -> cleanPyObject) and again in fmi2FreeInstance: freeing such an
    instance corrupts the interpreter (a later garbage collection crashes). fmpy's
    ``freeInstance()`` is not used either: it also dlcloses the library, which pythonfmu does not
    survive; the extraction is cached per process (:func:`extract_once`), so a library is loaded
    once per FMU file anyway.
    """
    if failed and info.generation_tool.startswith("PythonFMU"):
        return
    slave.fmi2FreeInstance(slave.component)


class InstancePool:
    """Terminated FMU instances kept for the next run of the same component and FMU file."""

    def __init__(self) -> None:
        self._parked: dict[tuple[str, str, str], object] = {}

    @staticmethod
    def _key(name: str, info: FmuInterface) -> tuple[str, str, str]:
        return name, str(info.path), info.guid

    def take(self, name: str, info: FmuInterface):
        """A parked instance of ``name`` from ``info``'s FMU, or None. The caller resets it."""
        return self._parked.pop(self._key(name, info), None)

    def park(self, name: str, info: FmuInterface, slave) -> bool:
        """Keep a terminated ``slave``; False (not kept) when the place is taken."""
        key = self._key(name, info)
        if key in self._parked:
            return False
        self._parked[key] = slave
        return True

    def __len__(self) -> int:
        return len(self._parked)

    def close(self) -> None:
        """Free every parked instance (fmi2FreeInstance)."""
        while self._parked:
            _key, slave = self._parked.popitem()
            with contextlib.suppress(Exception):  # best effort: the instances are not used again
                slave.fmi2FreeInstance(slave.component)

    def __enter__(self) -> InstancePool:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

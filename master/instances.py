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

At interpreter exit :func:`release_fmu_library_states` empties pythonfmu's process-wide interpreter
state in every FMU library of the process (ours and any other host's, e.g. libcosim's) before the
C++ static destructors run: pythonfmu 0.7 otherwise releases that state twice at exit (its static
``shared_ptr`` destructor, then its library destructor ``onLibraryUnload`` on the destroyed
object), a write into freed heap that glibc reports as ``free(): corrupted unsorted chunks``.

pythonfmu FMUs share the process's one interpreter and ``sys.modules``: an FMU that another host
(libcosim, ``fmpy.simulate_fmu``) extracted, ran and removed leaves its modules cached with their
files gone, and a later instance of the same FMU would run that copy (with its data files
missing). :func:`forget_removed_modules` drops such modules before each instantiation, so the
instance imports its own extracted copy.
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import os
import shutil
import sys
import tempfile
from collections import deque
from pathlib import Path

from master.interface import FmuInterface

#: instance name -> the message store of the simulation that owns it (see fmu_callbacks).
LOG_SINKS: dict[str, dict[str, deque]] = {}
_CALLBACKS: list = []
_EXTRACTED: dict[tuple[Path, int, int], str] = {}
_EXTRACT_ROOT: list[Path] = []
#: shared-library files of the FMUs this process instantiated (for the exit-time release)
_LIBRARIES: set[str] = set()
#: pythonfmu 0.7's exported function that drops its library's process-wide interpreter state
PYTHONFMU_STATE_RELEASE = "finalizePythonInterpreter"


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


def extract_once(fmu: Path) -> str:
    """Extract an FMU once per process (per path, size and modification time); removed at exit."""
    from fmpy import extract

    stat = fmu.stat()
    key = (fmu, stat.st_size, stat.st_mtime_ns)
    if key not in _EXTRACTED:
        if not _EXTRACT_ROOT:
            _EXTRACT_ROOT.append(Path(tempfile.mkdtemp(prefix="upset_fmus_")))
            atexit.register(shutil.rmtree, _EXTRACT_ROOT[0], True)
        target = _EXTRACT_ROOT[0] / f"{len(_EXTRACTED)}_{fmu.stem}"
        _EXTRACTED[key] = extract(str(fmu), unzipdir=str(target))
    return _EXTRACTED[key]


def new_instance(name: str, info: FmuInterface, logging_on: bool = True):
    """A freshly instantiated fmpy ``FMU2Slave`` of ``info``'s FMU named ``name`` (raises on failure)."""
    from fmpy.fmi2 import FMU2Slave

    unzipdir = extract_once(info.path)
    forget_removed_modules(unzipdir)
    slave = FMU2Slave(guid=info.guid, unzipDirectory=unzipdir,
                      modelIdentifier=info.model_identifier, instanceName=name)
    _LIBRARIES.add(slave.dll._name)
    slave.instantiate(callbacks=fmu_callbacks(), loggingOn=logging_on)
    return slave


def forget_removed_modules(unzipdir: str) -> list[str]:
    """Drop the cached modules of a removed copy of this pythonfmu FMU; returns their names.

    When the FMU's slave module (``resources/slavemodule.txt``) is already imported from a file
    that no longer exists, every module imported from that folder (the slave module, its bundled
    packages) leaves ``sys.modules``; pythonfmu then imports this extraction's copy. Modules whose
    files exist (this master's extractions, a source tree) are kept. Live objects of the removed
    copy keep their module objects.
    """
    marker = Path(unzipdir) / "resources" / "slavemodule.txt"
    if not marker.is_file():
        return []
    slave_module = sys.modules.get(marker.read_text(encoding="utf-8").strip())
    origin = getattr(slave_module, "__file__", None)
    if not origin or Path(origin).exists():
        return []
    folder = Path(origin).parent
    stale = [name for name, module in list(sys.modules.items())
             if _file_under(getattr(module, "__file__", None), folder)]
    for name in stale:
        del sys.modules[name]
    return stale


def _file_under(file: str | None, folder: Path) -> bool:
    return bool(file) and Path(file).is_relative_to(folder)


def loaded_fmu_libraries() -> list[str]:
    """Every FMU binary mapped in this process (``.../binaries/<platform>/<id>.so``, whoever loaded
    it), read from ``/proc/self/maps``; elsewhere only the libraries this master loaded."""
    found = set(_LIBRARIES)
    with contextlib.suppress(OSError), open("/proc/self/maps", encoding="utf-8", errors="replace") as maps:
        for line in maps:
            name = _mapped_path(line)
            if name.endswith(".so") and Path(name).parent.parent.name == "binaries":
                found.add(name)
    return sorted(found)


def _mapped_path(maps_line: str) -> str:
    """The file of one ``/proc/self/maps`` line ('' for anonymous mappings), without ' (deleted)'."""
    start = maps_line.find("/")
    name = maps_line[start:].rstrip("\n") if start >= 0 else ""
    return name.removesuffix(" (deleted)")


def release_fmu_library_states() -> int:
    """Call pythonfmu's :data:`PYTHONFMU_STATE_RELEASE` in every loaded FMU library that exports it.

    Run at interpreter exit (registered below). It drops the library's own reference to its
    interpreter state (live instances keep theirs), so the C++ static destructor and the library
    destructor that both release it at process exit find it empty. Returns how many libraries
    were released; a library no longer loaded is skipped.
    """
    released = 0
    for path in loaded_fmu_libraries():
        try:
            library = ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_LAZY)
            release = getattr(library, PYTHONFMU_STATE_RELEASE)
        except (OSError, AttributeError):  # unloaded since, or not a pythonfmu binary
            continue
        release.restype = None
        release.argtypes = []
        release()
        released += 1
    return released


atexit.register(release_fmu_library_states)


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

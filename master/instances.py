"""FMU instances of one process: extraction, the logger callback, instantiation and the instance pool.

The runner (:mod:`master.runner`) instantiates every FMU at the start of a run and frees it at the
end. Given an :class:`InstancePool`, it parks each healthy instance at the end of a run instead
(after ``fmi2Terminate``) and the next run of the same FMU takes it back with ``fmi2Reset``, which
returns it to the *instantiated* state. That skips fmpy's library binding and the FMU's own
instantiation, which counts where an application makes many short runs of one system (a search
for a steady state, a campaign worker). pythonfmu's reset builds a fresh Python slave object, so
no state leaks from one run to the next (the tests check byte-identical logs).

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
import functools
import hashlib
import os
import shutil
import sys
import tempfile
from collections import deque
from collections.abc import Iterator
from pathlib import Path

from master.file_version import FileVersion, file_version
from master.inprocess import InProcessSlave, runs_in_process
from master.interface import FmuInterface

#: instance name -> the message store of the simulation that owns it (see fmu_callbacks).
LOG_SINKS: dict[str, dict[str, deque]] = {}
#: expand_arguments -> (fmi2CallbackFunctions, ctypes logger, Python logger, proxy) of fmu_callbacks
_CALLBACKS: dict[bool, tuple] = {}
_EXTRACTED: dict[tuple[Path, int, int], str] = {}
#: shared-library files of the FMUs this process instantiated (for the exit-time release)
_LIBRARIES: set[str] = set()
#: pythonfmu 0.7's exported function that drops its library's process-wide interpreter state
PYTHONFMU_STATE_RELEASE = "finalizePythonInterpreter"


#: environment variable naming the folder of extracted FMUs (default: the user's cache folder)
FMU_CACHE_ENV = "FMI_MASTER_FMU_CACHE"


def _store(name: str, status: int, text: str) -> None:
    sink = LOG_SINKS.get(name)
    if sink is not None:
        sink.setdefault(name, deque(maxlen=20)).append((status, text))


def fmu_callbacks(expand_arguments: bool = True):
    """The fmi2CallbackFunctions of the process (two: with and without ``expand_arguments``; kept
    alive for good: FMUs keep their address).

    Their logger stores each message under the instance name in the message store of the
    simulation that instantiated it (:data:`LOG_SINKS`), so errors can quote the FMU's own words.
    With ``expand_arguments`` the logger FMUs call is fmpy's native proxy (``fmpy/logging``),
    which expands the printf arguments (``"%s: value %g"`` and its varargs) with ``vsnprintf``
    before calling ours (see :func:`_private_logger_proxy`); where fmpy ships no proxy for the
    platform, a message arrives as its format string. Without, the message is taken as it comes:
    for FMUs that pass their text as the format string (pythonfmu), whose '%' must stay a '%'.
    """
    if expand_arguments in _CALLBACKS:
        return _CALLBACKS[expand_arguments][0]
    from fmpy.fmi2 import defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

    def on_log(env, instance, status, category, message) -> None:
        name = instance.decode("utf-8", "replace") if instance else "?"
        _store(name, status, message.decode("utf-8", "replace") if message else "")

    callbacks = fmi2CallbackFunctions()
    logger = fmi2CallbackLoggerTYPE(on_log)
    callbacks.logger = logger
    callbacks.allocateMemory = defaultCallbacks.allocateMemory
    callbacks.freeMemory = defaultCallbacks.freeMemory
    proxy = _private_logger_proxy() if expand_arguments else None
    if proxy is not None:  # callbacks.logger becomes the proxy, which calls ``logger``
        proxy(ctypes.byref(callbacks))
    _CALLBACKS[expand_arguments] = (callbacks, logger, on_log, proxy)
    return callbacks


def _private_logger_proxy():
    """``addLoggerProxy`` of a private copy of fmpy's native logger proxy, or None.

    The proxy (``logMessage(env, instance, status, category, message, ...)``) formats the message
    with its varargs and calls the logger it replaced, which it keeps in ONE static of the
    library. fmpy's own copy of the library is shared with every other fmpy user in the process
    (``fmpy.fmi2`` wraps its default logger at import, ``simulate_fmu`` its own): after another
    user wraps a Python logger and frees it, FMUs holding the proxy jump into freed memory (a
    segfault in an FMU's error path). A copy under another path is a separate library with its
    own static that only this module sets, once, to a callback kept alive for good.
    """
    import fmpy

    source = Path(fmpy.__file__).parent / "logging" / fmpy.platform / f"logging{fmpy.sharedLibraryExtension}"
    if not source.is_file():
        return None
    target = fmu_cache_root() / f"logger_proxy_{_sha256(source)[:32]}{fmpy.sharedLibraryExtension}"
    if not target.is_file():
        target.parent.mkdir(parents=True, exist_ok=True)
        scratch = target.with_name(f".{target.name}.{os.getpid()}")
        shutil.copyfile(source, scratch)
        os.replace(scratch, target)
    add_proxy = ctypes.CDLL(str(target)).addLoggerProxy
    add_proxy.argtypes = [ctypes.c_void_p]
    add_proxy.restype = None
    return add_proxy


def _fmi3_logger(name: str):
    """The logMessage function of FMI 3.0 instance ``name``: FMI 3.0 passes the message formatted
    (no varargs) and without the instance name, so each instance gets its own. fmpy's
    ``FMU3Slave`` keeps the ctypes callback alive with the instance."""

    def on_log(env, status, category, message) -> None:
        _store(name, status, message.decode("utf-8", "replace") if message else "")

    return on_log


def fmu_cache_root() -> Path:
    """Where extracted FMUs are kept: ``$FMI_MASTER_FMU_CACHE``, else
    ``$XDG_CACHE_HOME/fmi-master/fmus`` (default ``~/.cache/fmi-master/fmus``)."""
    if os.environ.get(FMU_CACHE_ENV):
        return Path(os.environ[FMU_CACHE_ENV])
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "fmi-master" / "fmus"


def _sha256(path: Path) -> str:
    """sha256 of a file's bytes, in hex."""
    with open(path, "rb") as stream:
        return hashlib.file_digest(stream, "sha256").hexdigest()


def extract_once(fmu: Path) -> str:
    """The extracted folder of an FMU, shared by every process of the user: one folder per FMU
    content (sha256) in :func:`fmu_cache_root`, extracted into a temporary folder beside it and
    renamed into place when complete, so a crash leaves no half-extracted FMU and no temporary
    folder behind to clean up; memoised per process (per path and
    :func:`master.file_version.file_version`)."""
    from fmpy import extract

    key = (fmu, file_version(fmu))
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


#: how FMUs run: ``in_process`` calls a pythonfmu FMU's Python slave directly
#: (:mod:`master.inprocess`; every other FMU through its binary), ``fmi`` calls every FMU through
#: its FMI binary
ENGINES = ("in_process", "fmi")
#: environment variable choosing the engine of runs that do not name one (default ``in_process``)
ENGINE_ENV = "FMI_MASTER_ENGINE"


def default_engine() -> str:
    """The engine of runs that name none: ``$FMI_MASTER_ENGINE``, else ``in_process``."""
    return check_engine(os.environ.get(ENGINE_ENV) or ENGINES[0], ENGINE_ENV)


def check_engine(engine: str, where: str = "engine") -> str:
    """``engine`` if it is one of :data:`ENGINES`; raises ValueError naming ``where`` otherwise."""
    if engine not in ENGINES:
        raise ValueError(f"{where}: engine {engine!r} is not one of {', '.join(ENGINES)}")
    return engine


def new_instance(name: str, info: FmuInterface, logging_on: bool = True, engine: str = "fmi"):
    """A freshly instantiated fmpy ``FMU2Slave`` (``FMU3Slave`` for FMI 3.0) of ``info``'s FMU
    named ``name`` (raises on failure); with ``engine="in_process"``, an
    :class:`master.inprocess.InProcessSlave` for a pythonfmu FMU. An FMI 3.0 instance runs without
    event mode and without early return."""
    unzipped = extract_once(info.path)
    _check_binary(info, Path(unzipped))
    if check_engine(engine) == "in_process" and info.fmi_version == "2.0" \
            and runs_in_process(info.generation_tool, unzipped):
        forget_removed_modules(unzipped)
        slave = InProcessSlave(unzipped, name, lambda status, text: _store(name, status, text), logging_on)
        with own_bundled_modules(unzipped):
            slave.instantiate()
        return slave
    if info.fmi_version == "3.0":
        from fmpy.fmi3 import FMU3Slave

        slave = FMU3Slave(guid=info.guid, unzipDirectory=unzipped,
                          modelIdentifier=info.model_identifier, instanceName=name)
        slave.instantiate(loggingOn=logging_on, eventModeUsed=False, earlyReturnAllowed=False,
                          logMessage=_fmi3_logger(name))
        return slave
    from fmpy.fmi2 import FMU2Slave

    forget_removed_modules(unzipped)
    slave = FMU2Slave(guid=info.guid, unzipDirectory=unzipped,
                      modelIdentifier=info.model_identifier, instanceName=name)
    _LIBRARIES.add(slave.dll._name)
    pythonfmu = info.generation_tool.startswith("PythonFMU")
    with own_bundled_modules(unzipped):
        slave.instantiate(callbacks=fmu_callbacks(expand_arguments=not pythonfmu), loggingOn=logging_on)
    return slave


def _check_binary(info: FmuInterface, unzipped: Path) -> None:
    """Raise a clear error when the FMU has no binary for this platform (FMI 2.0 ``linux64``,
    FMI 3.0 ``x86_64-linux`` style folder names), naming the platforms it has."""
    import fmpy

    platform = fmpy.platform_tuple if info.fmi_version == "3.0" else fmpy.platform
    library = unzipped / "binaries" / platform / f"{info.model_identifier}{fmpy.sharedLibraryExtension}"
    if not library.is_file():
        found = sorted(p.name for p in (unzipped / "binaries").glob("*") if p.is_dir())
        raise RuntimeError(f"{info.path.name} (FMI {info.fmi_version}) has no binary for platform "
                           f"{platform} (binaries/{platform}/{library.name}); it has: "
                           f"{', '.join(found) or 'no binaries'}")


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


#: bundled packages that stay shared: pythonfmu's own runtime, whose ``Fmi2Slave`` every slave class
#: of the process derives from (the host's copy where it has one, as pythonfmu expects)
SHARED_RUNTIME_PACKAGES = frozenset({"pythonfmu"})


def bundled_module_names(unzipdir: str) -> set[str]:
    """Top-level names of the Python modules and packages a pythonfmu FMU bundles in ``resources/``
    (none for other FMUs), its shared runtime (:data:`SHARED_RUNTIME_PACKAGES`) left out. Read
    again only when the ``resources`` folder's listing changed (its modification time)."""
    resources = os.path.join(unzipdir, "resources")
    try:
        listed = os.stat(resources).st_mtime_ns
    except OSError:
        return set()
    return set(_bundled_names(resources, listed))


@functools.lru_cache(maxsize=256)
def _bundled_names(resources: str, _listed: int) -> frozenset[str]:
    """:func:`bundled_module_names` of the ``resources`` folder as it is listed at ``_listed``."""
    folder = Path(resources)
    if not (folder / "slavemodule.txt").is_file():
        return frozenset()
    names = set()
    for entry in folder.iterdir():
        if entry.is_dir() and any(entry.glob("__init__.*")):
            names.add(entry.name)
        elif entry.is_file() and entry.suffix in (".py", ".so", ".pyd"):
            names.add(entry.name.split(".", 1)[0])
    return frozenset(names - SHARED_RUNTIME_PACKAGES)


@contextlib.contextmanager
def own_bundled_modules(unzipdir: str) -> Iterator[dict[str, object]]:
    """While a pythonfmu FMU instantiates, hide the process's copies of the modules it bundles
    that were imported from elsewhere (a source tree, another FMU's folder), so the instance
    imports its own copy (its compiled modules, its version); then put them back, so the host's
    imports do not change. A copy whose files are byte-identical to the FMU's own stays shared
    (:func:`identical_copy_loaded`). Yields the hidden modules by name."""
    folder = Path(unzipdir) / "resources"
    names = {name for name in bundled_module_names(unzipdir) if not identical_copy_loaded(name, folder)}
    hidden = _loaded_elsewhere(names, folder)
    for name in hidden:
        del sys.modules[name]
    try:
        yield hidden
    finally:
        sys.modules.update(hidden)


def _loaded_elsewhere(names: set[str], folder: Path) -> dict[str, object]:
    """The imported modules named ``names`` or inside those packages whose file is not under
    ``folder`` (or that have none), by name. ``sys.modules`` is searched only when one of the
    top-level modules is imported from elsewhere: a package's submodules are imported from its own
    folder, and none is imported without its package (the import system's rule; whoever removes a
    package from ``sys.modules`` by hand removes its submodules with it, as this module does)."""
    modules = sys.modules
    if not any(name in modules and not _file_under(getattr(modules[name], "__file__", None), folder)
               for name in names):
        return {}
    dotted = tuple(name + "." for name in names)
    return {key: module for key, module in list(modules.items())
            if (key in names or key.startswith(dotted))
            and not _file_under(getattr(module, "__file__", None), folder)}


def identical_copy_loaded(name: str, resources: Path) -> bool:
    """True when the top-level module or package ``name`` is imported from outside ``resources``
    (another FMU's folder) from files byte-identical to ``resources``' copy: the same names and
    contents, ``__pycache__`` left out. Such a copy is shared: one copy of the code in memory and
    in the processor's caches for every FMU that bundles it, as pythonfmu's own binary shares any
    module by name. A copy whose files are gone or differ is not."""
    location = _module_location(sys.modules.get(name))
    if location is None or _file_under(location, resources):
        return False
    loaded = _files_digest(location)
    return loaded is not None and loaded == _files_digest(os.path.join(resources, os.path.basename(location)))


def _module_location(module: object) -> str | None:
    """A package's folder, or a single-file module's file (None for built-in and namespace ones)."""
    file = getattr(module, "__file__", None)
    if not file:
        return None
    return os.path.dirname(file) if hasattr(module, "__path__") else file


def _files_digest(location: str) -> str | None:
    """sha256 over a module file, or a package folder's files (relative names and contents,
    ``__pycache__`` left out); None when it does not exist. Cached while every file keeps its
    :func:`master.file_version.file_version`."""
    if os.path.isfile(location):
        base, files = os.path.dirname(location), [location]
    elif os.path.isdir(location):
        base, files = location, sorted(_package_files(location))
    else:
        return None
    signature = []
    for path in files:
        signature.append((path[len(base) + 1:], path, file_version(path)))
    return _digest_of_files(tuple(signature))


def _package_files(folder: str) -> Iterator[str]:
    """Every file under ``folder``, ``__pycache__`` folders left out."""
    with os.scandir(folder) as entries:
        for entry in entries:
            if entry.is_dir():
                if entry.name != "__pycache__":
                    yield from _package_files(entry.path)
            elif entry.is_file():
                yield entry.path


@functools.lru_cache(maxsize=256)
def _digest_of_files(signature: tuple[tuple[str, str, FileVersion], ...]) -> str:
    """sha256 of the files named in ``signature`` ((relative name, path, file version) each)."""
    digest = hashlib.sha256()
    for relative, path, _version in signature:
        digest.update(relative.encode() + b"\0")
        digest.update(Path(path).read_bytes())
    return digest.hexdigest()


def _file_under(file: str | None, folder: Path | str) -> bool:
    """True when the absolute path ``file`` lies inside ``folder`` (compared as text, as
    ``Path.is_relative_to``)."""
    return bool(file) and (file + os.sep).startswith(os.path.join(folder, ""))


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
    _free(slave)


def _free(slave) -> None:
    """The FMI freeInstance of ``slave`` (FMI 2.0 or 3.0) without unloading its library."""
    free = getattr(slave, "fmi3FreeInstance", None) or slave.fmi2FreeInstance
    free(slave.component)


class InstancePool:
    """Terminated FMU instances kept for the next run of the same component and FMU file."""

    def __init__(self) -> None:
        self._parked: dict[tuple[str, str, str], object] = {}

    @staticmethod
    def _key(name: str, info: FmuInterface, engine: str) -> tuple[str, str, str, str]:
        return name, str(info.path), info.guid, engine

    def take(self, name: str, info: FmuInterface, engine: str = "fmi"):
        """A parked instance of ``name`` from ``info``'s FMU run by ``engine``, or None. The caller
        resets it."""
        return self._parked.pop(self._key(name, info, engine), None)

    def park(self, name: str, info: FmuInterface, slave, engine: str = "fmi") -> bool:
        """Keep a terminated ``slave`` (run by ``engine``); False (not kept) when the place is taken."""
        key = self._key(name, info, engine)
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
                _free(slave)

    def __enter__(self) -> InstancePool:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

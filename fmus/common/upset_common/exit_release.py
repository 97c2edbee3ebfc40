"""At the host's exit, empty pythonfmu 0.7's interpreter state in this FMU's own library.

pythonfmu 0.7 keeps one ``std::shared_ptr<PyState>`` per FMU library at namespace scope. At
process exit the C++ static destructor releases it, then the library destructor
(``onLibraryUnload`` -> ``finalizePythonInterpreter``) releases the destroyed object a second
time, writing into a freed heap chunk; glibc may abort the host later at exit
(docs/third_party_tools.md). A unit's first instance in a process registers the library's
exported ``finalizePythonInterpreter`` itself as a C exit handler (``__cxa_atexit``). The C
library runs exit handlers in the reverse order of their registration, so it runs before the
static destructor registered when the library was loaded, and both later releases find the state
empty. No Python runs in the handler, so it serves any host: a Python program (fmpy, libcosimpy,
an FMU container in fmpy, this project's master), where the interpreter has already finalized,
and a C or C++ tool, where pythonfmu started the interpreter and the release finalizes it.

The unit also opens its library once more and never closes it, so a host's ``dlclose`` cannot
unload the code the handler points to.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

#: pythonfmu's exported release of its interpreter state (``void finalizePythonInterpreter()``).
STATE_RELEASE = "finalizePythonInterpreter"
#: the FMI platform folders whose binaries can be looked up without loading them
BINARY_SUFFIXES = {"linux64": ".so", "darwin64": ".dylib"}

#: the binaries whose release is registered, and the handles that keep them loaded
_registered: list[str] = []
_pinned: list[ctypes.CDLL] = []
_seen_resources: set[str] = set()


def fmu_binaries(resources: str | os.PathLike[str]) -> list[str]:
    """The FMU binaries beside the resources folder ``resources`` (``binaries/<platform>/``)."""
    root = Path(resources).parent / "binaries"
    found = []
    for platform, suffix in BINARY_SUFFIXES.items():
        folder = root / platform
        if folder.is_dir():
            found += sorted(str(path) for path in folder.iterdir() if path.name.endswith(suffix))
    return found


def loaded_library(path: str) -> ctypes.CDLL | None:
    """The library at ``path`` if the process has loaded it, without loading it, else None."""
    try:
        return ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_LAZY)
    except OSError:
        return None


def release_at_exit(resources: str | os.PathLike[str] | None) -> list[str]:
    """Register the exit release of the pythonfmu library of the FMU extracted around
    ``resources``, once per folder; returns the binaries registered now. Nothing is registered
    for a unit without a resources folder, whose binary the process has not loaded (a unit run
    in-process), or whose binary is not pythonfmu's."""
    if resources is None or not hasattr(os, "RTLD_NOLOAD"):
        return []
    key = os.fspath(resources)
    if key in _seen_resources:
        return []
    _seen_resources.add(key)
    registered = []
    for path in fmu_binaries(key):
        library = loaded_library(path)
        release = getattr(library, STATE_RELEASE, None) if library is not None else None
        if release is None:
            continue
        _pinned.append(ctypes.CDLL(path, mode=os.RTLD_LAZY))   # one reference more, never dropped
        _register_exit_handler(release)
        _registered.append(path)
        registered.append(path)
    return registered


def _register_exit_handler(function: ctypes._CFuncPtr) -> None:
    """Have the C library call the C function ``function`` (no arguments) at process exit."""
    libc = ctypes.CDLL(None)
    cxa_atexit = libc.__cxa_atexit
    cxa_atexit.restype = ctypes.c_int
    cxa_atexit.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    # called as function(NULL): a function of no arguments ignores the argument register
    if cxa_atexit(ctypes.cast(function, ctypes.c_void_p), None, None) != 0:
        raise OSError(f"__cxa_atexit refused the exit release '{STATE_RELEASE}'")

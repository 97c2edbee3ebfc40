"""At a Python host's exit, empty pythonfmu 0.7's interpreter state in this FMU's own library.

pythonfmu 0.7 keeps one ``std::shared_ptr<PyState>`` per FMU library at namespace scope. At
process exit the C++ static destructor releases it, then the library destructor
(``onLibraryUnload`` -> ``finalizePythonInterpreter``) releases the destroyed object a second
time, writing into a freed heap chunk; glibc may abort the host later at exit
(docs/third_party_tools.md). A unit's first instance in a process registers an exit hook that
calls its library's exported ``finalizePythonInterpreter`` from Python's ``atexit``, before the
C-level exit handlers, so both later releases find the state empty. This covers every Python
host (fmpy, an FMU container run in fmpy, this project's master), whoever wrote it.

The hook is registered only when the host's program started the interpreter (``sys.orig_argv``
is not empty). When pythonfmu started it (a C or C++ host), Python's exit hooks run inside that
release, which must not be entered again.
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import os
import sys
from pathlib import Path
from typing import NamedTuple

#: pythonfmu's exported release of its interpreter state (``void finalizePythonInterpreter()``).
STATE_RELEASE = "finalizePythonInterpreter"
#: the FMI platform folders whose binaries can be looked up without loading them
BINARY_SUFFIXES = {"linux64": ".so", "darwin64": ".dylib"}


class LibraryFile(NamedTuple):
    """An FMU binary as registered: its path as the resources folder spells it, and its file."""

    path: str
    device: int
    inode: int


_libraries: list[LibraryFile] = []
_seen_resources: set[str] = set()


def host_started_python() -> bool:
    """True when the process's own program started the interpreter (a Python host), False when
    an FMU library did (``Py_Initialize`` without arguments leaves ``sys.orig_argv`` empty)."""
    return bool(getattr(sys, "orig_argv", ()))


def fmu_binaries(resources: str | os.PathLike[str]) -> list[str]:
    """The FMU binaries beside the resources folder ``resources`` (``binaries/<platform>/``)."""
    root = Path(resources).parent / "binaries"
    found = []
    for platform, suffix in BINARY_SUFFIXES.items():
        folder = root / platform
        if folder.is_dir():
            found += sorted(str(path) for path in folder.iterdir() if path.name.endswith(suffix))
    return found


def release_at_exit(resources: str | os.PathLike[str] | None) -> None:
    """Register the exit release for the library of the FMU extracted around ``resources`` (once
    per folder; nothing for a unit without a resources folder or in a host pythonfmu started)."""
    if resources is None or not hasattr(os, "RTLD_NOLOAD") or not host_started_python():
        return
    key = os.fspath(resources)
    if key in _seen_resources:
        return
    _seen_resources.add(key)
    if not _libraries:
        atexit.register(release_states)
    for path in fmu_binaries(key):
        status = os.stat(path)
        library = LibraryFile(path, status.st_dev, status.st_ino)
        if library not in _libraries:
            _libraries.append(library)


def mapped_paths(library: LibraryFile) -> list[str]:
    """The paths under which the process maps ``library``'s file (``/proc/self/maps``, matched by
    device and inode, so whatever the spelling of the path and even after the file was removed)."""
    device = f"{os.major(library.device):02x}:{os.minor(library.device):02x}"
    found: list[str] = []
    with contextlib.suppress(OSError), open("/proc/self/maps", encoding="utf-8", errors="replace") as maps:
        for line in maps:
            fields = line.split(maxsplit=5)
            if len(fields) == 6 and fields[3] == device and fields[4] == str(library.inode):
                path = fields[5].rstrip("\n").removesuffix(" (deleted)")
                if path not in found:
                    found.append(path)
    return found


def loaded_library(library: LibraryFile) -> ctypes.CDLL | None:
    """``library`` as the process loaded it, without loading it (None when it is not loaded)."""
    for path in (*mapped_paths(library), library.path, os.path.realpath(library.path)):
        with contextlib.suppress(OSError):
            return ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_LAZY)
    return None


def release_states() -> int:
    """Call :data:`STATE_RELEASE` in each registered library that is still loaded and exports it.
    Returns how many were released."""
    released = 0
    for library in _libraries:
        loaded = loaded_library(library)
        release = getattr(loaded, STATE_RELEASE, None) if loaded is not None else None
        if release is None:  # not loaded (an in-process unit), or not pythonfmu's binary
            continue
        release.restype = None
        release.argtypes = []
        release()
        released += 1
    return released

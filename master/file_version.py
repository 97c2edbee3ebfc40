"""The version of a file for the caches that remember what was read from it.

A cache keyed by a file's modification time alone misses an edit that keeps it: a tool that sets
fixed timestamps (reproducible builds, ``touch -r``, a copy that preserves them) writing a file
of the same size, such as an FMU whose start value changed from 1.0 to 2.0. The inode and the
status-change time (``st_ctime``, set by the kernel on every write, rename or change of the
timestamps, and settable by no user tool) tell those apart. On a file system whose timestamps
are coarser than the edits (seconds), two writes within one tick stay indistinguishable.
"""

from __future__ import annotations

import os

#: (device, inode, size, modification time [ns], status-change time [ns])
FileVersion = tuple[int, int, int, int, int]


def file_version(path: str | os.PathLike) -> FileVersion:
    """The version of the file at ``path``; raises OSError when it cannot be read."""
    status = os.stat(path)
    return status.st_dev, status.st_ino, status.st_size, status.st_mtime_ns, status.st_ctime_ns

"""One campaign process per output folder: an exclusive ``fcntl.flock`` on ``<folder>/.lock``.

The lock file holds the pid of the process that holds the lock. The kernel releases a flock when
its process dies (even by SIGKILL), so a lock file left by a dead process is simply taken over
(and said so); a live holder makes a second campaign or resume on the folder fail at once with
:class:`FolderLockedError` naming it.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import sys
from pathlib import Path

LOCK_FILE = ".lock"


class FolderLockedError(RuntimeError):
    """Another live process writes into the folder (the message names its pid and command)."""


def _command_of(pid: int) -> str:
    """The command line of ``pid`` (Linux ``/proc``), or '' when unknown."""
    try:
        raw = Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return ""
    return raw.replace(b"\0", b" ").decode(errors="replace").strip()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class FolderLock:
    """``with FolderLock(folder):`` holds the folder's lock for the block (not re-entrant)."""

    def __init__(self, folder: Path | str, progress: bool = True) -> None:
        self.path = Path(folder) / LOCK_FILE
        self.progress = progress
        self._fd: int | None = None

    def acquire(self) -> None:
        """Take the lock or raise :class:`FolderLockedError` at once."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip()
            os.close(fd)
            raise FolderLockedError(self._held_message(holder)) from None
        previous = os.pread(fd, 64, 0).decode(errors="replace").strip()
        if previous.isdigit() and int(previous) != os.getpid() and self.progress:
            state = "dead" if not _alive(int(previous)) else "no longer holding it"
            sys.stderr.write(f"{self.path}: taking over the lock left by process {previous} ({state})\n")
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._fd = fd

    def _held_message(self, holder: str) -> str:
        if holder.isdigit():
            command = _command_of(int(holder))
            who = f"process {holder}" + (f" ({command})" if command else "")
        else:
            who = "another process"
        return (f"{self.path.parent} is in use: {who} is writing into it (lock file {self.path}). "
                "Wait for it to end or stop it, or use another --out.")

    def release(self) -> None:
        if self._fd is None:
            return
        with contextlib.suppress(OSError):
            os.ftruncate(self._fd, 0)
        os.close(self._fd)  # closing releases the flock
        self._fd = None

    def __enter__(self) -> FolderLock:
        if self._fd is None:
            self.acquire()
        return self

    def __exit__(self, *_exc: object) -> None:
        self.release()

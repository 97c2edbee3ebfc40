"""The machine a benchmark runs on: the line every benchmark prints first, and the stamp it records.

Figures from different machines differ by up to 3x for this pure-Python code, so each recorded
figure names the processor, the load and the code it was measured with.
"""

from __future__ import annotations

import os
import platform
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: recorded figures and the table made of them do not make the code "modified"
RECORDS = ("bench/results", "bench/README.md")


def cpu_model() -> str:
    """The processor's model name (Linux ``/proc/cpuinfo``), else what :mod:`platform` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown processor"


def utc_now() -> str:
    """``2026-12-17 11:24 UTC``."""
    return time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())


def git_commit(root: Path = ROOT) -> str:
    """Short commit of the checkout, ``+modified`` when tracked files other than the RECORDS differ."""
    def git(*args: str) -> str:
        done = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=30)
        if done.returncode != 0:
            raise OSError(done.stderr.strip())
        return done.stdout.strip()

    try:
        commit = git("rev-parse", "--short=7", "HEAD")
        excluded = [f":(exclude){path}" for path in RECORDS]
        changes = git("status", "--porcelain", "--untracked-files=no", "--", ".", *excluded)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return f"{commit}+modified" if changes else commit


def stamp() -> dict[str, object]:
    """What a recorded result says about where and when it was measured."""
    return {
        "architecture": platform.machine(),
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "load_average": [round(x, 2) for x in os.getloadavg()],
        "python": platform.python_version(),
        "commit": git_commit(),
        "date": utc_now(),
    }


def describe() -> str:
    """``machine: x86_64 (AMD EPYC), 2 cores, load average 0.4 0.8 1.0, 2026-12-17 11:24 UTC``."""
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    return (f"machine: {platform.machine()} ({cpu_model()}), {os.cpu_count()} cores, load average {load}, "
            f"{utc_now()}")

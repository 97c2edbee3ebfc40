"""The machine line every benchmark prints first: architecture, processor, cores, load, time (UTC).

Figures from different machines differ by up to 3x for this pure-Python code (bench/README.md),
so each recorded figure names the processor it was measured on.
"""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path


def cpu_model() -> str:
    """The processor's model name (Linux ``/proc/cpuinfo``), else what :mod:`platform` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown processor"


def describe() -> str:
    """``machine: x86_64 (AMD EPYC), 2 cores, load average 0.4 0.8 1.0, 2026-12-17 11:24 UTC``."""
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    return (f"machine: {platform.machine()} ({cpu_model()}), {os.cpu_count()} cores, load average {load}, "
            f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")

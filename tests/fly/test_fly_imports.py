"""Flying imports no unit package: the FMUs running in the process must find their own bundled copies."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PROBE = """
import sys
sys.path[:] = [p for p in sys.path if "fmus" not in p]
import upset.cli, upset.fly.loop, upset.fly.server, upset.fly.packets, upset.fly.aircraft_state
units = sorted(m for m in sys.modules if m.startswith("upset_"))
print(",".join(units))
"""


def test_the_flying_modules_import_no_unit_package():
    done = subprocess.run([sys.executable, "-c", PROBE], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == ""

"""An FMU instantiated in a process that imported the unit's package from the source tree runs its
own bundled copy (compiled where the build compiled it), and the process keeps its source copy."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from upset.build import COMPILED, built_core

PROBE = """
import gc, json, sys, types
sys.path[:0] = [sys.argv[2] + "/fmus/controls", sys.argv[2] + "/fmus/common"]
import upset_controls.fcs                      # the host's copy, from the source tree
from master.interface import read_interface
from master.instances import new_instance
slave = new_instance("probe", read_interface(sys.argv[1]), logging_on=False)
copies = sorted({m.__file__ for m in gc.get_objects()
                 if isinstance(m, types.ModuleType) and m.__name__ == "upset_controls.fcs"})
print(json.dumps({"host": sys.modules["upset_controls.fcs"].__file__, "copies": copies}))
"""


def test_an_fmu_runs_its_own_copy_of_a_package_the_host_imported_from_source(built_fmus):
    fmu = built_fmus["controls"]
    source = Path(__file__).resolve().parents[2]
    done = subprocess.run([sys.executable, "-c", PROBE, str(fmu), str(source)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout.strip().splitlines()[-1])
    assert "/fmus/controls/upset_controls/fcs.py" in found["host"]      # the host's import is unchanged
    bundled = [f for f in found["copies"] if "/resources/upset_controls/" in f]
    assert len(bundled) == 1, found
    compiled = built_core("controls", fmu.parents[1])["core"] == COMPILED
    assert bundled[0].endswith(".so") == compiled

"""An FMU instantiated in a process that imported the unit's package from the source tree runs its
own bundled copy (compiled where the build compiled it), and the process keeps its source copy.
The units of one build bundle the shared package under one name made from its files, and one
process running them all imports it once."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from upset.build import COMMON_NAME, COMPILED, built_core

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


SHARED_PROBE = """
import gc, json, sys, types
from master.interface import read_interface
from master.instances import new_instance
slaves = [new_instance(f"unit{k}", read_interface(path), logging_on=False, engine=sys.argv[1])
          for k, path in enumerate(sys.argv[2:])]
copies = sorted({m.__file__ for m in gc.get_objects()
                 if isinstance(m, types.ModuleType) and m.__name__.endswith(".facade")})
print(json.dumps(copies))
"""


def _bundled_top_level_packages(fmu: Path) -> set[str]:
    with zipfile.ZipFile(fmu) as archive:
        return {name.split("/")[1] for name in archive.namelist()
                if name.startswith("resources/") and name.count("/") >= 2}


def test_every_unit_bundles_the_shared_package_under_one_name_made_from_its_files(built_fmus):
    names = {unit: [p for p in _bundled_top_level_packages(fmu) if COMMON_NAME.fullmatch(p)]
             for unit, fmu in built_fmus.items()}
    assert all(len(found) == 1 for found in names.values()), names
    assert len({found[0] for found in names.values()}) == 1, names
    assert next(iter(names.values()))[0] != "upset_common"   # never the bare source-tree name


@pytest.mark.parametrize("engine", ["in_process", "fmi"])
def test_one_process_running_every_unit_imports_the_shared_facade_once(built_fmus, engine):
    done = subprocess.run([sys.executable, "-c", SHARED_PROBE, engine, *map(str, built_fmus.values())],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    copies = json.loads(done.stdout.strip().splitlines()[-1])
    assert len(copies) == 1, copies
    assert COMMON_NAME.fullmatch(Path(copies[0]).parent.name), copies


REMOVED_PROBE = """
import sys
from fmpy import simulate_fmu
for path in sys.argv[1:]:   # each extracted into a temporary folder, deleted after its run
    result = simulate_fmu(path, stop_time=0.05, step_size=0.01, output_interval=0.01)
    print(path, len(result))
"""


def test_a_unit_runs_after_another_units_extracted_folder_was_removed(built_fmus):
    # fmpy.simulate_fmu removes each FMU's temporary folder after its run; the next unit of the
    # build shares the shared package the first imported from there, so it must need nothing
    # more from that folder.
    order = [built_fmus[unit] for unit in ("atmosphere", "eom", "aero", "mda")]
    done = subprocess.run([sys.executable, "-c", REMOVED_PROBE, *map(str, order)], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    assert [line.split()[-1] for line in done.stdout.strip().splitlines()] == ["6"] * len(order)

"""Extracted FMUs live in one per-user cache folder per FMU content, shared by processes and
renamed into place when complete: a crashed process leaves no temporary folder behind."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FMU = ROOT / "build" / "fmus" / "Pilot.fmu"

SCRIPT = """
import os, sys
sys.path.insert(0, {root!r})
from pathlib import Path
from master.instances import extract_once
print(extract_once(Path(sys.argv[1])), flush=True)
os._exit(9)  # a crash: no exit handler runs
"""


def _extract_in_a_crashing_process(fmu: Path, cache: Path, temp: Path) -> Path:
    env = {**os.environ, "FMI_MASTER_FMU_CACHE": str(cache), "TMPDIR": str(temp)}
    done = subprocess.run([sys.executable, "-c", SCRIPT.format(root=str(ROOT)), str(fmu)], env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 9, done.stderr[-2000:]
    return Path(done.stdout.strip())


@pytest.mark.usefixtures("built_fmus")
def test_extracted_fmus_are_shared_by_processes_and_a_crash_leaves_no_temporary_folder(tmp_path):
    cache, temp = tmp_path / "cache", tmp_path / "temp"
    temp.mkdir()
    first = _extract_in_a_crashing_process(FMU, cache, temp)
    copy = tmp_path / "elsewhere" / FMU.name
    copy.parent.mkdir()
    shutil.copy2(FMU, copy)
    second = _extract_in_a_crashing_process(copy, cache, temp)  # same content, another path: same folder
    assert first == second and first.parent == cache
    assert (first / "modelDescription.xml").is_file()
    assert [p.name for p in cache.iterdir()] == [first.name]  # no scratch folder left
    assert list(temp.iterdir()) == []  # nothing in the temporary folder to clean up

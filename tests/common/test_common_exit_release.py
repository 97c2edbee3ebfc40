"""A unit's FMU empties pythonfmu 0.7's interpreter state of its own library at a Python host's exit.

Without it, pythonfmu's exit-time finalizer (``finalizePythonInterpreter``, from the library
destructor) releases a state the C++ static destructor already freed: valgrind shows the read of
freed memory for any unit under any Python host, and glibc sometimes aborts the host after its
work is done. The hosts here are plain fmpy scripts that import nothing of this project.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys

import pytest

from upset_common import exit_release

#: a plain fmpy host: it runs the unit, deletes the unit's extraction and exits
FMPY_HOST = """
import sys
from fmpy import simulate_fmu
result = simulate_fmu(sys.argv[1], stop_time=0.03, step_size=0.01, output_interval=0.01)
print(len(result))
"""
#: the same host, reporting what the unit registered and released before the exit hooks run
FMPY_HOST_REPORT = FMPY_HOST + """
import json
release = next(m for n, m in sys.modules.items() if n.endswith(".exit_release"))
found = {"rows": len(result), "libraries": release._libraries, "released": release.release_states()}
print(json.dumps(found))
"""


def test_a_python_host_started_the_interpreter_of_the_tests():
    assert exit_release.host_started_python()


def test_the_binaries_beside_a_resources_folder_are_found_by_platform(tmp_path):
    for platform, name in (("linux64", "Unit.so"), ("darwin64", "Unit.dylib"), ("win64", "Unit.dll")):
        (tmp_path / "binaries" / platform).mkdir(parents=True)
        (tmp_path / "binaries" / platform / name).write_bytes(b"")
    (tmp_path / "resources").mkdir()
    found = exit_release.fmu_binaries(tmp_path / "resources")
    assert found == [str(tmp_path / "binaries" / "linux64" / "Unit.so"),
                     str(tmp_path / "binaries" / "darwin64" / "Unit.dylib")]


def test_a_library_that_is_not_loaded_is_not_released(tmp_path, monkeypatch):
    gone = exit_release.LibraryFile(str(tmp_path / "binaries" / "linux64" / "Gone.so"), 0, 0)
    monkeypatch.setattr(exit_release, "_libraries", [gone])
    assert exit_release.release_states() == 0


def test_a_unit_without_a_resources_folder_registers_nothing(monkeypatch):
    monkeypatch.setattr(exit_release, "_libraries", [])
    monkeypatch.setattr(exit_release, "_seen_resources", set())
    exit_release.release_at_exit(None)
    assert exit_release._libraries == []


def test_the_unit_finds_its_library_after_the_host_removed_its_folder(built_fmus):
    done = subprocess.run([sys.executable, "-c", FMPY_HOST_REPORT, str(built_fmus["atmosphere"])],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    found = json.loads(done.stdout.splitlines()[-1])
    assert found["rows"] == 4
    assert [path.rsplit("/", 3)[-3:] for path, _device, _inode in found["libraries"]] == [
        ["binaries", "linux64", "Atmosphere.so"]]
    assert found["released"] == 1


def _errors_in(valgrind_log: str, function: str) -> list[str]:
    """The valgrind error records of ``valgrind_log`` whose stack names ``function``."""
    lines = [re.sub(r"^==\d+== ?", "", line) for line in valgrind_log.splitlines()]
    records = "\n".join(lines).split("\n\n")
    return [record for record in records if record.lstrip().startswith("Invalid") and function in record]


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")
def test_a_python_host_exits_without_touching_freed_memory_in_pythonfmus_finalizer(built_fmus, tmp_path):
    log = tmp_path / "valgrind.log"
    done = subprocess.run(["valgrind", "--error-limit=no", "--num-callers=12", f"--log-file={log}",
                           sys.executable, "-c", FMPY_HOST, str(built_fmus["atmosphere"])],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["4"]
    report = log.read_text()
    assert "ERROR SUMMARY" in report                       # valgrind ran the host to its end
    for function in ("finalizePythonInterpreter", "onLibraryUnload"):
        assert _errors_in(report, function) == [], function

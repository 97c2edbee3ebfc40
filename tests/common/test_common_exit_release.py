"""A unit's FMU empties pythonfmu 0.7's interpreter state of its own library at its host's exit.

Without it, pythonfmu's exit-time finalizer (``finalizePythonInterpreter``, from the library
destructor) releases a state the C++ static destructor already freed: valgrind shows the read of
freed memory for any unit under any host, and glibc sometimes aborts the host after its work is
done. The hosts here are a plain fmpy script that imports nothing of this project and a C
program that does not release the state itself.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from native_host import build_host, libpython, python_environment

from master.interface import read_interface
from upset_common import exit_release

#: a plain fmpy host: it runs the unit, deletes the unit's extraction and exits
FMPY_HOST = """
import sys
from fmpy import simulate_fmu
result = simulate_fmu(sys.argv[1], stop_time=0.03, step_size=0.01, output_interval=0.01)
print(len(result))
"""
#: the same host, reporting what the unit registered
FMPY_HOST_REPORT = FMPY_HOST + """
import json
release = next(m for n, m in sys.modules.items() if n.endswith(".exit_release"))
print(json.dumps(release._registered))
"""
VALGRIND = shutil.which("valgrind")


def test_the_binaries_beside_a_resources_folder_are_found_by_platform(tmp_path):
    for platform, name in (("linux64", "Unit.so"), ("darwin64", "Unit.dylib"), ("win64", "Unit.dll")):
        (tmp_path / "binaries" / platform).mkdir(parents=True)
        (tmp_path / "binaries" / platform / name).write_bytes(b"")
    (tmp_path / "resources").mkdir()
    found = exit_release.fmu_binaries(tmp_path / "resources")
    assert found == [str(tmp_path / "binaries" / "linux64" / "Unit.so"),
                     str(tmp_path / "binaries" / "darwin64" / "Unit.dylib")]


def test_a_unit_whose_binary_is_not_loaded_registers_nothing(built_fmus, tmp_path):
    # as under the in-process engine: the extraction is there, its binary never loaded
    with zipfile.ZipFile(built_fmus["controls"]) as archive:
        archive.extractall(tmp_path)
    assert exit_release.loaded_library(exit_release.fmu_binaries(tmp_path / "resources")[0]) is None
    assert exit_release.release_at_exit(tmp_path / "resources") == []
    assert exit_release.release_at_exit(None) == []


def test_a_python_host_registers_the_release_of_the_units_library(built_fmus):
    done = subprocess.run([sys.executable, "-c", FMPY_HOST_REPORT, str(built_fmus["atmosphere"])],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    registered = json.loads(done.stdout.splitlines()[-1])
    assert [path.rsplit("/", 3)[-3:] for path in registered] == [["binaries", "linux64", "Atmosphere.so"]]


def _errors_in(valgrind_log: str, function: str) -> list[str]:
    """The valgrind error records of ``valgrind_log`` whose stack names ``function``."""
    lines = [re.sub(r"^==\d+== ?", "", line) for line in valgrind_log.splitlines()]
    records = "\n".join(lines).split("\n\n")
    return [record for record in records if record.lstrip().startswith("Invalid") and function in record]


def _assert_no_release_of_freed_memory(log: Path) -> None:
    report = log.read_text()
    assert "ERROR SUMMARY" in report                       # valgrind ran the host to its end
    for function in ("finalizePythonInterpreter", "onLibraryUnload"):
        assert _errors_in(report, function) == [], function


@pytest.mark.skipif(VALGRIND is None, reason="valgrind is not installed")
def test_a_python_host_exits_without_touching_freed_memory_in_pythonfmus_finalizer(built_fmus, tmp_path):
    log = tmp_path / "valgrind.log"
    done = subprocess.run([VALGRIND, "--error-limit=no", "--num-callers=12", f"--log-file={log}",
                           sys.executable, "-c", FMPY_HOST, str(built_fmus["atmosphere"])],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["4"]
    _assert_no_release_of_freed_memory(log)


@pytest.mark.skipif(VALGRIND is None or not libpython().exists(),
                    reason="valgrind or a shared libpython is missing")
def test_a_c_host_that_does_not_release_the_state_exits_without_touching_freed_memory(built_fmus,
                                                                                     tmp_path):
    host = build_host(tmp_path)
    fmu = built_fmus["atmosphere"]
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(tmp_path / "fmu")
    info = read_interface(fmu)
    binary = tmp_path / "fmu" / "binaries" / "linux64" / f"{info.model_identifier}.so"
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON") and k != "LD_PRELOAD"}
    env.update(python_environment())
    log = tmp_path / "valgrind.log"
    done = subprocess.run([VALGRIND, "--error-limit=no", "--num-callers=12", f"--log-file={log}",
                           str(host), str(binary), (tmp_path / "fmu" / "resources").as_uri(), info.guid,
                           "atmosphere", str(info.variables["rho"].value_reference), "3", "0.01",
                           "leave-the-state"], capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert len(done.stdout.split()) == 3
    _assert_no_release_of_freed_memory(log)

"""A non-Python FMI host (a C program) loading a pythonfmu FMU: what fails and what it takes.

pythonfmu's binary does not link libpython (it has undefined ``Py*`` symbols and no NEEDED
entry), so a plain host's ``dlopen`` fails; with libpython preloaded (``LD_PRELOAD``) and the
Python home and packages on the environment it runs and gives the analytic result.
"""

from __future__ import annotations

import math
import os
import subprocess
import zipfile

import pytest
from native_host import build_host, libpython, python_environment

from master.interface import read_interface


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    if not libpython().exists():
        pytest.skip(f"no shared libpython at {libpython()}")
    return build_host(tmp_path_factory.mktemp("host"))


def _run(host, fmu, tmp_path, env_extra, variable="y"):
    unzip = tmp_path / "fmu"
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(unzip)
    info = read_interface(fmu)
    vr = info.variables[variable].value_reference
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON") and k != "LD_PRELOAD"}
    env.update(env_extra)
    binary = unzip / "binaries" / "linux64" / f"{info.model_identifier}.so"
    return subprocess.run([str(host), str(binary), (unzip / "resources").as_uri(), info.guid, "src",
                           str(vr), "10", "0.1"], capture_output=True, text=True, env=env, timeout=60)


def test_plain_host_cannot_load_pythonfmu_binary(host, test_fmus, tmp_path):
    result = _run(host, test_fmus["tsource"], tmp_path, {})
    assert result.returncode == 4
    assert "undefined symbol: _Py" in result.stderr or "undefined symbol: Py" in result.stderr


def test_host_with_libpython_preloaded_runs_the_fmu(host, test_fmus, tmp_path):
    result = _run(host, test_fmus["tsource"], tmp_path, python_environment())
    assert result.returncode == 0, result.stderr
    values = [float(v) for v in result.stdout.split()]
    assert values == pytest.approx([2.0 * math.sin(3.0 * 0.1 * (k + 1)) for k in range(10)], abs=1e-14)


def test_host_with_libpython_preloaded_runs_a_unit_of_the_project_and_exits_cleanly(host, built_fmus,
                                                                                   tmp_path):
    # pythonfmu starts the interpreter here; the host releases the state after freeing the
    # instance, and the unit's own exit handler (upset_common.exit_release) then finds it empty
    result = _run(host, built_fmus["atmosphere"], tmp_path, python_environment(), variable="rho")
    assert result.returncode == 0, result.stderr
    height = 300.0                                    # the default pos_down, above a field at 0 m
    temperature = 288.15 - 0.0065 * height            # ISA troposphere
    pressure = 101325.0 * (temperature / 288.15) ** (9.80665 / (0.0065 * 287.05287))
    assert [float(v) for v in result.stdout.split()] == pytest.approx(
        [pressure / (287.05287 * temperature)] * 10, rel=1e-5)

"""What Aero.fmu bundles: the run-time core and its databases, no importer, table builder or figure code."""

from __future__ import annotations

import ast
import zipfile
from pathlib import Path

import pytest

from upset.build import default_data_dir

FMUS_AERO = Path(__file__).resolve().parents[2] / "fmus" / "aero"
pytestmark = pytest.mark.skipif(not (default_data_dir() / "gtm" / "T2_polynomial_aerodatabase.mat").is_file(),
                                reason="T2 source data not found")
#: Modules of the offline build (fmus/aero/upset_aero_build): none may be bundled.
OFFLINE_MODULES = {p.stem for p in (FMUS_AERO / "upset_aero_build").glob("*.py")} - {"__init__"}


@pytest.fixture(scope="module")
def fmu_file(build_fmu) -> Path:
    return build_fmu("aero")


@pytest.fixture(scope="module")
def resources(fmu_file) -> list[str]:
    with zipfile.ZipFile(fmu_file) as fmu:
        return [name.removeprefix("resources/") for name in fmu.namelist() if name.startswith("resources/")]


def test_offline_modules_exist_outside_the_core():
    expected = {"import_b747", "import_t2", "enhanced_tables", "extension_grids", "figures", "bundle"}
    assert expected <= OFFLINE_MODULES
    core = {p.stem for p in (FMUS_AERO / "upset_aero").glob("*.py")}
    assert not core & OFFLINE_MODULES


def test_no_importer_or_figure_module_is_bundled(resources):
    python = [name for name in resources if name.endswith(".py")]
    assert python, "no Python module bundled"
    assert not any(name.startswith("upset_aero_build/") for name in resources)
    bundled = {Path(name).stem for name in python}
    assert not bundled & OFFLINE_MODULES, sorted(bundled & OFFLINE_MODULES)


def test_bundled_core_is_the_run_time_package(resources):
    core = {Path(name).stem for name in resources if name.startswith("upset_aero/") and name.endswith(".py")}
    assert core == {p.stem for p in (FMUS_AERO / "upset_aero").glob("*.py")}
    assert {"aero/t2.npz", "aero/b747_d6_30643.npz", "aero/enhanced_b747.npz"} <= set(resources)


def imported_modules(source: str) -> set[str]:
    """Top-level names of every module a Python source imports (absolute imports)."""
    names = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def test_bundled_modules_import_no_offline_code(fmu_file, resources):
    """No bundled aero module imports the offline package (it is absent where only the FMU is)."""
    with zipfile.ZipFile(fmu_file) as fmu:
        for name in resources:
            if name.endswith(".py") and name.startswith(("upset_aero/", "upset_aero_fmu")):
                source = fmu.read(f"resources/{name}").decode()
                assert "upset_aero_build" not in imported_modules(source), name

"""The two builds of one unit that a compiled-vs-pure test compares, and the probe that runs them.

A unit's ``tests/<unit>/test_<unit>_compiled.py`` builds its FMU pure (``UPSET_COMPILE=0``) beside
the compiled one of the ``built_fmus`` fixture, runs one input sequence through both in a fresh
interpreter each (two builds of one unit share module names) and compares every output.
"""

from __future__ import annotations

import importlib
import json
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from upset.build import (
    COMPILE_ENV,
    COMPILED,
    PURE_PYTHON,
    UnitSource,
    build_unit,
    built_core,
    compile_unavailable,
)

PROJECT_ROOT = Path(__file__).resolve().parents[1]


def compiled_unit_fmu(built_fmus: dict[str, Path], unit: str) -> Path:
    """The compiled FMU of ``unit`` from the session build (skips where nothing is compiled)."""
    blocker = compile_unavailable()
    if blocker:
        pytest.skip(f"nothing is compiled here: {blocker}")
    assert built_core(unit, built_fmus[unit].parents[1])["core"] == COMPILED
    return built_fmus[unit]


def pure_unit_fmu(tmp_path_factory: pytest.TempPathFactory, unit: str) -> Path:
    """``unit`` built pure-Python into a fresh folder."""
    folder = tmp_path_factory.mktemp(f"pure_{unit}")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(COMPILE_ENV, "0")
        fmu = build_unit(UnitSource(unit, PROJECT_ROOT / "fmus" / unit), folder)
    assert built_core(unit, folder)["core"] == PURE_PYTHON
    return fmu


def missing_extension_modules(fmu: Path, unit: str) -> list[str]:
    """The hot modules of ``unit`` (its build hook's ``HOT_MODULES``) that the FMU lacks as an
    extension module or as the ``.py`` fallback beside it."""
    modules = importlib.import_module(f"upset_{unit}_build.compile_core").HOT_MODULES
    with zipfile.ZipFile(fmu) as archive:
        names = archive.namelist()
    missing = []
    for module in modules:
        prefix = f"resources/upset_{unit}/{module}."
        if not any(n.startswith(prefix) and n.endswith(".so") for n in names):
            missing.append(f"{module} (extension module)")
        if f"resources/upset_{unit}/{module}.py" not in names:
            missing.append(f"{module}.py (fallback)")
    return missing


def run_probe(script: str, *arguments: str) -> dict:
    """Run ``script`` (``python -c``) with ``arguments``; its last stdout line, read as JSON."""
    done = subprocess.run([sys.executable, "-c", script, *arguments],
                          capture_output=True, text=True, timeout=300, cwd=PROJECT_ROOT)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.splitlines()[-1])

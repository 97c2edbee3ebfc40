"""Shared fixtures: FMUs are built once per source version into build/ and reused."""

from __future__ import annotations

from pathlib import Path

import pytest

from upset.build import DEFAULT_BUILD_DIR, UnitSource, build_unit, fmu_path  # noqa: F401

PROJECT_ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def build_fmu():
    """Return a function ``build_fmu(unit_name) -> Path`` that builds (if changed) and returns the FMU."""
    cache: dict[str, Path] = {}

    def _build(name: str) -> Path:
        if name not in cache:
            unit = UnitSource(name, PROJECT_ROOT / "fmus" / name)
            cache[name] = build_unit(unit, DEFAULT_BUILD_DIR)
        return cache[name]

    return _build


DEFAULT_UNITS = ("atmosphere", "eom", "aero", "propulsion", "controls", "mda", "pilot")


@pytest.fixture(scope="session")
def built_fmus(build_fmu) -> dict[str, Path]:
    """Every unit FMU of the default system built into build/fmus (only what changed)."""
    return {unit: build_fmu(unit) for unit in DEFAULT_UNITS}

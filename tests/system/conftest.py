"""Fixtures of the whole-system tests: every unit FMU of the default system, built from source."""

from __future__ import annotations

from pathlib import Path

import pytest

from upset.system_file import DEFAULT_SSD

UNITS = ("atmosphere", "eom", "aero", "propulsion", "controls", "mda", "pilot")


@pytest.fixture(scope="session")
def default_ssd(build_fmu) -> Path:
    """The default system file, with every FMU it names built (only what changed)."""
    for unit in UNITS:
        build_fmu(unit)
    return DEFAULT_SSD

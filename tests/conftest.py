"""Shared fixtures: FMUs are built once per source version into build/ and reused.

The suite runs on several processes (pytest-xdist, ``./test.sh``) or on one (plain ``pytest``): the
build of the shared FMUs takes an exclusive lock of the build folder (``build/.build.lock``), so
one process builds while the others wait and then find every FMU up to date. Under
``--dist loadgroup`` the tests of a file with module- or class-scoped fixtures run on one worker
(those fixtures, e.g. a flown scenario, are made once), and the tests of :data:`WALL_CLOCK_FILES`
run on one worker, one after another.
"""

from __future__ import annotations

import contextlib
import fcntl
import zipfile
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from upset.build import DEFAULT_BUILD_DIR, UnitSource, build_unit, fmu_path  # noqa: F401

PROJECT_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_UNITS = ("atmosphere", "eom", "aero", "propulsion", "controls", "mda", "pilot")
#: The test files that time the wall clock, pace a run in real time, drive a browser or start worker
#: processes of their own: under pytest-xdist they form one group (one worker runs them one after
#: another, so two of them never compete for the cores at once).
WALL_CLOCK_FILES = (
    "tests/analysis/test_analysis_report_browser.py",
    "tests/campaign/test_campaign_backends.py",
    "tests/campaign/test_campaign_dask_tls.py",
    "tests/campaign/test_campaign_interrupt.py",
    "tests/campaign/test_campaign_log_bytes.py",
    "tests/campaign/test_campaign_real.py",
    "tests/fly/test_fly_cockpit.py",
    "tests/fly/test_fly_log.py",
    "tests/fly/test_fly_pacing.py",
    "tests/fly/test_fly_session.py",
    "tests/master/test_master_exit.py",
    "tests/upset/test_upset_run_files.py",
)
WALL_CLOCK_GROUP = "wall_clock"
#: Fixture scopes whose value is shared by the tests of one file.
_FILE_SCOPES = ("module", "class", "package")


@contextlib.contextmanager
def build_folder_lock(build_dir: Path = DEFAULT_BUILD_DIR) -> Iterator[None]:
    """Hold the exclusive lock of ``build_dir`` (``.build.lock`` in it) across processes."""
    build_dir.mkdir(parents=True, exist_ok=True)
    with open(build_dir / ".build.lock", "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _build_default_units() -> dict[str, Path]:
    """Every unit FMU of the default system built into build/fmus (only what changed), under the lock:
    a worker never reads an FMU, its data or build/fmus/cores.json while another one writes them."""
    with build_folder_lock():
        return {name: build_unit(UnitSource(name, PROJECT_ROOT / "fmus" / name), DEFAULT_BUILD_DIR)
                for name in DEFAULT_UNITS}


@pytest.fixture(scope="session")
def build_fmu():
    """Return a function ``build_fmu(unit_name) -> Path`` that returns a unit's FMU; its first call
    builds every default unit (if changed) under the build folder's lock."""
    cache: dict[str, Path] = {}

    def _build(name: str) -> Path:
        if not cache:
            cache.update(_build_default_units())
        return cache[name]

    return _build


@pytest.fixture(scope="session")
def built_fmus(build_fmu) -> dict[str, Path]:
    """Every unit FMU of the default system built into build/fmus (only what changed)."""
    return {unit: build_fmu(unit) for unit in DEFAULT_UNITS}


def _shares_file_fixtures(item: pytest.Item) -> bool:
    """True when the test uses a fixture made once per module, class or package."""
    definitions = getattr(getattr(item, "_fixtureinfo", None), "name2fixturedefs", {})
    return any(d.scope in _FILE_SCOPES for defs in definitions.values() for d in defs)


def _xdist_group(item: pytest.Item) -> str | None:
    """The xdist group of a test that names none itself: :data:`WALL_CLOCK_GROUP` for the tests of
    :data:`WALL_CLOCK_FILES`, its file for a test sharing a file-scoped fixture, else None."""
    path = Path(item.path).relative_to(PROJECT_ROOT).as_posix()
    if path in WALL_CLOCK_FILES:
        return WALL_CLOCK_GROUP
    return path if _shares_file_fixtures(item) else None


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Under pytest-xdist, put each test into its group (:func:`_xdist_group`): ``--dist loadgroup``
    runs a group's tests on one worker and schedules every other test on its own."""
    if not config.pluginmanager.hasplugin("xdist"):
        return
    missing = [name for name in WALL_CLOCK_FILES if not (PROJECT_ROOT / name).is_file()]
    if missing:
        raise pytest.UsageError(f"tests/conftest.py WALL_CLOCK_FILES names missing files: {missing}")
    for item in items:
        group = None if item.get_closest_marker("xdist_group") else _xdist_group(item)
        if group is not None:
            item.add_marker(pytest.mark.xdist_group(group))


def _renamed_fmu(source: Path, target: Path, renames: dict[str, str]) -> Path:
    """A copy of an FMU whose modelDescription calls some variables by other names (same value
    references), as a third-party unit with its own naming would."""
    with zipfile.ZipFile(source) as old, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as new:
        for item in old.infolist():
            data = old.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = data.decode("utf-8")
                for before, after in renames.items():
                    assert f'name="{before}"' in text, before
                    text = text.replace(f'name="{before}"', f'name="{after}"')
                data = text.encode("utf-8")
            new.writestr(item, data)
    return target


@pytest.fixture()
def renamed_fmu() -> Callable[[Path, Path, dict[str, str]], Path]:
    """``renamed_fmu(source, target, {old: new})``: a copy of an FMU with variables renamed."""
    return _renamed_fmu

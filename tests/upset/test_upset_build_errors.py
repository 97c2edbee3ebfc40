"""Missing, empty or truncated source data in ``upset build`` is one error naming the file."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from upset.build import FMUS_ROOT, BuildError, UnitSource, build_unit, default_data_dir

DATA = default_data_dir()
pytestmark = pytest.mark.skipif(DATA is None or not Path(DATA).is_dir(), reason="no source data folder")


def _damage(folder: Path, name: str, how: str) -> Path:
    path = folder / name
    if how == "missing":
        path.unlink()
    elif how == "empty":
        path.write_bytes(b"")
    else:
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    return path


@pytest.mark.parametrize(("name", "how"), [
    ("gtm/T2_polynomial_aerodatabase.mat", "missing"),
    ("gtm/T2_polynomial_aerodatabase.mat", "empty"),
    ("b747/raw/gijsrooy_747-400_D6-30643_tables.json", "truncated"),
])
def test_damaged_source_data_is_one_error_naming_the_file(tmp_path, name, how):
    data = tmp_path / "data"
    shutil.copytree(DATA, data)  # a scratch copy, damaged below (never committed)
    damaged = _damage(data, name, how)
    with pytest.raises(BuildError) as info:
        build_unit(UnitSource("aero", FMUS_ROOT / "aero"), tmp_path / "build", data)
    message = str(info.value)
    assert message.startswith("unit 'aero': cannot import source data file ")
    assert str(damaged) in message or damaged.name in message, message
    assert info.value.__cause__ is None and info.value.__suppress_context__

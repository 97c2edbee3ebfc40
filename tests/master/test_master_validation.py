"""Every FMU the project build makes passes fmpy's validation and has a complete modelDescription."""

from __future__ import annotations

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu
from master_test_units import ALL_UNITS

from master.interface import read_interface
from upset.build import build_unit


@pytest.mark.parametrize("unit", ALL_UNITS)
def test_built_test_units_validate(test_fmus, unit):
    assert validate_fmu(str(test_fmus[unit])) == []


def test_model_structure_declares_feedthrough(test_fmus):
    assert read_interface(test_fmus["tgain"]).feedthrough == {"y": ("u",)}
    assert read_interface(test_fmus["tlag"]).feedthrough == {"x": ()}
    md = read_model_description(str(test_fmus["tsource"]))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert sorted(u.variable.name for u in md.initialUnknowns) == sorted(outputs)
    positive = next(v for v in md.modelVariables if v.name == "positive")
    assert positive.variability == "discrete"
    omega = next(v for v in md.modelVariables if v.name == "omega")
    assert (omega.unit, omega.displayUnit) == ("rad/s", "deg/s")


def test_rebuild_only_when_sources_change(test_fmus, tmp_path):
    from master_test_units import write_unit

    unit = write_unit("tgain", tmp_path / "src")
    first = build_unit(unit, tmp_path / "build")
    stamp = first.stat().st_mtime_ns
    guid = read_interface(first).guid
    assert build_unit(unit, tmp_path / "build").stat().st_mtime_ns == stamp  # unchanged: skipped
    assert build_unit(unit, tmp_path / "build", force=True).stat().st_mtime_ns != stamp
    assert read_interface(first).guid == guid  # same sources -> same GUID
    script = unit.script
    script.write_text(script.read_text() + "\n# changed\n")
    changed = build_unit(unit, tmp_path / "build")
    assert read_interface(changed).guid != guid

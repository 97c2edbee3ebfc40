"""What every built FMU declares and ships: units on every Real (dimensionless ones "1"), a
documentation page with a License section that the modelDescription's license attribute names,
and binaries only for the platform the suite tests (linux64)."""

from __future__ import annotations

import zipfile

import pytest
from fmpy import read_model_description

UNITS = ("aero", "atmosphere", "controls", "eom", "mda", "pilot", "propulsion")


@pytest.mark.parametrize("unit", UNITS)
def test_every_real_declares_a_unit_and_dimensionless_is_1(build_fmu, unit):
    model = read_model_description(str(build_fmu(unit)))
    reals = [v for v in model.modelVariables if v.type == "Real"]
    missing = [v.name for v in reals if not v.unit]
    assert not missing, f"{unit}: Reals without a unit: {missing}"
    definitions = {u.name: u for u in model.unitDefinitions}
    assert {v.unit for v in reals} <= set(definitions)
    if any(v.unit == "1" for v in reals):
        base = definitions["1"].baseUnit
        assert base is not None
        assert all(getattr(base, name) == 0 for name in ("kg", "m", "s", "A", "K", "mol", "cd", "rad"))


@pytest.mark.parametrize("unit", UNITS)
def test_the_fmu_ships_its_documentation_and_names_it_as_license(build_fmu, unit):
    path = build_fmu(unit)
    with zipfile.ZipFile(path) as fmu:
        names = fmu.namelist()
        page = fmu.read("documentation/index.html").decode()
        description = fmu.read("modelDescription.xml").decode()
    assert '<h2 id="license">License</h2>' in page
    assert 'license="see documentation/index.html in this FMU (section License)"' in description
    platforms = {name.split("/")[1] for name in names if name.startswith("binaries/") and name.count("/") > 1}
    assert platforms == {"linux64"}

"""The aero core's state read once per evaluation (``StateValues``) and the facade's outputs taken
from the result buffer (``AeroModel.output_list``): the same values as the state and the buffer,
the same errors, uncompiled and compiled (the last test runs this file again in a fresh process
on the core ``upset build`` compiled). The evaluations through them are held to the recorded
outputs bit for bit by tests/aero/test_aero_replay.py."""

from __future__ import annotations

import dataclasses
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from test_aero_replay import compiled_core  # noqa: F401 (the fixture)

from upset.build import default_data_dir
from upset_aero.model import AeroModel
from upset_aero.state import AeroState, StateValues, values_of
from upset_aero_fmu import OUTPUT_NAMES, SPOILERS, STATE_INPUTS

DATA_DIR = default_data_dir()
have_data = (DATA_DIR / "gtm" / "T2_polynomial_aerodatabase.mat").is_file()
R = math.radians
STATE = AeroState(alpha=R(12.0), beta=R(-3.0), V_tas=95.0, p=0.05, q=-0.02, r=0.01, alpha_dot=0.03,
                  beta_dot=-0.01, rho=1.1, mach=95.0 / 338.0, altitude=250.0, nz=1.2, elevator=R(-4.0),
                  stabilizer=R(-1.0), aileron_left_inboard=R(3.0), aileron_left_outboard=R(2.0),
                  aileron_right_inboard=R(-3.0), aileron_right_outboard=R(-2.0),
                  spoilers=tuple(R(float(i)) for i in range(12)), rudder=R(1.5), flaps=R(20.0), gear=1.0)


def fields_of(values) -> dict:
    return {f.name: getattr(values, f.name) for f in dataclasses.fields(AeroState)}


def test_state_values_hold_the_fields_of_the_state():
    assert fields_of(StateValues().fill(STATE)) == dataclasses.asdict(STATE)
    assert StateValues().fill(STATE).as_state() == STATE


def test_state_values_from_the_inputs_form_mach_and_spoilers():
    inputs = {name: getattr(STATE, name) for name in STATE_INPUTS}
    inputs["speed_of_sound"] = 338.0
    inputs.update(zip(SPOILERS, STATE.spoilers, strict=True))
    values = StateValues().fill_inputs(inputs, STATE.spoilers)
    assert fields_of(values) == {**dataclasses.asdict(STATE), "mach": 95.0 / 338.0}


@pytest.mark.parametrize(("field", "value", "message"), [
    ("rho", -1.0, "rho must be > 0"), ("gear", 2.0, "gear must be in \\[0, 1\\]"),
    ("nz", math.nan, "nz is not finite"), ("spoilers", (0.0,) * 11, "spoilers needs 12 panels")])
def test_state_values_fail_as_the_state_does(field, value, message):
    state = dataclasses.replace(STATE, **{field: value})
    with pytest.raises(ValueError, match=message):
        state.validate()
    with pytest.raises(ValueError, match=message):
        StateValues().fill(state).validate()
    inputs = {**fields_of(state), "speed_of_sound": 338.0}
    with pytest.raises(ValueError, match=message):
        StateValues().fill_inputs(inputs, state.spoilers).validate()   # no source state: its own


def test_values_of_a_state_values_is_itself():
    values = StateValues().fill(STATE)
    assert values_of(values, StateValues()) is values


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    if not have_data:
        pytest.skip(f"T2 source data not found under {DATA_DIR}")
    from upset_aero_build.bundle import prebuild

    return AeroModel("t2", prebuild(DATA_DIR, tmp_path_factory.mktemp("state_values"))[0])


def test_the_output_list_is_the_result_buffer_as_floats(model):
    res = model.evaluate(STATE)
    listed = model.output_list(len(OUTPUT_NAMES))
    assert type(listed) is list
    assert listed == res.values.tolist()[:len(OUTPUT_NAMES)]
    assert all(type(item) is float for item in listed)
    assert model.output_list(len(OUTPUT_NAMES)) is not listed          # a new list each call


@pytest.mark.parametrize("position", [0, 5, 6, 11, len(OUTPUT_NAMES) - 1])
def test_a_non_finite_value_gives_no_list_and_its_position(model, position):
    model.evaluate(STATE)
    model.result.values[position] = math.inf if position % 2 else math.nan
    assert model.output_list(len(OUTPUT_NAMES)) is None
    assert model.first_not_finite(len(OUTPUT_NAMES)) == position
    assert model.output_list(position) is not None                     # the values before it are


def test_more_outputs_than_values_is_an_error(model):
    with pytest.raises(ValueError, match="outputs asked of a result of"):
        model.output_list(len(OUTPUT_NAMES) + 200)


#: Set in the process that runs this file on the compiled core: the folder of that core.
ON_COMPILED = "UPSET_AERO_STATE_VALUES_ON"


def test_the_core_tested_is_the_one_asked_for():
    import upset_aero.model
    import upset_aero.state

    if os.environ.get(ON_COMPILED):
        assert Path(upset_aero.state.__file__).suffix == ".so"
        assert Path(upset_aero.model.__file__).suffix == ".so"
    else:
        assert Path(upset_aero.state.__file__).suffix == ".py"


@pytest.mark.skipif(bool(os.environ.get(ON_COMPILED)), reason="the run on the compiled core itself")
def test_the_compiled_core_passes_these_tests(compiled_core):  # noqa: F811 (the fixture)
    root = Path(__file__).resolve().parents[2]
    paths = [str(compiled_core), str(root), str(root / "fmus" / "common"), str(root / "fmus" / "aero")]
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o",
                          "pythonpath=" + " ".join(paths), "-o", "addopts=", __file__],
                         cwd=root, env={**os.environ, ON_COMPILED: str(compiled_core)},
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert " passed" in run.stdout and "failed" not in run.stdout

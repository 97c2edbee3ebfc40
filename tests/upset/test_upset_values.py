"""Values that are accepted but wrong are errors: a quantity of the wrong dimension for a unit
parameter, a seed outside int32's 31-bit range, a duration or step out of limits or not dividing,
and scenario or campaign names that are not file names."""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import pytest

from master.ssp import read_ssd
from upset.campaign import CampaignError, load_campaign
from upset.scenario import ScenarioError, load_scenario
from upset.scenario_run import ParameterUnitError, apply_values, check_parameter_units
from upset.targets import value_in_si

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "campaign"))
from campaign_cases import CAMPAIGN, write_case  # noqa: E402

SYSTEM = ROOT / "scenarios" / "systems" / "default.ssd"
needs_build = pytest.mark.usefixtures("built_fmus")


def _scenario_text(**head: str) -> str:
    fields = {"name": '"case"', "duration": '"10 s"', "step": '"0.01 s"', **head}
    return "[scenario]\n" + "".join(f"{k} = {v}\n" for k, v in fields.items())


def _issue(tmp_path: Path, text: str) -> str:
    (tmp_path / "systems").mkdir(exist_ok=True)
    (tmp_path / "systems" / "default.ssd").write_text("<ssd/>")
    path = tmp_path / "case.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    return str(info.value)


@needs_build
@pytest.mark.parametrize("text", ["1 kg", "3 ft"])
def test_a_parameter_quantity_of_the_wrong_dimension_names_the_parameter_and_both_units(text):
    system = read_ssd(SYSTEM)
    value = value_in_si(text, "pilot.reaction_delay")  # as --set pilot.reaction_delay=... gives it
    with pytest.raises(ParameterUnitError, match=rf"pilot\.reaction_delay = '{text}'.*declares "
                                                 r"reaction_delay in 's' \(a time\)"):
        check_parameter_units(system, {"pilot": {"reaction_delay": value}})
    check_parameter_units(system, {"pilot": {"reaction_delay": value_in_si("3 s", "pilot.reaction_delay")}})


@needs_build
def test_a_scenario_parameter_of_the_wrong_dimension_is_refused_before_the_run(tmp_path):
    scenario_file = tmp_path / "case.toml"
    parameters = '[parameters.pilot]\nreaction_delay = "1 kg"\n'
    scenario_file.write_text(_scenario_text(system=f'"{SYSTEM}"') + parameters)
    from upset.scenario_run import prepared_simulation

    with pytest.raises(ParameterUnitError, match=r"'1 kg': that is a mass.*'s' \(a time\)"):
        prepared_simulation(load_scenario(scenario_file))


@needs_build
def test_a_campaign_grid_value_of_the_wrong_dimension_is_refused(tmp_path):
    case = tmp_path / "case"
    write_case(case, CAMPAIGN.replace('["1 s", "2 s", "3 s"]', '["1 s", "2 kg"]'))
    (case / "system.ssd").write_text(SYSTEM.read_text().replace('source="../../build',
                                                                f'source="{ROOT}/build'))
    with pytest.raises(CampaignError, match=r"'2 kg' is a mass, but the FMU of 'pilot' declares "
                                            r"reaction_delay in 's'"):
        load_campaign(case / "campaign.toml")


@pytest.mark.parametrize("seed", [4294967297, 2**31, -1])
def test_a_seed_outside_31_bits_is_refused_with_the_value_quoted(tmp_path, seed):
    assert f"seed = {seed}" in _scenario_text(seed=str(seed))
    message = _issue(tmp_path, _scenario_text(seed=str(seed)))
    assert "scenario.seed" in message and str(seed) in message and "2147483647" in message


def test_a_seed_given_for_a_run_is_checked_and_quoted(tmp_path):
    (tmp_path / "systems").mkdir()
    (tmp_path / "systems" / "default.ssd").write_text("<ssd/>")
    path = tmp_path / "case.toml"
    path.write_text(_scenario_text())
    scenario = load_scenario(path)
    with pytest.raises(ScenarioError, match=r"seed 4294967297 is outside \[0, 2147483647\]"):
        apply_values(scenario, {}, 4294967297, None)
    with pytest.raises(ScenarioError, match="seed 4294967297"):
        apply_values(scenario, {"scenario.seed": 4294967297}, None, None)
    assert apply_values(scenario, {}, 2**31 - 1, None).seed == 2**31 - 1


@pytest.mark.parametrize(("head", "field", "limit"), [
    ({"duration": '"0 s"'}, "scenario.duration", "positive"),
    ({"duration": "1e-9"}, "scenario.step", "longer than the duration"),
    ({"duration": "1e12"}, "scenario.duration", "outside (0, 86400] s"),
    ({"duration": '"10 s"', "step": '"0.03 s"'}, "scenario.step", "does not divide the duration 10 s"),
    ({"duration": "1e-9", "step": "1e-10"}, "scenario.step", "below the smallest step 1e-06 s"),
], ids=["zero", "1e-9", "1e12", "not-dividing", "tiny-step"])
def test_a_duration_or_step_out_of_limits_is_an_error_with_the_limits(tmp_path, head, field, limit):
    message = _issue(tmp_path, _scenario_text(**head))
    assert field in message and limit in message


def test_a_run_duration_that_the_step_does_not_divide_is_refused(tmp_path):
    (tmp_path / "systems").mkdir()
    (tmp_path / "systems" / "default.ssd").write_text("<ssd/>")
    path = tmp_path / "case.toml"
    path.write_text(_scenario_text())
    with pytest.raises(ScenarioError, match="does not divide"):
        apply_values(load_scenario(path), {}, None, 10.005)


@pytest.mark.parametrize("name", ["..", ".", "", "a/b", "../x"])
def test_scenario_names_that_are_not_file_names_are_refused(tmp_path, name):
    message = _issue(tmp_path, _scenario_text(name=f'"{name}"'))
    assert "scenario.name" in message


@pytest.mark.parametrize("name", ["..", ".", "", "a/b", "  "])
def test_campaign_names_that_are_not_file_names_are_refused(tmp_path, name):
    text = textwrap.dedent(CAMPAIGN).replace('name = "fake"', f'name = "{name}"')
    case = write_case(tmp_path / "case", text)
    with pytest.raises(CampaignError, match="campaign.name"):
        load_campaign(case)

"""Campaign files: planning is deterministic, values are in SI, errors are located with nearest names."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from campaign_cases import CAMPAIGN, write_case

from upset.campaign import CampaignError, load_campaign
from upset.campaign.spec import Distribution

DEG = math.pi / 180.0


def test_plan_is_grid_times_samples_in_si(campaign_file):
    campaign = load_campaign(campaign_file)
    plans = campaign.plan()
    assert campaign.run_count == len(plans) == 9
    assert [p.run_id for p in plans] == [f"r{i:04d}" for i in range(9)]
    assert [p.values["pilot.reaction_delay"] for p in plans] == [1.0] * 3 + [2.0] * 3 + [3.0] * 3
    assert all(0.9 <= p.values["aero.cm_scale"] <= 1.1 for p in plans)


def test_plan_is_reproducible_and_shares_samples_across_grid_points(campaign_file):
    first, second = load_campaign(campaign_file).plan(), load_campaign(campaign_file).plan()
    assert [p.key() for p in first] == [p.key() for p in second]
    by_sample = {}
    for plan in first:  # common random numbers: sample k has the same draws and seed at every grid point
        by_sample.setdefault(plan.sample, set()).add((plan.values["aero.cm_scale"], plan.seed))
    assert all(len(v) == 1 for v in by_sample.values())
    assert len({p.seed for p in first}) == 3  # and the samples differ


def test_master_seed_changes_draws_and_seeds(tmp_path):
    a = load_campaign(write_case(tmp_path / "a")).plan()
    b = load_campaign(write_case(tmp_path / "b", CAMPAIGN.replace("seed = 2024", "seed = 2025"))).plan()
    assert {p.seed for p in a}.isdisjoint({p.seed for p in b})
    assert a[0].values["aero.cm_scale"] != b[0].values["aero.cm_scale"]


def test_adding_a_distribution_keeps_the_other_draws(tmp_path):
    extra = CAMPAIGN + '\n[random."pilot.nz_target"]\ndistribution = "normal"\nmean = "2 g"\nstd = 0.1\n'
    a = load_campaign(write_case(tmp_path / "a")).plan()
    b = load_campaign(write_case(tmp_path / "b", extra)).plan()
    assert [p.values["aero.cm_scale"] for p in a] == [p.values["aero.cm_scale"] for p in b]
    assert [p.seed for p in a] == [p.seed for p in b]


def test_units_initial_targets_linspace_and_scenario_seed(tmp_path):
    text = """\
    [campaign]
    name = "units"
    scenario = "base.toml"
    seed = 1
    [grid]
    "initial.altitude" = ["1000 ft", 500]
    "aero.variant" = ["original", "enhanced"]
    "pilot.gain" = { from = 1, to = 3, num = 3, unit = "deg" }
    "scenario.seed" = [11, 12]
    """
    campaign = load_campaign(write_case(tmp_path, text))
    plans = campaign.plan()
    assert len(plans) == 2 * 2 * 3 * 2
    assert {p.values["initial.altitude"] for p in plans} == {1000 * 0.3048, 500}
    assert {p.values["aero.variant"] for p in plans} == {"original", "enhanced"}
    assert sorted({round(p.values["pilot.gain"] / DEG, 12) for p in plans}) == [1.0, 2.0, 3.0]
    assert all(p.seed is None for p in plans)  # the scenario seed is a grid axis: no derived seed


def test_seeds_scenario_mode_keeps_the_base_seed(tmp_path):
    text = CAMPAIGN.replace('seed = 2024', 'seed = 2024\nseeds = "scenario"')
    assert all(p.seed is None for p in load_campaign(write_case(tmp_path, text)).plan())


def test_distributions_draw_what_they_say():
    rng = np.random.default_rng(0)
    uniform = [Distribution("uniform", low=2.0, high=3.0).draw(rng) for _ in range(2000)]
    assert min(uniform) >= 2.0 and max(uniform) <= 3.0 and abs(np.mean(uniform) - 2.5) < 0.03
    normal = [Distribution("normal", mean=1.0, std=0.5, low=0.5).draw(rng) for _ in range(4000)]
    assert min(normal) == 0.5 and abs(np.median(normal) - 1.0) < 0.05
    integers = {Distribution("uniform", low=1, high=3, integer=True).draw(rng) for _ in range(200)}
    assert integers == {1, 2, 3}
    picks = [Distribution("choice", values=("a", "b"), weights=(0.9, 0.1)).draw(rng) for _ in range(4000)]
    assert abs(picks.count("a") / 4000 - 0.9) < 0.03


def _issues(tmp_path, text):
    with pytest.raises(CampaignError) as info:
        load_campaign(write_case(tmp_path, text))
    return info.value.issues


def test_errors_name_file_line_field_and_nearest(tmp_path):
    text = """\
    [campaign]
    name = "bad"
    scenario = "base.toml"
    sampels = 3
    seed = -1
    [grid]
    "pilto.reaction_delay" = [1, 2]
    "initial.altitude" = ["10 s"]
    [random."aero.cm_scale"]
    distribution = "unifrom"
    [random."pilot.reaction_delay"]
    distribution = "normal"
    mean = "2 sec"
    std = 0
    """
    issues = {i.field: i for i in _issues(tmp_path, text)}
    assert issues["campaign.sampels"].suggestion == "samples" and issues["campaign.sampels"].line == 4
    assert issues["campaign.seed"].line == 5
    bad_component = issues["grid.pilto.reaction_delay"]
    assert bad_component.suggestion == "pilot" and bad_component.line == 7
    assert "expected a length" in issues["grid.initial.altitude[0]"].message
    assert issues["random.aero.cm_scale.distribution"].suggestion == "uniform"
    assert issues["random.aero.cm_scale.distribution"].line == 10
    assert issues["random.pilot.reaction_delay.mean"].suggestion == "s"
    assert issues["random.pilot.reaction_delay.mean"].line == 13
    for issue in issues.values():
        assert issue.file.endswith("campaign.toml")
        assert str(issue).startswith(issue.file)


def test_a_target_in_grid_and_random_is_refused(tmp_path):
    text = CAMPAIGN + '\n[random."pilot.reaction_delay"]\ndistribution = "uniform"\nlow = 1\nhigh = 2\n'
    (issue,) = _issues(tmp_path, text)
    assert "already a grid axis" in issue.message


def test_unknown_initial_key_and_missing_scenario(tmp_path):
    text = CAMPAIGN.replace('"pilot.reaction_delay"', '"initial.altitdue"')
    (issue,) = _issues(tmp_path / "a", text)
    assert issue.suggestion == "altitude"
    (issue,) = _issues(tmp_path / "b", CAMPAIGN.replace("base.toml", "nope.toml"))
    assert issue.field == "campaign.scenario" and "not found" in issue.message


CAMPAIGN_FILES = sorted((Path(__file__).resolve().parents[2] / "scenarios" / "campaigns").glob("*.toml"))


@pytest.fixture(scope="session")
def built_units(built_fmus):
    """The unit FMUs, so that campaign targets are checked against their modelDescriptions."""
    return built_fmus


@pytest.mark.parametrize("path", CAMPAIGN_FILES, ids=[p.stem for p in CAMPAIGN_FILES])
def test_every_committed_campaign_file_loads_and_plans(built_units, path):
    """The example campaigns stay valid: base scenario found, targets (against the built FMUs),
    units and values checked."""
    campaign = load_campaign(path)
    plans = list(campaign.plan())
    assert campaign.name and len(plans) == campaign.run_count > 0
    assert len({plan.run_id for plan in plans}) == len(plans)

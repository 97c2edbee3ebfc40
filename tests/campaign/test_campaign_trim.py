"""The campaign trims each operating point once: memo per worker, JSON cache per campaign, errors kept."""

from __future__ import annotations

import types

import pytest

import upset.trim
from upset import scenario_run as execute
from upset.scenario import load_scenario


class FakeSimulation:
    def __init__(self, parameters: dict, seed: int | None = 5) -> None:
        self.parameters, self.seed = parameters, seed


@pytest.fixture()
def scenario(tmp_path):
    from campaign_cases import write_case

    write_case(tmp_path / "case")
    return load_scenario(tmp_path / "case" / "base.toml")


@pytest.fixture()
def trims(monkeypatch):
    """Replace the trim solver by a counter; the fake solution depends on the pilot's gain only."""
    calls = []

    def fake_trim(simulation, request):
        calls.append(dict(simulation.parameters))
        if simulation.parameters.get("aero", {}).get("variant") == "broken":
            raise upset.trim.TrimError("no steady trim at 77 m/s")
        gain = float(simulation.parameters.get("pilot", {}).get("gain", 1.0))
        return types.SimpleNamespace(alpha=0.05 * gain, stabilizer=-0.02, column=0.0, throttle=0.4,
                                     as_display=lambda: {"alpha": f"{0.05 * gain:.3f} rad"})

    monkeypatch.setattr(execute, "trim", fake_trim)
    monkeypatch.setattr(execute, "_TRIMS", {})
    return calls


def _with(scenario, **pilot):
    parameters = {"pilot": {"reaction_delay": 2.0, **pilot}, "eom": {}}
    initial = {"altitude": 300.0, "airspeed": 75.0}
    return FakeSimulation(parameters), scenario.__class__(**{**scenario.__dict__, "initial": initial})


def test_ignored_targets_share_one_trim_and_the_cache_file_is_used(scenario, trims, tmp_path):
    cache = tmp_path / "trims"
    simulation, trimmed = _with(scenario, reaction_delay=1.0)
    display = execute.trim_simulation(simulation, trimmed, ("pilot.reaction_delay", "seed"), cache)
    assert display == {"alpha": "0.050 rad"} and len(trims) == 1
    assert simulation.parameters["eom"]["init_alpha"] == pytest.approx(0.05)
    assert simulation.parameters["pilot"]["reaction_delay"] == 1.0  # the run's own values stay
    other, trimmed = _with(scenario, reaction_delay=3.0)  # only the ignored target differs
    other.seed = 6
    execute.trim_simulation(other, trimmed, ("pilot.reaction_delay", "seed"), cache)
    assert len(trims) == 1 and other.parameters["eom"]["init_alpha"] == pytest.approx(0.05)
    changed, trimmed = _with(scenario, gain=2.0)  # a target the trim depends on
    execute.trim_simulation(changed, trimmed, ("pilot.reaction_delay", "seed"), cache)
    assert len(trims) == 2 and changed.parameters["eom"]["init_alpha"] == pytest.approx(0.10)
    execute._TRIMS.clear()  # another worker: reads the campaign's cache files, does not trim again
    again, trimmed = _with(scenario, reaction_delay=3.0)
    execute.trim_simulation(again, trimmed, ("pilot.reaction_delay", "seed"), cache)
    assert len(trims) == 2 and again.parameters["eom"]["init_alpha"] == pytest.approx(0.05)
    assert len(list(cache.glob("*.json"))) == 2


def test_a_failed_trim_is_recorded_once(scenario, trims, tmp_path):
    simulation, trimmed = _with(scenario)
    simulation.parameters["aero"] = {"variant": "broken"}
    with pytest.raises(upset.trim.TrimError):
        execute.trim_simulation(simulation, trimmed, (), tmp_path)
    execute._TRIMS.clear()
    with pytest.raises(execute.CampaignTrimError, match="no steady trim at 77 m/s"):
        execute.trim_simulation(simulation, trimmed, (), tmp_path)
    assert len(trims) == 1


def test_no_trim_without_altitude_and_airspeed(scenario, trims):
    simulation = FakeSimulation({"pilot": {}})
    assert execute.trim_simulation(simulation, scenario) is None and trims == []


def test_an_interrupt_during_the_trim_is_not_stored_as_a_failed_trim(scenario, trims, tmp_path, monkeypatch):
    """A unit turns a Ctrl-C into an FMU error: the trim fails, but the process was interrupted, so
    nothing is cached and the campaign stops (the resume trims the point again)."""
    import master.campaign.records as records

    simulation, trimmed = _with(scenario)
    simulation.parameters["aero"] = {"variant": "broken"}
    monkeypatch.setattr(records, "_INTERRUPTED", type(records._INTERRUPTED)())
    records._INTERRUPTED.set()
    with pytest.raises(KeyboardInterrupt, match="interrupted during the trim"):
        execute.trim_simulation(simulation, trimmed, (), tmp_path)
    assert list(tmp_path.glob("*.json")) == [] and execute._TRIMS == {}

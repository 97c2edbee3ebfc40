"""Determinism of a whole run: the same scenario and seed give the same log whichever engine runs the
FMUs; another seed does not."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from master.instances import ENGINE_ENV
from master.logging import read_log, read_metadata
from upset import api

S1 = Path(__file__).resolve().parents[2] / "scenarios" / "s1_nagoya_deep_stall.toml"
#: Turbulence from the start so the seed matters within the short run.
VALUES = {"atmosphere.turbulence_onset_time": "0 s"}


def _run(tmp_path: Path, name: str, seed: int) -> dict:
    log = tmp_path / f"{name}.mcap"
    api.run(S1, log, values=VALUES, seed=seed, duration=3.0)
    assert read_metadata(log)["status"] == "completed"
    return read_log(log)


def test_same_scenario_and_seed_give_the_same_log_and_another_seed_does_not(default_ssd, tmp_path):
    first, again, other = (_run(tmp_path, n, s) for n, s in (("a", 11), ("b", 11), ("c", 12)))
    assert sorted(first) == sorted(again)
    for channel, frame in first.items():
        assert frame.equals(again[channel]), channel                   # bit for bit
    wind = [f"wind_{axis}" for axis in ("north", "east", "down") if f"wind_{axis}" in first["atmosphere"]]
    assert wind, "atmosphere channel has no wind outputs"
    assert not np.array_equal(first["atmosphere"][wind].to_numpy(), other["atmosphere"][wind].to_numpy())


def test_both_engines_fly_a_scenario_to_the_same_log_byte_for_byte(default_ssd, tmp_path, monkeypatch):
    """Scenario 1 with turbulence, every unit: pythonfmu's binary (``fmi``) and the in-process
    engine write the same file."""
    logs = {}
    for engine in ("fmi", "in_process"):
        monkeypatch.setenv(ENGINE_ENV, engine)
        log = tmp_path / f"{engine}.mcap"
        api.run(S1, log, values=VALUES, seed=5, duration=3.0)
        logs[engine] = log.read_bytes()
    assert logs["in_process"] == logs["fmi"]

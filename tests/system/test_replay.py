"""Replaying a unit over an earlier run's log (thesis: the MDA run over recorded flights)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from master.logging import read_log, read_metadata
from master.replay import ReplayError, replay
from upset import api

S1 = Path(__file__).resolve().parents[2] / "scenarios" / "s1_nagoya_deep_stall.toml"


@pytest.fixture(scope="module")
def flown(default_ssd, tmp_path_factory) -> Path:
    """4 s of scenario 1 with turbulence from the start (the MDA has something to wash out)."""
    log = tmp_path_factory.mktemp("replay") / "s1.mcap"
    api.run(S1, log, values={"atmosphere.turbulence_onset_time": "0 s"}, duration=4.0)
    return log


def test_mda_replayed_over_the_log_gives_what_it_gave_in_the_run(flown, tmp_path):
    out = tmp_path / "mda_replay.mcap"
    replay(flown, "mda", out)
    logged, again = read_log(flown)["mda"], read_log(out)["mda"]
    assert list(again.columns) == list(logged.columns) and len(again) == len(logged)
    np.testing.assert_array_equal(again["time"].to_numpy(), logged["time"].to_numpy())
    for column in logged.columns:
        np.testing.assert_allclose(again[column].to_numpy(), logged[column].to_numpy(), rtol=1e-12,
                                   atol=1e-12, err_msg=column)
    assert np.ptp(logged["felt_fx"].to_numpy()) > 0.01                   # not a trivially flat run
    assert read_metadata(out)["replayed_component"] == "mda"


def test_replay_errors_name_the_component_and_the_log(flown, tmp_path):
    with pytest.raises(ReplayError, match="component 'mdaa' not in system") as error:
        replay(flown, "mdaa", tmp_path / "x.mcap")
    assert "mda" in str(error.value)
    with pytest.raises(ReplayError, match="does not exist"):
        replay(tmp_path / "missing.mcap", "mda", tmp_path / "x.mcap")


def test_upset_replay_command_writes_the_replayed_log(flown, tmp_path, capsys):
    from upset.cli import main

    out = tmp_path / "cli.mcap"
    assert main(["replay", str(flown), "--component", "mda", "--out", str(out)]) == 0
    assert str(out) in capsys.readouterr().out
    assert len(read_log(out)["mda"]) == len(read_log(flown)["mda"])
    assert main(["replay", str(flown), "--component", "mdaa"]) == 1
    assert "component 'mdaa' not in system" in capsys.readouterr().err

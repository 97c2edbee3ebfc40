"""A campaign run's log is byte-identical whichever worker or backend ran it, trim memo or trim cache,
and names the campaign instance that wrote it.

The B-747 deep-stall scenario, shortened, on the real FMUs (in worker processes only): the first
pass trims in the worker that then flies the run (the trim comes from the worker's memo); the second
pass, on another backend, finds the trim in the campaign's cache file.
"""

from __future__ import annotations

import json
import shutil
import textwrap
from pathlib import Path

import pytest

from master.logging import read_metadata
from upset.campaign import run_campaign

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "s1_nagoya_deep_stall.toml"

CAMPAIGN = f"""\
[campaign]
name = "log_bytes"
scenario = "{SCENARIO}"
samples = 1
seed = 5
duration = "0.2 s"
trim_ignores = ["pilot.reaction_delay", "seed"]

[grid]
"pilot.reaction_delay" = ["1 s"]
"""


@pytest.fixture(scope="session")
def built_system(built_fmus):
    """The FMUs of the default system, built (tests/conftest.py)."""
    return built_fmus


def _logs(out: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((out / "logs").glob("*.mcap"))}


def test_the_same_run_on_two_backends_writes_identical_log_bytes(built_system, tmp_path):
    campaign = tmp_path / "campaign.toml"
    campaign.write_text(textwrap.dedent(CAMPAIGN))
    out = tmp_path / "out"
    first = run_campaign(campaign, out, workers=1, progress=False, figures=False)
    assert (first.table["status"] == "ok").all(), first.table["error"].tolist()
    memo_logs = _logs(out)
    shutil.rmtree(out / "runs")
    shutil.rmtree(out / "logs")  # the trim cache (trims/) stays: the rerun reads it
    second = run_campaign(campaign, out, cluster="local:1", progress=False, figures=False)
    assert (second.table["status"] == "ok").all(), second.table["error"].tolist()
    assert second.executed == first.executed
    assert _logs(out) == memo_logs
    instance = json.loads((out / "campaign.json").read_text())["instance"]
    for log in (out / "logs").glob("*.mcap"):  # every log names the campaign instance that wrote it
        assert read_metadata(log)["campaign_instance"] == instance

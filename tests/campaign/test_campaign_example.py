"""The documented example master script runs (a tiny campaign and one run through upset.api)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "docs" / "examples" / "campaign_example.py"


def test_campaign_example_script_runs(tmp_path):
    done = subprocess.run([sys.executable, str(EXAMPLE), str(tmp_path)], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    table = pd.read_parquet(tmp_path / "campaign" / "results.parquet")
    assert len(table) == 6 and (table["status"] == "ok").all()
    assert sorted(table["pilot.reaction_delay"].unique()) == [0.5, 1.5, 3.0]
    # 2 samples per grid point, the same 2 seeds at each point (common random numbers)
    assert table.groupby("pilot.reaction_delay")["seed"].apply(frozenset).nunique() == 1
    assert (tmp_path / "campaign" / "figures" / "peaks.png").stat().st_size > 5000
    assert "single run:" in done.stdout and (tmp_path / "single" / "delay_1s.mcap").exists()
    assert "runs, 0 failed" in done.stderr  # the progress bar

"""``upset campaign`` / ``python -m upset.campaign``: dry run, errors with exit code 1."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from campaign_cases import CAMPAIGN, write_case

from upset.cli import main

ROOT = Path(__file__).resolve().parents[2]


def campaign_main(argv: list[str]) -> int:
    return main(["campaign", *argv])


def test_dry_run_lists_the_planned_runs(campaign_file, capsys):
    assert campaign_main([str(campaign_file), "--dry-run"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == "9 runs" and out[0].startswith("r0000  seed=")


def test_a_bad_campaign_file_exits_1_with_located_errors(tmp_path, capsys):
    path = write_case(tmp_path, CAMPAIGN.replace("samples = 3", "sampels = 3"))
    assert campaign_main([str(path), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert f"{path}:5: campaign.sampels: unknown key" in err and "did you mean 'samples'" in err


def test_module_entry_point(campaign_file):
    done = subprocess.run([sys.executable, "-m", "upset.campaign", str(campaign_file), "--dry-run"],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert done.returncode == 0 and done.stdout.strip().endswith("9 runs"), done.stderr


def test_backend_options_are_exclusive(campaign_file, capsys):
    import pytest

    with pytest.raises(SystemExit):
        campaign_main([str(campaign_file), "--workers", "2", "--cluster", "local:2"])
    assert "not allowed with argument" in capsys.readouterr().err


def test_upset_campaign_and_report_subcommands_reach_their_entry_points(campaign_file, tmp_path, capsys):
    assert main(["campaign", str(campaign_file), "--dry-run"]) == 0
    assert "9 runs" in capsys.readouterr().out
    assert main(["report", str(tmp_path / "missing.mcap")]) != 0
    assert "missing.mcap" in capsys.readouterr().err

"""The command line's own options: --version, -q / -v, --engine, --variant choices, the files a run lists."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import upset.cli as cli
from master.logging import RunLogger
from upset.report_run import report_scenario_run
from upset_aero.model import VARIANTS

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "s1_nagoya_deep_stall.toml"


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.strip() == f"upset {cli.package_version()}"


def test_variant_choices_are_the_aero_units_own_list():
    assert cli.aero_variants() == VARIANTS


def test_a_variant_typo_is_caught_before_any_fmu_starts(monkeypatch, capsys):
    def no_run(*args, **kwargs):
        raise AssertionError("the run must not start")

    monkeypatch.setattr(cli, "run_scenario", no_run)
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["run", str(SCENARIO), "--variant", "enhnced"])
    assert exit_info.value.code == 2
    error = capsys.readouterr().err
    assert "invalid choice: 'enhnced'" in error and "'enhanced'" in error


@pytest.mark.parametrize(("flags", "progress", "summary"), [([], True, True), (["-q"], False, False),
                                                           (["-v"], True, True)])
def test_quiet_drops_the_progress_line_and_the_summary(monkeypatch, tmp_path, flags, progress, summary):
    seen = {}

    def fake_run(scenario, log_path, **options):
        seen["progress"] = options["progress"] is not None
        return {"steps": 1, "wall_time": 0.0, "trim": None, "stopped": None}

    def fake_report(log_path, out, write_report=True, summary=True):
        seen["summary"] = summary
        return 0

    monkeypatch.setattr(cli, "run_scenario", fake_run)
    monkeypatch.setattr("upset.report_run.report_scenario_run", fake_report)
    assert cli.main([*flags, "run", str(SCENARIO), "--duration", "1", "--out", str(tmp_path)]) == 0
    assert seen == {"progress": progress, "summary": summary}


def test_engine_option_chooses_how_the_run_and_its_workers_run_the_fmus(monkeypatch, tmp_path):
    from master.instances import ENGINE_ENV, default_engine

    seen = {}

    def fake_run(scenario, log_path, **options):
        seen["engine"] = default_engine()
        return {"steps": 1, "wall_time": 0.0, "trim": None, "stopped": None}

    monkeypatch.delenv(ENGINE_ENV, raising=False)
    monkeypatch.setattr(cli, "run_scenario", fake_run)
    monkeypatch.setattr("upset.report_run.report_scenario_run", lambda *args, **kwargs: 0)
    assert cli.main(["--engine", "fmi", "run", str(SCENARIO), "--duration", "1", "--out", str(tmp_path)]) == 0
    assert seen == {"engine": "fmi"}
    with pytest.raises(SystemExit):
        cli.main(["--engine", "fast", "run", str(SCENARIO)])


def test_verbose_prints_the_traceback_of_an_error(tmp_path, capsys):
    missing = tmp_path / "missing.toml"
    assert cli.main(["-v", "run", str(missing)]) == 1
    error = capsys.readouterr().err
    assert "Traceback" in error and "missing.toml" in error
    assert cli.main(["run", str(missing)]) == 1
    assert "Traceback" not in capsys.readouterr().err


def test_a_run_lists_every_figure_it_wrote(tmp_path, capsys):
    t = np.arange(2001) * 0.01
    signals = {"alpha": 0.1 + 0.2 * np.exp(-((t - 8) / 2) ** 2), "beta": 0 * t, "phi": 0 * t,
               "theta": 0.05 + 0 * t, "psi": 0 * t, "gamma": 0 * t, "p": 0 * t, "q": 0 * t, "r": 0 * t,
               "nz": 1 + 0 * t, "nx": 0 * t, "ny": 0 * t, "altitude": 2000 - t, "V_tas": 120 + 0 * t}
    log = tmp_path / "run.mcap"
    with RunLogger(log, {"scenario": "cli test", "recovery": repr({"hold_time": 2.0})}) as logger:
        channel = logger.add_channel("eom", list(signals), ["rad"] * len(signals))
        table = np.column_stack(list(signals.values()))
        for k, time in enumerate(t):
            logger.write(channel, time, table[k])
    assert report_scenario_run(log, tmp_path) == 0
    out = capsys.readouterr().out
    figures = sorted((tmp_path / "figures").glob("*.png"))
    assert len(figures) >= 2
    listed = [line.split(None, 1)[1] for line in out.splitlines() if line.startswith("figure ")]
    assert listed == [str(p) for p in figures]
    assert f"report  {tmp_path / 'report.html'}" in out
    assert "peak alpha" in out and not math.isnan(float(out.split("peak alpha")[1].split()[0]))

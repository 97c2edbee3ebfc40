"""``upset sim``: any .ssd runs from the command line with no scenario file, and its log reads back
through ``upset report --csv/--parquet`` and the API, airplane or not.

The system is one first-order lag compiled from C (not pythonfmu): x' = (u - x) / tau, stepped
exactly, so x(t) = u (1 - exp(-t / tau)) from x(0) = 0.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pandas as pd
import pytest

from master.logging import read_log
from master.ssp import Component, System, write_ssd
from upset import api
from upset.cli import main


@pytest.fixture()
def lag_system(c_lag_fmu, tmp_path) -> Path:
    system = System("one_lag")
    system.add_component(Component("lag", str(c_lag_fmu)))
    return write_ssd(system, tmp_path / "one_lag.ssd")


def _run(lag_system: Path, tmp_path: Path, *extra: str) -> Path:
    log = tmp_path / "lag.mcap"
    assert main(["sim", str(lag_system), "--stop", "2", "--step", "0.1", "--set", "lag.u_in=1.5",
                 "--set", "lag.tau=0.4", "--out", str(log), *extra]) == 0
    return log


def test_sim_runs_an_ssd_without_a_scenario_and_logs_every_output(lag_system, tmp_path, capsys):
    log = _run(lag_system, tmp_path)
    assert "21 steps" in capsys.readouterr().out or log.exists()
    lag = read_log(log)["lag"]
    t, x = lag["time"].to_numpy(), lag["x_out"].to_numpy()
    assert t[0] == 0.0 and t[-1] == pytest.approx(2.0)
    expected = 1.5 * (1.0 - pd.Series(t).map(lambda s: math.exp(-s / 0.4)).to_numpy())
    assert abs(x - expected).max() < 1e-12


def test_sim_needs_a_stop_time_and_a_positive_step(lag_system, tmp_path):
    with pytest.raises(SystemExit, match="--stop"):
        main(["sim", str(lag_system), "--step", "0.1", "--out", str(tmp_path / "x.mcap")])
    with pytest.raises(SystemExit, match="--step > 0"):
        main(["sim", str(lag_system), "--stop", "1", "--step", "0", "--out", str(tmp_path / "x.mcap")])


def test_sim_takes_start_and_stop_from_the_default_experiment(c_lag_fmu, tmp_path):
    system = System("lag_experiment", start_time=1.0, stop_time=1.5)
    system.add_component(Component("lag", str(c_lag_fmu)))
    ssd = write_ssd(system, tmp_path / "experiment.ssd")
    log = tmp_path / "experiment.mcap"
    assert main(["sim", str(ssd), "--step", "0.1", "--set", "lag.u_in=1", "--out", str(log)]) == 0
    lag = read_log(log)["lag"]
    assert lag["time"].iloc[0] == pytest.approx(1.0) and lag["time"].iloc[-1] == pytest.approx(1.5)
    assert lag["x_out"].iloc[-1] == pytest.approx(1.0 - math.exp(-0.5 / 0.5))


def test_sim_names_a_wrong_parameter(lag_system, tmp_path, capsys):
    code = main(["sim", str(lag_system), "--stop", "1", "--step", "0.1", "--set", "lag.taux=1",
                 "--out", str(tmp_path / "x.mcap")])
    err = capsys.readouterr().err
    assert code == 1 and "taux" in err and "tau" in err


def test_report_exports_any_log_to_csv_and_parquet(lag_system, tmp_path):
    log = _run(lag_system, tmp_path)
    csv_dir, parquet_dir = tmp_path / "csv", tmp_path / "parquet"
    assert main(["report", str(log), "--csv", str(csv_dir), "--parquet", str(parquet_dir)]) == 0
    with open(next(csv_dir.glob("*lag*.csv")), newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 21 and float(rows[-1]["x_out"]) == pytest.approx(1.5 * (1 - math.exp(-5.0)))
    frame = pd.read_parquet(next(parquet_dir.glob("*lag*.parquet")))
    assert frame["x_out"].iloc[-1] == pytest.approx(1.5 * (1 - math.exp(-5.0)))


def test_the_api_reads_any_log(lag_system, tmp_path):
    log = _run(lag_system, tmp_path)
    tables = api.read_log(log)
    assert set(tables) == {"lag"} and "x_out" in tables["lag"]
    assert api.read_metadata(log)["system_file"] == str(lag_system)

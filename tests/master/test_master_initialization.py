"""Initialization mode: sweeps until the connected values settle, the report and the log record."""

from __future__ import annotations

import math

import numpy as np
import pytest

from master.initialization import (
    INITIALIZATION_SWEEPS,
    INITIALIZATION_TOLERANCE,
    InitializationReport,
    sweep_until_settled,
)
from master.logging import read_metadata_record
from master.runner import Simulation
from master.ssp import Component, Connection, System

LEAST, MOST = INITIALIZATION_SWEEPS


def geometric_sweep(values: np.ndarray, rate: float, bias: float):
    """A sweep of the fixed-point iteration x <- rate*x + bias (fixed point bias/(1 - rate))."""
    def sweep() -> None:
        values[:] = rate * values + bias
    return sweep


def settling_sweeps(rate: float, bias: float, x0: float = 0.0) -> int:
    """The sweeps x <- rate*x + bias takes from x0 until a change is within the tolerance."""
    x = x0
    for count in range(1, MOST + 1):
        before, x = x, rate * x + bias
        if count >= LEAST and abs(x - before) <= INITIALIZATION_TOLERANCE * (1.0 + abs(before)):
            return count
    return MOST


def test_a_contracting_loop_settles_at_its_fixed_point_after_the_sweeps_the_criterion_gives():
    values = np.zeros(3)
    report = sweep_until_settled(values, geometric_sweep(values, 0.25, 3.0), lambda i: f"u.y{i}")
    assert report.settled and report.warning() is None
    assert report.sweeps == settling_sweeps(0.25, 3.0) < MOST
    np.testing.assert_allclose(values, 3.0 / 0.75, rtol=1e-11)


def test_a_loop_that_settles_in_one_sweep_still_makes_the_least_sweeps():
    values = np.ones(2)
    report = sweep_until_settled(values, geometric_sweep(values, 0.0, 1.0), str)
    assert report.settled and report.sweeps == LEAST


def test_a_slow_loop_is_reported_unsettled_naming_the_value_that_moved_most():
    values = np.zeros(2)

    def sweep() -> None:  # entry 1 contracts at 0.95 a sweep, entry 0 is constant
        values[0] = 5.0
        values[1] = 0.95 * values[1] + 1.0

    report = sweep_until_settled(values, sweep, lambda i: ("a.const", "b.slow")[i])
    assert not report.settled and report.sweeps == MOST
    assert report.variable == "b.slow"
    # after MOST sweeps from 0: x_n = (1 - 0.95**n)/0.05, the last change 0.95**(MOST - 1)
    assert report.change == pytest.approx(0.95 ** (MOST - 1), rel=1e-9)
    assert report.value == pytest.approx((1 - 0.95 ** MOST) / 0.05, rel=1e-12)
    text = report.warning()
    assert f"{MOST} sweeps" in text and "'b.slow'" in text


def test_a_value_that_becomes_nan_is_reported_unsettled():
    values = np.zeros(2)

    def sweep() -> None:
        values[0] = 1.0
        values[1] = math.nan

    report = sweep_until_settled(values, sweep, lambda i: f"slot{i}")
    assert not report.settled and report.sweeps == MOST and report.variable == "slot1"


def test_a_system_without_exchanged_values_settles():
    report = sweep_until_settled(np.zeros(0), lambda: None, str)
    assert report == InitializationReport(LEAST, True, "", 0.0, 0.0)


def test_the_report_is_a_metadata_record_of_text():
    meta = InitializationReport(7, False, "eom.alpha_dot", 1e-3, 0.25).metadata()
    assert meta == {"sweeps": "7", "settled": "false", "variable": "eom.alpha_dot",
                    "change": "0.001", "value": "0.25", "tolerance": repr(INITIALIZATION_TOLERANCE)}


def steady_loop(test_fmus, g: float, k: float) -> tuple[System, dict[str, dict[str, object]]]:
    """steady (tsteady: y = g*u + 1 in initialization mode) -> gain (y = k*u) -> steady.u: a loop
    through a state output that settles at y = 1/(1 - g*k) when |g*k| < 1."""
    system = System("steady_loop")
    system.add_component(Component("steady", str(test_fmus["tsteady"])))
    system.add_component(Component("gain", str(test_fmus["tgain"])))
    system.connections += [Connection("steady", "y", "gain", "u"), Connection("gain", "y", "steady", "u")]
    return system, {"steady": {"g": g, "b": 1.0}, "gain": {"k": k}}


def test_a_loop_through_a_state_output_settles_at_the_analytic_fixed_point(test_fmus, tmp_path):
    system, parameters = steady_loop(test_fmus, 0.5, 0.8)
    simulation = Simulation(system, 0.1, parameters)
    result = simulation.run(0.2, tmp_path / "steady.mcap", record=True)
    report = result.initialization
    assert report is simulation.initialization and report.settled
    # sweep n reads steady.y = g*k*y(n-1) + 1 from y(0) = 0 (its first read has u = 0)
    assert report.sweeps == settling_sweeps(0.4, 1.0)
    np.testing.assert_allclose(result.series("steady", "y"), 1.0 / (1.0 - 0.4), rtol=1e-11)
    record = read_metadata_record(tmp_path / "steady.mcap", "initialization")
    assert record["settled"] == "true" and record["sweeps"] == str(report.sweeps)


def test_a_loop_too_slow_to_settle_runs_and_the_log_says_which_value_still_moved(test_fmus, tmp_path):
    system, parameters = steady_loop(test_fmus, 0.49, 2.0)    # g*k = 0.98
    result = Simulation(system, 0.1, parameters).run(0.2, tmp_path / "slow.mcap")
    report = result.initialization
    assert not report.settled and report.sweeps == MOST
    assert report.variable == "gain.y"     # k = 2: it moves twice as far as steady.y
    assert report.change == pytest.approx(2.0 * 0.98 ** (MOST - 1), rel=1e-9)
    record = read_metadata_record(tmp_path / "slow.mcap", "initialization")
    assert record["settled"] == "false" and record["variable"] == "gain.y"
    assert read_metadata_record(tmp_path / "slow.mcap", "summary")["status"] == "completed"


def test_upset_sim_warns_when_initialization_did_not_settle(test_fmus, tmp_path, capsys):
    from master.ssp import write_ssd
    from upset.cli import main

    system, _ = steady_loop(test_fmus, 0.49, 2.0)
    ssd = write_ssd(system, tmp_path / "slow.ssd")
    args = ["sim", str(ssd), "--stop", "0.2", "--step", "0.1", "--set", "steady.g=0.49",
            "--set", "gain.k=2", "--out", str(tmp_path / "slow.mcap")]
    assert main(args) == 0
    assert f"warning initialization did not settle in {MOST} sweeps: 'gain.y'" in capsys.readouterr().err
    assert main([*args[:6], "--set", "steady.g=0.2", *args[8:]]) == 0   # g*k = 0.4: settles
    assert "warning" not in capsys.readouterr().err


def test_the_report_names_an_input_filled_by_a_time_table_by_its_input(test_fmus):
    from master.runner import TimeTable

    system = System("steady_alone")
    system.add_component(Component("steady", str(test_fmus["tsteady"])))
    table = TimeTable("steady", "u", [0.0, 1.0], [0.0, 1.0])
    report = Simulation(system, 0.1, timetables=[table]).run(0.1).initialization
    # nothing moves after the first sweep; the value nearest its tolerance is the table's 0.0
    assert report.settled and report.sweeps == LEAST
    assert report.variable == "steady.u (time table)" and report.value == 0.0

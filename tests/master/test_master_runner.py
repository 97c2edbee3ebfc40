"""The runner against closed-form results of the small test units."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from master.instances import InstancePool
from master.logging import read_log, read_metadata
from master.runner import (
    Event,
    RunError,
    SetupError,
    Simulation,
    StopCondition,
    TimeTable,
    progress_printer,
    run_system,
)
from master.ssp import ParameterBinding, ParameterValue


def test_gauss_seidel_chain_has_no_delay_and_matches_closed_form(chain):
    # gain.u driven by a unit step: lag gets k*1 in the same step, so x(t) = k (1 - exp(-t/tau))
    # exactly at every communication point (zero-order hold of a constant is exact).
    k, tau = 3.0, 0.25
    result = run_system(chain, 1.0, 0.01, parameters={"gain": {"k": k}, "lag": {"tau": tau}},
                        timetables=[TimeTable("gain", "u", [0.0], [1.0])])
    t = result.times
    assert len(t) == 101 and t[-1] == pytest.approx(1.0)
    np.testing.assert_allclose(result.series("lag", "x"), k * (1 - np.exp(-t / tau)), rtol=1e-12, atol=1e-14)


def test_feedthrough_output_sees_source_of_same_time(chain):
    result = run_system(chain, 0.5, 0.05, parameters={"src": {"amplitude": 1.5, "omega": 2.0}})
    t = result.times
    np.testing.assert_allclose(result.series("src", "y"), 1.5 * np.sin(2.0 * t), atol=1e-14)
    np.testing.assert_allclose(result.series("gain", "y"), 2.0 * 1.5 * np.sin(2.0 * t), atol=1e-14)


def test_parameters_of_every_type_and_seed(chain):
    result = run_system(chain, 0.1, 0.05, parameters={"src": {"label": "hello!", "enabled": False}},
                        seed=42)
    assert np.all(result.series("src", "seed_out") == 42.0)
    assert np.all(result.series("src", "label_len") == 6.0)
    assert np.all(result.series("src", "y") == 0.0)  # enabled = False (Boolean parameter)


def test_ssd_parameter_binding_applies_and_run_parameter_overrides(chain):
    chain.components["gain"].bindings.append(ParameterBinding([ParameterValue("k", "Real", 5.0)]))
    chain.components["lag"].bindings.append(ParameterBinding([ParameterValue("tau", "Real", 0.1)]))
    table = [TimeTable("gain", "u", [0.0], [1.0])]
    bound = run_system(chain, 0.1, 0.1, timetables=table)
    assert bound.series("gain", "y")[-1] == 5.0
    assert bound.series("lag", "x")[-1] == pytest.approx(5.0 * (1 - math.exp(-1.0)))
    override = run_system(chain, 0.1, 0.1, timetables=table, parameters={"gain": {"k": 7.0}})
    assert override.series("gain", "y")[-1] == 7.0


def test_timetables_linear_and_step(chain):
    tables = [TimeTable("gain", "u", [0.0, 1.0], [0.0, 2.0], "linear")]
    result = run_system(chain, 1.0, 0.1, timetables=tables, parameters={"gain": {"k": 1.0}})
    np.testing.assert_allclose(result.series("gain", "y"), 2.0 * result.times, atol=1e-12)
    tables = [TimeTable("gain", "u", [0.0, 0.45], [1.0, 4.0], "step")]
    result = run_system(chain, 1.0, 0.1, timetables=tables, parameters={"gain": {"k": 1.0}})
    np.testing.assert_array_equal(result.series("gain", "y"), np.where(result.times >= 0.45, 4.0, 1.0))


def test_events_on_tunable_parameter_and_connected_input(chain):
    events = [Event(0.3, "gain", "k", 10.0), Event(0.6, "lag", "u", 0.0)]
    result = run_system(chain, 1.0, 0.1, events=events, log_inputs=["lag.u"],
                        timetables=[TimeTable("gain", "u", [0.0], [1.0])])
    t = result.times
    np.testing.assert_array_equal(result.series("gain", "y"), np.where(t >= 0.3 - 1e-9, 10.0, 2.0))
    lag_u = result.series("lag", "u")
    np.testing.assert_array_equal(lag_u[t >= 0.6 - 1e-9], 0.0)
    np.testing.assert_array_equal(lag_u[(t > 0.3) & (t < 0.55)], 10.0)


def test_event_on_fixed_parameter_is_rejected(chain):
    with pytest.raises(SetupError, match="tau.*fixed parameter"):
        run_system(chain, 1.0, 0.1, events=[Event(0.5, "lag", "tau", 1.0)])


def test_bad_names_in_run_inputs_name_the_closest(chain):
    with pytest.raises(SetupError, match=r"lag: no variable 'uu' \(time table\) \(closest: u"):
        run_system(chain, 1.0, 0.1, timetables=[TimeTable("lag", "uu", [0.0], [1.0])])
    with pytest.raises(SetupError, match="'x' is an output"):
        run_system(chain, 1.0, 0.1, log_inputs=["lag.x"])


def test_nan_parameter_stops_with_unit_variable_and_fmu_message(chain):
    with pytest.raises(RunError) as info:
        run_system(chain, 1.0, 0.1, parameters={"lag": {"tau": math.nan}})
    text = str(info.value)
    assert "unit 'lag'" in text and "'tau'" in text and "not finite" in text


def test_failure_mid_run_names_unit_time_message_and_closes_the_log(failing, tmp_path):
    log = tmp_path / "fail.mcap"
    with pytest.raises(RunError) as info:
        run_system(failing, 1.0, 0.1, log_path=log, metadata={"scenario": "t"})
    error = info.value
    assert error.unit == "bad" and error.time == pytest.approx(0.5)
    assert "deliberate failure at t=0.5" in str(error) and "fmi2DoStep returned fatal" in str(error)
    frames = read_log(log)
    np.testing.assert_allclose(frames["src"]["time"], np.arange(6) * 0.1, atol=1e-12)
    np.testing.assert_allclose(frames["src"]["y"], 2.0 * np.sin(3.0 * np.arange(6) * 0.1), atol=1e-12)
    meta = read_metadata(log)
    assert "deliberate failure" in str(meta)


def test_an_instance_pool_resets_parked_instances_and_runs_stay_identical(chain):
    parameters = {"gain": {"k": 3.0}, "lag": {"tau": 0.25}}
    table = [TimeTable("gain", "u", [0.0], [1.0])]
    fresh = run_system(chain, 0.5, 0.01, parameters=parameters, timetables=table)
    with InstancePool() as pool:
        simulation = Simulation(chain, 0.01, parameters, table, instance_pool=pool)
        first = simulation.run(0.5)
        assert simulation.reused == [] and sorted(simulation.fresh) == sorted(chain.components)
        assert len(pool) == len(chain.components)                # parked after fmi2Terminate
        simulation.parameters = {"gain": {"k": 5.0}, "lag": {"tau": 0.25}}
        second = simulation.run(0.5)                             # fmi2Reset: a new start, new k
        assert sorted(simulation.reused) == sorted(chain.components) and simulation.fresh == []
    assert len(pool) == 0                                        # closed: every instance freed
    for name in ("x", "y"):
        unit = "lag" if name == "x" else "gain"
        np.testing.assert_array_equal(first.series(unit, name), fresh.series(unit, name))
    t = second.times
    np.testing.assert_allclose(second.series("lag", "x"), 5.0 * (1 - np.exp(-t / 0.25)), rtol=1e-12,
                               atol=1e-14)


def test_a_unit_that_failed_is_not_parked(failing):
    with InstancePool() as pool:
        simulation = Simulation(failing, 0.1, instance_pool=pool)
        with pytest.raises(RunError):
            simulation.run(1.0)
        engine = simulation.engine
        assert len(pool) == 1 and pool.take("bad", simulation.fmus["bad"], engine) is None
        kept = pool.take("src", simulation.fmus["src"], engine)
        assert kept is not None and pool.park("src", simulation.fmus["src"], kept, engine)  # freed by close()


def test_an_instance_that_cannot_be_reset_is_a_run_error_naming_the_unit(chain):
    class BrokenReset:
        def reset(self):
            raise RuntimeError("fmi2Reset returned error")

    class Pool(InstancePool):
        def take(self, name, info, engine):
            return BrokenReset() if name == "lag" else None

    simulation = Simulation(chain, 0.01, instance_pool=Pool())
    with pytest.raises(RunError) as info:
        simulation.run(0.1)
    assert info.value.unit == "lag" and "fmi2Reset failed" in str(info.value)


def test_log_channels_carry_outputs_integers_and_chosen_inputs(chain, tmp_path):
    log = tmp_path / "run.mcap"
    result = run_system(chain, 0.5, 0.1, log_path=log, log_inputs=["lag.u"], seed=3,
                        metadata={"scenario": "chain test"})
    frames = read_log(log)
    assert set(frames) == {"src", "gain", "lag"}
    assert list(frames["src"].columns) == ["time", "y", "seed_out", "label_len", "positive"]
    assert list(frames["lag"].columns) == ["time", "x", "u"]
    assert frames["lag"].attrs["descriptions"] == {"time": "simulation time", "x": "first-order lag of u",
                                                   "u": "lag input"}
    np.testing.assert_allclose(frames["lag"]["x"], result.series("lag", "x"))
    np.testing.assert_array_equal(frames["src"]["positive"], (result.series("src", "y") > 0).astype(float))
    meta = read_metadata(log)
    assert "chain test" in str(meta) and "3" in str(meta)


def test_duration_must_be_whole_steps(chain):
    with pytest.raises(SetupError, match="whole number of steps"):
        run_system(chain, 1.05, 0.1)


def test_one_get_and_one_set_per_unit_per_step(chain, monkeypatch):
    from master.runner import Simulation

    counts: dict[tuple[str, str], int] = {}
    original = Simulation._instantiate

    def counting(self):
        units = original(self)
        for unit in units.values():
            for attr in ("get_real", "set_real", "get_int", "set_int", "do_step"):
                def wrapped(*args, _f=getattr(unit, attr), _key=(unit.name, attr)):
                    counts[_key] = counts.get(_key, 0) + 1
                    return _f(*args)
                setattr(unit, attr, wrapped)
        return units

    monkeypatch.setattr(Simulation, "_instantiate", counting)
    simulation = Simulation(chain, 0.1)
    simulation.run(1.0)  # 10 steps, 11 communication points
    from master.initialization import INITIALIZATION_SWEEPS

    points = 11
    sweeps = simulation.initialization.sweeps
    assert INITIALIZATION_SWEEPS[0] <= sweeps <= INITIALIZATION_SWEEPS[1]
    calls = points + sweeps  # plus the sweeps of initialization mode
    for unit in ("src", "gain", "lag"):
        assert counts[(unit, "get_real")] == calls
        assert counts[(unit, "do_step")] == points - 1
    assert counts[("gain", "set_real")] == calls and counts[("lag", "set_real")] == calls
    assert ("src", "set_real") not in counts  # no connected inputs: no call at all
    assert counts[("src", "get_int")] == calls  # one getInteger for its Integer output


def test_a_stop_condition_ends_the_run_at_the_first_step_past_its_threshold(chain, tmp_path):
    # x(t) = k (1 - exp(-t/tau)) crosses k/2 at t = tau ln 2 = 0.1733 s: the first step past it is 0.18 s
    k, tau = 3.0, 0.25
    log = tmp_path / "stopped.mcap"
    calls = []
    result = run_system(chain, 1.0, 0.01, parameters={"gain": {"k": k}, "lag": {"tau": tau}},
                        timetables=[TimeTable("gain", "u", [0.0], [1.0])], log_path=log,
                        stops=[StopCondition("lag", "x", above=k / 2, reason="half way")],
                        progress=lambda t, t_end: calls.append((t, t_end)))
    assert result.times[-1] == pytest.approx(0.18) and result.steps == 18
    assert calls[0] == (0.0, 1.0) and calls[-1] == (pytest.approx(0.18), pytest.approx(0.18))  # ends the line
    x = result.series("lag", "x")
    assert x[-1] > k / 2 >= x[-2]
    assert result.stopped.startswith("half way: lag.x = 1.5") and result.stopped.endswith("at t = 0.180 s")
    meta = read_metadata(log)
    assert meta["status"] == "stopped" and meta["stopped"] == result.stopped
    assert float(read_log(log)["lag"]["time"].iloc[-1]) == pytest.approx(0.18)  # the stopping step is logged


def test_a_stop_condition_below_and_one_that_never_holds(chain):
    table = [TimeTable("gain", "u", [0.0], [1.0])]
    never = run_system(chain, 0.2, 0.01, timetables=table, stops=[StopCondition("lag", "x", above=100.0)])
    assert never.stopped is None and never.steps == 20
    # before the first step x = 0 < 0.1: stops at t = 0 with only the initial state
    at_once = run_system(chain, 0.2, 0.01, timetables=table, stops=[StopCondition("lag", "x", below=0.1)])
    assert at_once.steps == 0 and "lag.x = 0 < 0.1 at t = 0.000 s" in at_once.stopped


def test_a_stop_condition_on_a_missing_or_input_variable_is_a_setup_error(chain):
    with pytest.raises(SetupError, match=r"lag: no variable 'xx' \(stop condition 'crash'\) \(closest: x"):
        run_system(chain, 0.1, 0.01, stops=[StopCondition("lag", "xx", below=0.0, reason="crash")])
    with pytest.raises(SetupError, match="'u' is an input; stop condition 'stop condition' needs output"):
        run_system(chain, 0.1, 0.01, stops=[StopCondition("lag", "u", below=0.0)])
    with pytest.raises(SetupError, match="exactly one of 'above' and 'below'"):
        StopCondition("lag", "x", above=1.0, below=0.0)


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_rewrites_one_line_on_a_terminal_and_prints_tenths_elsewhere():
    log, terminal = io.StringIO(), _Terminal()
    for stream in (log, terminal):
        show = progress_printer(stream)
        for k in range(41):                      # t = 0 .. 10 s in steps of 0.25 s
            show(0.25 * k, 10.0)
    lines = log.getvalue().splitlines()
    assert len(lines) == 11 and lines[0].startswith("  t =     0.00 / 10.00 s")
    assert [line.split()[2] for line in lines] == [f"{t:.2f}" for t in range(11)]
    assert "\r" not in log.getvalue()
    assert terminal.getvalue().count("\r") == 41 and terminal.getvalue().endswith("\n")
    assert terminal.getvalue().count("\n") == 1

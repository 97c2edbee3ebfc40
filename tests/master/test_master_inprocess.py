"""The ``in_process`` engine (master.inprocess) against pythonfmu's FMI binary (the ``fmi`` engine).

A pythonfmu FMU run in-process must be indistinguishable from the same FMU run through its binary:
the same log byte for byte, the same errors, the same end of a run a unit asked for. FMUs that are
not pythonfmu FMUs run through their binary under either engine.
"""

from __future__ import annotations

import pytest
from fmpy.fmi2 import FMU2Slave

from master.inprocess import InProcessSlave, slave_class
from master.instances import ENGINE_ENV, default_engine, extract_once, free_instance, new_instance
from master.interface import read_interface
from master.runner import RunError, Simulation, TimeTable
from master.ssp import Component, Connection, System

ENGINES = ("fmi", "in_process")


def _log_bytes(system: System, tmp_path, engine: str, duration: float, **options) -> bytes:
    log = tmp_path / f"{engine}.mcap"
    Simulation(system, 0.01, engine=engine, **options).run(duration, log_path=log)
    return log.read_bytes()


def _mixed(chain: System, c_lag_fmu) -> System:
    """The chain with a C-compiled lag (not pythonfmu) fed by the gain."""
    chain.add_component(Component("clag", str(c_lag_fmu)))
    chain.connections.append(Connection("gain", "y", "clag", "u_in"))
    return chain


def test_both_engines_write_the_same_log_byte_for_byte(chain, c_lag_fmu, tmp_path):
    system = _mixed(chain, c_lag_fmu)
    options = {"parameters": {"gain": {"k": 3.0}, "src": {"label": "abcdef"}}, "seed": 11,
               "log_inputs": ["lag.u"]}
    logs = {engine: _log_bytes(system, tmp_path, engine, 0.5, **options) for engine in ENGINES}
    assert len(logs["fmi"]) > 1000 and logs["fmi"] == logs["in_process"]


def test_in_process_runs_pythonfmu_units_directly_and_other_fmus_through_their_binary(test_fmus, c_lag_fmu):
    for path, kind in ((test_fmus["tlag"], InProcessSlave), (c_lag_fmu, FMU2Slave)):
        info = read_interface(path)
        slave = new_instance("probe", info, engine="in_process")
        try:
            assert type(slave) is kind
        finally:
            free_instance(slave, info, failed=False)


def test_the_slave_class_is_the_one_deepest_below_fmi2slave(test_fmus):
    resources = extract_once(test_fmus["tlag"]) + "/resources"
    chosen = slave_class(resources)
    assert chosen.__name__ == "Tlag"
    assert [c.__name__ for c in chosen.__mro__][1:3] == ["UnitSlave", "Fmi2Slave"]


def test_a_unit_failing_mid_run_gives_the_same_error_and_log_under_both_engines(failing, tmp_path):
    errors, logs = {}, {}
    for engine in ENGINES:
        log = tmp_path / f"{engine}.mcap"
        with pytest.raises(RunError) as info:
            Simulation(failing, 0.1, engine=engine).run(1.0, log_path=log)
        errors[engine], logs[engine] = str(info.value), log.read_bytes()
    assert "fmi2DoStep returned fatal" in errors["fmi"] and "deliberate failure at t=0.5" in errors["fmi"]
    assert errors["in_process"] == errors["fmi"]
    assert logs["in_process"] == logs["fmi"]


def test_a_bad_parameter_gives_the_same_error_under_both_engines(chain):
    errors = {}
    for engine in ENGINES:
        with pytest.raises(RunError) as info:
            Simulation(chain, 0.1, {"lag": {"tau": float("nan")}}, engine=engine).run(0.5)
        errors[engine] = str(info.value)
    assert "'tau'" in errors["fmi"] and "not finite" in errors["fmi"]
    assert errors["in_process"] == errors["fmi"]


def test_a_unit_asking_to_end_the_run_ends_it_with_its_message_under_both_engines(test_fmus, tmp_path):
    system = System("stopping")
    system.add_component(Component("src", str(test_fmus["tsource"])))
    system.add_component(Component("stop", str(test_fmus["tstop"])))
    system.connections.append(Connection("src", "y", "stop", "u"))
    results, logs = {}, {}
    for engine in ENGINES:
        simulation = Simulation(system, 0.1, {"stop": {"note": "enough"}}, engine=engine)
        log = tmp_path / f"{engine}.mcap"
        results[engine] = simulation.run(1.0, log_path=log)
        logs[engine] = log.read_bytes()
        assert "tstop: enough at t=0.3 s" in simulation._fmu_message("stop")
    assert results["fmi"].terminated == "terminated by stop at t = 0.3 s"
    assert results["in_process"].terminated == results["fmi"].terminated
    assert logs["in_process"] == logs["fmi"]


def test_a_reused_in_process_instance_runs_like_a_fresh_one(chain):
    from master.instances import InstancePool

    table = [TimeTable("gain", "u", [0.0], [1.0])]
    fresh = Simulation(chain, 0.01, {"lag": {"tau": 0.25}}, table, engine="fmi").run(0.3)
    with InstancePool() as pool:
        simulation = Simulation(chain, 0.01, {"lag": {"tau": 0.25}}, table, instance_pool=pool,
                                engine="in_process")
        simulation.run(0.3)
        again = simulation.run(0.3)
        assert sorted(simulation.reused) == sorted(chain.components)
    assert (again.series("lag", "x") == fresh.series("lag", "x")).all()


def test_an_unknown_engine_is_refused_naming_the_choices(chain, monkeypatch):
    with pytest.raises(ValueError, match=r"engine 'fast' is not one of in_process, fmi"):
        Simulation(chain, 0.1, engine="fast")
    monkeypatch.setenv(ENGINE_ENV, "fmi")
    assert default_engine() == "fmi" and Simulation(chain, 0.1).engine == "fmi"
    monkeypatch.setenv(ENGINE_ENV, "quick")
    with pytest.raises(ValueError, match=ENGINE_ENV):
        default_engine()


def test_instantiating_again_puts_the_resources_first_on_sys_path_once(test_fmus):
    import sys

    info = read_interface(test_fmus["tgain"])
    resources = extract_once(test_fmus["tgain"]) + "/resources"
    for _ in range(3):
        slave = new_instance("again", info, engine="in_process")
        assert sys.path[0] == resources and sys.path.count(resources) == 1
        free_instance(slave, info, failed=False)


def test_boolean_string_and_integer_connections_log_the_same_under_both_engines(test_fmus, tmp_path):
    system = System("flags")
    for name in ("a", "b"):
        system.add_component(Component(name, str(test_fmus["tflags"])))
    system.connections += [Connection("a", "b_out", "b", "b_in"), Connection("a", "s_out", "b", "s_in"),
                           Connection("a", "k_out", "b", "k_in")]
    results = {}
    for engine in ENGINES:
        log = tmp_path / f"{engine}.mcap"
        results[engine] = (Simulation(system, 0.1, engine=engine).run(0.6, log_path=log), log.read_bytes())
    result, log = results["fmi"]
    assert result.string_series("b", "s_out")[-1] in ("a!!", "a!?", "a?!", "a??")
    assert set(result.series("b", "b_out")) <= {0.0, 1.0} and result.series("b", "k_out")[-1] > 6
    assert results["in_process"][1] == log

"""FMI 3.0 co-simulation FMUs (compiled from C) in the same system as FMI 2.0 ones."""

from __future__ import annotations

import json

import numpy as np
import pytest
from c_fmi3_fmu import build_c_fmi3

from master.checks import SystemCheckError
from master.interface import read_interface
from master.logging import read_log, read_metadata
from master.runner import RunError, SetupError, Simulation, StopCondition, run_system
from master.ssp import Component, Connection, System

STEP = 0.1
GAIN = 2.0
LIMIT = 0.5
PARAMETERS = {"a": {"threshold": 0.25}, "s3": {"gain": GAIN, "limit": LIMIT, "label": "three"},
              "b": {"label": "beta"}}


def _mixed(fmi2_fmu, fmi3_fmu) -> System:
    """a (FMI 2.0) -> s3 (FMI 3.0) -> b (FMI 2.0), Real, Integer, Boolean and String both ways."""
    system = System("mixed")
    for name, fmu in (("a", fmi2_fmu), ("s3", fmi3_fmu), ("b", fmi2_fmu)):
        system.add_component(Component(name, str(fmu)))
    system.connections += [
        Connection("a", "x", "s3", "u"), Connection("a", "flag", "s3", "b_in"),
        Connection("a", "count", "s3", "k_in"), Connection("s3", "y", "b", "u"),
        Connection("s3", "on", "b", "b_in"), Connection("s3", "n", "b", "k_in"),
        Connection("s3", "tag", "b", "s_in")]
    return system


def _alone(fmu) -> System:
    system = System("alone")
    system.add_component(Component("s3", str(fmu)))
    return system


def test_fmi3_model_description_is_read_with_the_master_type_names(c_fmi3_fmu):
    info = read_interface(c_fmi3_fmu)
    assert info.fmi_version == "3.0" and info.model_identifier == "CStep3"
    types = {n: (v.type, v.fmi_type) for n, v in info.variables.items() if v.causality == "output"}
    assert types == {"y": ("Real", "Float64"), "n": ("Integer", "Int32"), "on": ("Boolean", "Boolean"),
                     "echo": ("Real", "Float64"), "tag": ("String", "String")}
    assert info.feedthrough == {"y": (), "n": (), "on": (), "echo": (), "tag": ()}


def test_fmi3_unit_between_fmi2_units(c_vendor_fmu, c_fmi3_fmu, tmp_path):
    log = tmp_path / "mixed.mcap"
    result = run_system(_mixed(c_vendor_fmu, c_fmi3_fmu), 1.0, STEP, parameters=PARAMETERS, log_path=log)
    n = np.arange(len(result.times))
    t = result.times
    # y' = gain u with u = a.x = t, explicit Euler: y_n = gain h sum_{j<n} t_j = gain h^2 n (n - 1) / 2
    y = GAIN * STEP**2 * n * (n - 1) / 2
    np.testing.assert_allclose(result.series("s3", "y"), y, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(result.series("s3", "n"), n)
    np.testing.assert_array_equal(result.series("s3", "on"), y > LIMIT)
    # FMI 2.0 Boolean/Integer into FMI 3.0 Boolean/Int32: echo = k_in + 100 b_in from the previous point
    a_flag = t >= 0.25 - 1e-12
    np.testing.assert_array_equal(result.series("s3", "echo")[1:], n[:-1] + 100 * a_flag[:-1])
    # FMI 3.0 Int32/Boolean/String into FMI 2.0: echo = k_in + 10 mode_in (1) + 100 b_in
    on = y > LIMIT
    np.testing.assert_array_equal(result.series("b", "echo")[1:], n[:-1] + 10 + 100 * on[:-1])
    assert result.string_series("b", "s_out")[1:] == ["beta" if o else "three" for o in on[:-1]]
    assert on.any() and not on.all()
    frames = read_log(log)
    assert str(frames["s3"]["on"].dtype) == "bool" and frames["s3"]["tag"].tolist() == ["three"] * len(n)
    components = json.loads(read_metadata(log)["components"])
    assert components["s3"]["guid"] == read_interface(c_fmi3_fmu).guid


def test_fmi3_unit_asking_to_terminate_ends_the_run_cleanly(c_fmi3_fmu, tmp_path):
    log = tmp_path / "terminate.mcap"
    result = run_system(_alone(c_fmi3_fmu), 2.0, STEP, parameters={"s3": {"stop_time": 0.3}}, log_path=log)
    assert result.terminated == "terminated by s3 at t = 0.3 s"
    assert result.times[-1] == pytest.approx(0.3)
    assert read_metadata(log)["status"] == "terminated"


def test_fmi3_early_return_is_refused_by_name(c_fmi3_fmu):
    with pytest.raises(RunError, match=r"unit 's3' failed at t=0.2 s: fmi3DoStep returned early \(early "
                                       r"return is not supported"):
        run_system(_alone(c_fmi3_fmu), 1.0, STEP, parameters={"s3": {"early_time": 0.2}})


def test_fmi3_failure_quotes_the_fmu_log_message(c_fmi3_fmu):
    with pytest.raises(RunError) as caught:
        run_system(_alone(c_fmi3_fmu), 1.0, STEP, parameters={"s3": {"fail_time": 0.2}})
    assert "fmi3DoStep returned error" in str(caught.value)
    assert caught.value.fmu_message == "s3: y = 0 too large at t=0.2"


@pytest.mark.parametrize(("extra", "variable", "reason"), [
    ("float32", "f32", "FMI 3.0 type Float32 is not supported (supported: Float64, Int32, Boolean, String)"),
    ("array", "vec", "FMI 3.0 arrays are not supported (scalar variables only)"),
    ("clock", "tick", "FMI 3.0 clocks are not supported"),
])
def test_unsupported_fmi3_features_are_named_with_unit_and_variable(c_fmi3_dir, c_vendor_fmu, tmp_path,
                                                                    extra, variable, reason):
    fmu = build_c_fmi3(c_fmi3_dir, (extra,))
    system = _alone(fmu)
    system.add_component(Component("b", str(c_vendor_fmu)))
    # not connected: the run goes on and says the output is not logged (check report and log)
    simulation = Simulation(system, STEP)
    assert f"s3: output '{variable}' ({read_interface(fmu).variables[variable].fmi_type}) is not logged: " \
           f"{reason}" in simulation.report.warnings
    simulation.run(0.2, tmp_path / "run.mcap")
    assert json.loads(read_metadata(tmp_path / "run.mcap")["not_logged"]) == {"s3": {variable: reason}}
    # connected: refused before the run, naming the unit, the variable and the feature
    system.connections.append(Connection("s3", variable, "b", "u"))
    with pytest.raises(SystemCheckError, match=rf"s3: '{variable}' cannot be connected: {reason}".replace(
            "(", r"\(").replace(")", r"\)")) as caught:
        Simulation(system, STEP)
    assert "library" not in str(caught.value)


def test_pooled_fmi3_instance_is_reset_and_gives_the_same_run(c_vendor_fmu, c_fmi3_fmu):
    from master.instances import InstancePool

    with InstancePool() as pool:
        simulation = Simulation(_mixed(c_vendor_fmu, c_fmi3_fmu), STEP, PARAMETERS, instance_pool=pool)
        first = simulation.run(1.0)
        second = simulation.run(1.0)
        assert simulation.reused == ["a", "s3", "b"] and len(pool) == 3
    for unit in first.data:
        np.testing.assert_array_equal(second.data[unit], first.data[unit])


def test_unsupported_fmi3_output_in_a_stop_condition_is_named(c_fmi3_dir):
    system = _alone(build_c_fmi3(c_fmi3_dir, ("float32",)))
    with pytest.raises(SetupError, match=r"s3: 'f32' cannot be used \(stop condition 'high'\): FMI 3.0 type "
                                         r"Float32 is not supported"):
        Simulation(system, STEP, stops=[StopCondition("s3", "f32", above=1.0, reason="high")])


def test_fmu_without_a_binary_for_this_platform_says_which_it_has(c_fmi3_fmu, tmp_path):
    import zipfile

    windows_only = tmp_path / "CStep3.fmu"
    with zipfile.ZipFile(c_fmi3_fmu) as source, zipfile.ZipFile(windows_only, "w") as target:
        for item in source.infolist():
            name = item.filename.replace("x86_64-linux/CStep3.so", "x86_64-windows/CStep3.dll")
            target.writestr(name, source.read(item))
    with pytest.raises(RunError, match=r"unit 's3' failed at t=0 s: fmi3InstantiateCoSimulation failed: "
                                       r"CStep3.fmu \(FMI 3.0\) has no binary for platform x86_64-linux .*; "
                                       r"it has: x86_64-windows"):
        run_system(_alone(windows_only), 0.1, STEP)

"""Boolean, String and Enumeration variables of an FMU compiled from C: connections, values, the log."""

from __future__ import annotations

import numpy as np
import pytest

from master.checks import SystemCheckError
from master.logging import read_log, read_metadata
from master.runner import Simulation, StopCondition, run_system
from master.ssp import Component, Connection, ParameterBinding, ParameterValue, System, read_ssd, write_ssd

STEP = 0.1
PARAMETERS = {"a": {"threshold": 0.25, "b_in": True, "label": "alpha"},
              "b": {"label": "beta", "threshold": 10.0}}


def test_every_output_type_is_connected_and_recorded(vendor_pair):
    result = run_system(vendor_pair, 1.0, STEP, parameters=PARAMETERS)
    k = np.arange(len(result.times))
    assert result.columns["a"] == ["x", "echo", "count", "mode", "flag"]
    np.testing.assert_allclose(result.series("a", "x"), result.times, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(result.series("a", "count"), k)
    np.testing.assert_array_equal(result.series("a", "mode"), 1 + k % 3)  # Enumeration Mode: 1, 2, 3
    a_flag = result.series("a", "flag")
    np.testing.assert_array_equal(a_flag, result.times >= 0.25 - 1e-12)
    # b steps from the inputs set at the previous point: mode (Enumeration) into mode_in and, as an
    # Integer, into k_in; flag (Boolean) into b_in: echo = k_in + 10 mode_in + 100 b_in
    a_mode = result.series("a", "mode")
    np.testing.assert_array_equal(result.series("b", "echo")[1:], 11 * a_mode[:-1] + 100 * a_flag[:-1])
    # Strings: a passes its label (b_in is true), b its label once a's flag reached it, else a's string
    assert result.string_series("a", "s_out") == ["alpha"] * len(k)
    b_strings = result.string_series("b", "s_out")
    assert b_strings[1:] == ["beta" if f else "alpha" for f in a_flag[:-1]]
    assert "beta" in b_strings and "alpha" in b_strings


def test_log_gives_every_type_back_with_its_dtype(vendor_pair, tmp_path):
    log = tmp_path / "vendor.mcap"
    result = run_system(vendor_pair, 1.0, STEP, parameters=PARAMETERS, log_path=log)
    frames = read_log(log)
    assert set(frames) == {"a", "b"}  # the String channels are merged into their unit's frame
    a = frames["a"]
    assert list(a.columns) == ["time", "x", "echo", "count", "mode", "flag", "s_out"]
    assert {c: str(a[c].dtype) for c in a.columns} == {
        "time": "float64", "x": "float64", "echo": "float64", "count": "float64", "mode": "int64",
        "flag": "bool", "s_out": "object"}
    np.testing.assert_array_equal(frames["b"]["flag"].to_numpy(), result.series("b", "flag").astype(bool))
    assert frames["b"]["s_out"].tolist() == result.string_series("b", "s_out")
    assert frames["a"]["mode"].tolist() == result.series("a", "mode").astype(int).tolist()
    assert read_metadata(log)["status"] == "completed"


def test_enumeration_by_item_name_and_string_from_ssd_binding(c_vendor_fmu, tmp_path):
    system = System("one")
    binding = ParameterBinding([ParameterValue("label", "String", "from the ssd"),
                                ParameterValue("b_in", "Boolean", True),
                                ParameterValue("mode_in", "Integer", 2)])
    system.add_component(Component("a", str(c_vendor_fmu), bindings=[binding]))
    ssd = read_ssd(write_ssd(system, tmp_path / "one.ssd"))  # through the file: ssv:String, ssv:Boolean, ...
    bound = run_system(ssd, 0.2, STEP)
    np.testing.assert_array_equal(bound.series("a", "echo")[1:], [120.0, 120.0])  # 10 x climb (2) + 100 b_in
    assert bound.string_series("a", "s_out")[-1] == "from the ssd"
    # the run's parameters override the binding; an Enumeration by item name (cruise = 3)
    result = run_system(ssd, 0.2, STEP, parameters={"a": {"mode_in": "cruise", "k_in": 4}})
    np.testing.assert_array_equal(result.series("a", "echo")[1:], [134.0, 134.0])


def test_stop_condition_on_a_boolean_output(vendor_pair):
    result = run_system(vendor_pair, 1.0, STEP, parameters=PARAMETERS,
                        stops=[StopCondition("a", "flag", above=0.5, reason="flag raised")])
    assert result.times[-1] == pytest.approx(0.3)
    assert result.stopped.startswith("flag raised: a.flag = 1 > 0.5")


@pytest.mark.parametrize(("connection", "message"), [
    (Connection("a", "flag", "b", "u"), r"a.flag -> b.u: type Boolean does not match Real \(a Boolean "
                                        r"output drives Boolean inputs\)"),
    (Connection("a", "count", "b", "mode_in"), r"type Integer does not match Enumeration"),
    (Connection("a", "s_out", "b", "k_in"), r"type String does not match Integer"),
    (Connection("a", "x", "b", "s_in"), r"type Real does not match String"),
])
def test_connections_of_mismatched_types_are_refused(c_vendor_fmu, connection, message):
    system = System("bad")
    for name in ("a", "b"):
        system.add_component(Component(name, str(c_vendor_fmu)))
    system.connections.append(connection)
    with pytest.raises(SystemCheckError, match=message):
        Simulation(system, STEP)


@pytest.mark.parametrize(("values", "message"), [
    ({"mode_in": "descent"}, r"a: 'mode_in' is an Enumeration; run parameter value 'descent' is not one "
                             r"of its items \(idle=1, climb=2, cruise=3\)"),
    ({"mode_in": 7}, r"value 7 is not one of its items"),
    ({"b_in": 2}, r"a: 'b_in' is Boolean; run parameter value 2 is not 0, 1, true or false"),
    ({"label": 3}, r"a: 'label' is String; run parameter value 3 does not fit"),
    ({"mode_in": True}, r"a: 'mode_in' is Enumeration; run parameter value True does not fit"),
])
def test_bad_values_of_the_new_types_name_unit_variable_and_value(c_vendor_fmu, values, message):
    system = System("one")
    system.add_component(Component("a", str(c_vendor_fmu)))
    with pytest.raises(SystemCheckError, match=message):
        Simulation(system, STEP, parameters={"a": values})


def test_units_without_discrete_variables_keep_the_real_fast_path(chain):
    simulation = Simulation(chain, 0.01)
    units = simulation._instantiate()
    try:
        simulation._record = False
        simulation._layout(units, 1)
        assert not any(u.discrete_in or u.discrete_out for u in units.values())
    finally:
        simulation._shutdown(units, None)


def test_log_with_string_channels_is_read_by_the_mcap_package(vendor_pair, tmp_path):
    import json

    from mcap.reader import make_reader

    log = tmp_path / "vendor.mcap"
    run_system(vendor_pair, 1.0, STEP, parameters=PARAMETERS, log_path=log)
    with open(log, "rb") as stream:
        reader = make_reader(stream)
        topics = {c.topic: c for c in reader.get_summary().channels.values()}
        strings = [json.loads(m.data) for _, c, m in reader.iter_messages(topics=["b/strings"])]
    assert set(topics) == {"a", "b", "a/strings", "b/strings"}
    assert json.loads(topics["a"].metadata["types"]) == ["Real", "Real", "Integer", "Enumeration", "Boolean"]
    assert [s["s_out"] for s in strings] == ["alpha", "beta"]  # written only where the value changes
    assert strings[1]["time"] == pytest.approx(0.4)  # b sees a's flag (raised at 0.3) one step later


def test_logging_a_discrete_input_is_refused_not_dropped(vendor_pair):
    from master.runner import SetupError

    with pytest.raises(SetupError, match=r"b: logged input 'b_in' is Boolean; only Real inputs are logged"):
        Simulation(vendor_pair, STEP, log_inputs=["b.b_in", "b.u"])

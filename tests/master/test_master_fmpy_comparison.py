"""The master against fmpy's own co-simulation loop (``fmpy.simulate_fmu``) on the same FMUs.

fmpy's loop for one FMU: apply the inputs at t, ``fmi2DoStep(t, h)``, record the outputs at
t + h (plus one record after initialization). Ours per communication point: set the inputs at t,
read and record the outputs at t, step. For a unit without direct feedthrough (a state output
only changes in ``fmi2DoStep``) both record the same values at the same times: equal to round-off.
For a direct-feedthrough output fmpy records at t + h the output computed from the inputs of t
(its next inputs are applied only before the next step), while we record it from the inputs of
t + h: fmpy's trajectory is ours shifted by exactly one step.

pythonfmu FMUs run in fmpy through an instance of :func:`master.instances.new_instance` (given
to ``simulate_fmu`` as ``fmu_instance``): fmpy's own instance would be released with
``freeInstance()``, which unloads the library, and pythonfmu does not survive that in a process
whose interpreter lives on (docs/third_party_tools.md).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from master.instances import extract_once, free_instance, new_instance
from master.interface import read_interface
from master.runner import TimeTable, run_system
from master.ssp import Component, Connection, System

H, DURATION = 0.01, 1.0
TIMES = H * np.arange(int(round(DURATION / H)) + 1)


def _fmpy_run(fmu: Path, inputs: dict[str, np.ndarray], start_values: dict[str, float],
              outputs: list[str]) -> np.ndarray:
    """``fmpy.simulate_fmu`` in co-simulation at step H with inputs sampled at every TIMES point."""
    signals = np.array(list(zip(TIMES, *inputs.values(), strict=True)),
                       dtype=[("time", np.float64)] + [(name, np.float64) for name in inputs])
    info = read_interface(fmu)
    if not info.generation_tool.startswith("PythonFMU"):
        return simulate_fmu(str(fmu), fmi_type="CoSimulation", start_time=0.0, stop_time=DURATION,
                            output_interval=H, input=signals, start_values=start_values, output=outputs)
    slave = new_instance(f"fmpy_{info.model_identifier}", info)
    try:
        return simulate_fmu(extract_once(info.path), fmi_type="CoSimulation", start_time=0.0,
                            stop_time=DURATION, output_interval=H, input=signals,
                            start_values=start_values, output=outputs, fmu_instance=slave)
    finally:
        free_instance(slave, info, failed=False)


def _alone(name: str, fmu: Path) -> System:
    system = System(f"{name}_alone")
    system.add_component(Component(name, str(fmu)))
    return system


def test_the_c_lag_in_a_system_matches_fmpy_alone_to_round_off(test_fmus, c_lag_fmu):
    """Same values: the lag has no feedthrough and both loops give it u(t) before the step t -> t+h."""
    system = System("src_lag")
    system.add_component(Component("src", str(test_fmus["tsource"])))
    system.add_component(Component("lag", str(c_lag_fmu)))
    system.connections.append(Connection("src", "y", "lag", "u_in"))
    ours = run_system(system, DURATION, H, {"lag": {"tau": 0.2}})
    u = ours.series("src", "y")
    theirs = _fmpy_run(c_lag_fmu, {"u_in": u}, {"tau": 0.2}, ["x_out"])
    np.testing.assert_allclose(theirs["time"], ours.times, atol=1e-12)
    x = ours.series("lag", "x_out")
    np.testing.assert_allclose(theirs["x_out"], x, rtol=0, atol=1e-14)
    assert np.ptp(x) > 1.0  # a moving signal


@pytest.fixture(scope="module")
def controls_fmu(build_fmu) -> Path:
    return build_fmu("controls")


@pytest.fixture(scope="module")
def atmosphere_fmu(build_fmu) -> Path:
    return build_fmu("atmosphere")


def test_controls_alone_match_fmpy_to_round_off(controls_fmu):
    """A column step and a wheel ramp through the rate-limited surfaces (state outputs): same values."""
    column = np.where(TIMES >= 0.3, 0.8, 0.0)
    wheel = np.clip(2.0 * TIMES - 0.5, -1.0, 1.0)
    tables = [TimeTable("controls", "column", list(TIMES), list(column)),
              TimeTable("controls", "wheel", list(TIMES), list(wheel))]
    start = {"V_tas": 200.0}
    ours = run_system(_alone("controls", controls_fmu), DURATION, H, {"controls": start}, timetables=tables)
    outputs = ["elevator", "aileron_left_inboard", "spoiler_1"]
    theirs = _fmpy_run(controls_fmu, {"column": column, "wheel": wheel}, start, outputs)
    for name in outputs:
        np.testing.assert_allclose(theirs[name], ours.series("controls", name), rtol=0, atol=1e-14,
                                   err_msg=name)
    elevator = ours.series("controls", "elevator")
    assert np.ptp(elevator) > 0.1 and np.ptp(np.diff(elevator)) > 0  # moving, rate limit reached


def test_the_atmosphere_feedthrough_is_shifted_by_exactly_one_step_in_fmpy(atmosphere_fmu):
    """rho(pos_down) is direct feedthrough: fmpy records it at t+h from the inputs of t."""
    pos_down = -3000.0 + 2000.0 * TIMES
    tables = [TimeTable("atmosphere", "pos_down", list(TIMES), list(pos_down))]
    ours = run_system(_alone("atmosphere", atmosphere_fmu), DURATION, H, timetables=tables)
    theirs = _fmpy_run(atmosphere_fmu, {"pos_down": pos_down}, {}, ["rho", "temperature"])
    for name in ("rho", "temperature"):
        mine = ours.series("atmosphere", name)
        assert theirs[name][0] == mine[0]  # both after initialization with the inputs of t0
        np.testing.assert_allclose(theirs[name][1:], mine[:-1], rtol=1e-15, atol=0, err_msg=name)
        step_change = np.min(np.abs(np.diff(mine)))
        assert np.max(np.abs(theirs[name][1:] - mine[1:])) >= step_change > 0  # unshifted: they differ

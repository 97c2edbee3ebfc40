"""The FMUs and the packed system under masters other than ours.

* each FMU alone under ``fmpy.simulate_fmu`` from its default values (the CR-2144 FC2 approach
  of upset_common.signals), a few seconds, every output finite;
* the packed system (``default.ssp``, as ``upset build`` writes it) under fmpy's SSP simulation
  and under libcosim (libcosimpy, in a subprocess: it must not share the process, and so the
  Python interpreter pythonfmu runs in, with this master);
* the seven units as one FMU container made from ``default.ssp`` by FMU Manipulation Toolbox
  (``fmu-manipulation-toolbox``, extra ``thirdparty``), run in fmpy (in a subprocess as well);
* a bad input value under fmpy: the message names unit and variable (the FMI status is fmi2Fatal,
  not fmi2Error: a known limitation, see the xfail).
"""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from fmpy import simulate_fmu

from upset.system_file import DEFAULT_SSD, write_system_ssp
from upset_common.signals import DEFAULT_FLIGHT_CONDITION

UNITS = ("atmosphere", "eom", "aero", "propulsion", "controls", "mda", "pilot")
STEP = 0.01


def _text(message) -> str:
    return message.decode() if isinstance(message, bytes) else str(message)


@pytest.fixture(scope="module")
def default_ssp(default_ssd, tmp_path_factory):
    """default.ssp packed from the freshly built FMUs, with libcosim's step annotation."""
    return write_system_ssp(DEFAULT_SSD, tmp_path_factory.mktemp("ssp") / "default.ssp", step=STEP)


@pytest.mark.parametrize("unit", UNITS)
def test_each_fmu_runs_alone_from_its_defaults_under_fmpy(build_fmu, unit):
    messages: list[str] = []
    result = simulate_fmu(str(build_fmu(unit)), stop_time=2.0, step_size=STEP, output_interval=STEP,
                          logger=lambda *args: messages.append(_text(args[-1])))
    assert len(result) == int(round(2.0 / STEP)) + 1
    for name in result.dtype.names:
        assert np.all(np.isfinite(result[name])), f"{unit}.{name} not finite; log: {messages[-3:]}"


def test_the_eom_alone_starts_in_the_default_flight_condition(build_fmu):
    result = simulate_fmu(str(build_fmu("eom")), stop_time=0.5, step_size=STEP,
                          output=["V_tas", "alpha", "theta", "altitude"])
    start = DEFAULT_FLIGHT_CONDITION
    assert result["V_tas"][0] == pytest.approx(start.V_tas)
    assert result["alpha"][0] == pytest.approx(start.alpha)
    assert result["theta"][0] == pytest.approx(start.alpha)
    assert result["altitude"][0] == pytest.approx(start.height)


@pytest.mark.xfail(strict=True, reason="fmpy.ssp.simulate_ssp sets every connector to 0.0 before the "
                   "first doStep and never reads outputs after initialization, so the first step of "
                   "aero and propulsion sees V_tas = 0 and rho = 0 (outside rho's range [0.01, 2]); it "
                   "also applies no ParameterBindings of the .ssd and no unit conversions")
def test_fmpy_ssp_simulation_runs_the_packed_system(default_ssp):
    from fmpy.ssp.simulation import simulate_ssp

    result = simulate_ssp(str(default_ssp), stop_time=0.5, step_size=STEP)
    assert np.all(np.isfinite(result["eom.V_tas"]))


_LIBCOSIM_SCRIPT = textwrap.dedent("""
    import json, sys
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    NS = 1_000_000_000
    duration, step = float(sys.argv[2]), float(sys.argv[3])
    steps = int(round(duration / step))
    execution = CosimExecution.from_ssp_file(sys.argv[1])
    series = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(series)
    index = execution.slave_index_from_instance_name("eom")
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    names = ("V_tas", "altitude", "alpha", "theta")
    for name in names:
        series.start_time_series(index, refs[name], CosimVariableType.REAL)
    out = {"ok": bool(execution.simulate_until(int(round(duration * NS))))}
    for name in names:
        times, _steps, values = series.time_series_real_samples(index, refs[name], 0, steps + 1)
        out[name] = [float(v) for v in values]
        out["time"] = [t / NS for t in times]
    print("RESULT " + json.dumps(out))
""")


def test_libcosim_runs_the_packed_system_from_the_defaults(default_ssp):
    pytest.importorskip("libcosimpy")
    duration = 2.0
    command = [sys.executable, "-c", _LIBCOSIM_SCRIPT, str(default_ssp), str(duration), str(STEP)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    lines = [line for line in done.stdout.splitlines() if line.startswith("RESULT ")]
    assert done.returncode == 0 and lines, done.stderr[-2000:] + done.stdout[-2000:]
    out = json.loads(lines[-1].removeprefix("RESULT "))
    assert out["ok"]
    assert out["time"][-1] > duration - 1.5 * STEP
    start = DEFAULT_FLIGHT_CONDITION
    assert out["V_tas"][0] == pytest.approx(start.V_tas)
    assert out["altitude"][0] == pytest.approx(start.height)
    # untrimmed, the airplane flies on from the FC2 approach: finite, near the start in 2 s
    for name in ("V_tas", "altitude", "alpha", "theta"):
        assert all(math.isfinite(v) for v in out[name]), name
    assert abs(out["V_tas"][-1] - start.V_tas) < 10.0
    assert abs(out["altitude"][-1] - start.height) < 50.0


_CONTAINER_SCRIPT = textwrap.dedent("""
    import json, sys
    from pathlib import Path
    import numpy as np
    from fmpy import simulate_fmu
    from fmu_manipulation_toolbox.assembly import Assembly
    folder, duration, step = Path(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
    Assembly("default.ssp", fmu_directory=folder, default_step_size=step).make_fmu()
    names = ["eom.V_tas", "eom.altitude", "eom.alpha", "eom.theta"]
    result = simulate_fmu(str(folder / "default.fmu"), stop_time=duration, step_size=step,
                          output_interval=step, output=names)
    out = {name: [float(v) for v in result[name]] for name in names}
    out["time"] = [float(t) for t in result["time"]]
    print("RESULT " + json.dumps(out))
""")


def test_an_fmu_container_of_the_seven_units_runs_in_fmpy(default_ssp, tmp_path):
    pytest.importorskip("fmu_manipulation_toolbox")
    shutil.copy(default_ssp, tmp_path / "default.ssp")
    duration = 1.0
    command = [sys.executable, "-c", _CONTAINER_SCRIPT, str(tmp_path), str(duration), str(STEP)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    lines = [line for line in done.stdout.splitlines() if line.startswith("RESULT ")]
    assert done.returncode == 0 and lines, done.stderr[-2000:] + done.stdout[-2000:]
    out = json.loads(lines[-1].removeprefix("RESULT "))
    assert out["time"][-1] == pytest.approx(duration)
    start = DEFAULT_FLIGHT_CONDITION
    assert out["eom.V_tas"][0] == pytest.approx(start.V_tas)
    assert out["eom.altitude"][0] == pytest.approx(start.height)
    for name in ("eom.V_tas", "eom.altitude", "eom.alpha", "eom.theta"):
        assert all(math.isfinite(v) for v in out[name]), name
    assert abs(out["eom.V_tas"][-1] - start.V_tas) < 10.0      # untrimmed: near the start after 1 s
    assert out["eom.V_tas"][1] != out["eom.V_tas"][0]           # and moving


def _bad_step_status(build_fmu) -> tuple[int, str]:
    """Propulsion under fmpy with V_tas ramping to 1000 m/s (outside [0, 450]): the FMI status of the
    call that refuses it and the FMU's log."""
    from fmpy.fmi1 import FMICallException

    messages: list[str] = []
    signal = np.array([(0.0, 80.0), (0.049, 80.0), (0.05, 1000.0), (1.0, 1000.0)],
                      dtype=[("time", float), ("V_tas", float)])
    with pytest.raises(FMICallException) as error:
        simulate_fmu(str(build_fmu("propulsion")), stop_time=0.2, step_size=STEP, input=signal,
                     debug_logging=True, logger=lambda *args: messages.append(_text(args[-1])))
    return error.value.status, " ".join(messages)


def test_a_bad_input_value_is_refused_with_a_message_naming_unit_and_variable(build_fmu):
    status, log = _bad_step_status(build_fmu)
    assert status >= 3                                     # fmi2Error or worse: the value is refused
    assert re.search(r"propulsion: input 'V_tas' = \d+ m/s outside its physical range \[0, 450\]", log)


@pytest.mark.xfail(strict=True, reason="pythonfmu 0.7's binary turns every Python exception into "
                   "pythonfmu::fatal_error, i.e. fmi2Fatal; a Python facade cannot return fmi2Error "
                   "(do_step returning False gives fmi2Discard, not fmi2Error)")
def test_a_bad_input_value_is_fmi2_error_not_fatal(build_fmu):
    status, _log = _bad_step_status(build_fmu)
    assert status == 3

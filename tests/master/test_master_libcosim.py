"""The same system under a third-party master: libcosim (libcosimpy) reading the .ssp we write.

libcosim's fixed-step algorithm is Jacobi-like: every unit steps from t to t+h with the inputs
copied from outputs read *after* the previous step, so a connection into a feedthrough unit adds
one step of delay (our Gauss-Seidel order adds none).  In the chain src (state) -> gain
(feedthrough) -> lag (state), libcosim's lag trajectory is ours delayed by exactly one step: the
unshifted difference is at most about one step's change of the signal, the shifted one is
round-off.  See docs/third_party_tools.md.
"""

from __future__ import annotations

import numpy as np
import pytest

libcosimpy = pytest.importorskip("libcosimpy")

from libcosimpy.CosimEnums import CosimVariableType  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402

from master.runner import run_system  # noqa: E402
from master.ssp import ParameterBinding, ParameterValue, write_ssp  # noqa: E402
from upset.system_file import libcosim_annotation  # noqa: E402

STEP, DURATION = 0.01, 2.0
NS = 1_000_000_000


def _libcosim_run(ssp, component: str, variable: str, steps: int) -> tuple[np.ndarray, np.ndarray]:
    execution = CosimExecution.from_ssp_file(str(ssp))
    series = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(series)
    index = execution.slave_index_from_instance_name(component)
    references = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    series.start_time_series(index, references[variable], CosimVariableType.REAL)
    execution.simulate_until(int(round(DURATION * NS)))
    times, _steps, values = series.time_series_real_samples(index, references[variable], 0, steps + 1)
    return np.array(times) / NS, np.array(values)


def test_libcosim_runs_our_ssp_and_matches_within_the_jacobi_delay(chain, tmp_path):
    chain.components["lag"].bindings.append(ParameterBinding([ParameterValue("tau", "Real", 0.2)]))
    ssp = write_ssp(chain, tmp_path / "chain.ssp", [libcosim_annotation(STEP)])
    steps = int(round(DURATION / STEP))
    theirs_t, theirs_x = _libcosim_run(ssp, "lag", "x", steps)
    ours = run_system(chain, DURATION, STEP)
    ours_x = ours.series("lag", "x")
    n = min(len(theirs_t), len(ours.times))
    assert n > steps // 2
    np.testing.assert_allclose(theirs_t[:n], ours.times[:n], atol=1e-9)
    # the binding (tau = 0.2 from the .ssp) reached the FMU in libcosim as in ours
    step_change = np.max(np.abs(np.diff(ours_x)))
    error = np.abs(theirs_x[:n] - ours_x[:n])
    assert np.max(error) < 3.0 * step_change
    # shifted by one step (the Jacobi delay of the gain -> lag connection: libcosim reads gain.y
    # after the step, when gain has not yet seen src.y(t)), the trajectories are identical
    shifted = np.max(np.abs(theirs_x[1:n] - ours_x[:n - 1]))
    assert shifted < 1e-12 * max(1.0, np.max(np.abs(ours_x)))
    assert np.ptp(ours_x) > 1.0  # the comparison is on a moving signal


# --------------------------------------------------------------------------- one process, real units
ONE_PROCESS = '''
import json, sys
from libcosimpy.CosimExecution import CosimExecution
from master.runner import run_system

order, ssd, ssp = sys.argv[1], sys.argv[2], sys.argv[3]
start = {"eom": {"init_V_tas": 200.0, "init_altitude": 3000.0}}
ours = None
for who in order.split(","):
    if who == "libcosim":
        execution = CosimExecution.from_ssp_file(ssp)
        assert execution.simulate_until(int(0.1e9))
        del execution
    else:
        ours = run_system(ssd, 0.1, 0.01, start)
print(json.dumps({f"{unit}.{name}": ours.series(unit, name).tolist()
                  for unit, name in (("eom", "altitude"), ("mda", "leg_1"), ("aero", "CL"))}))
'''
SIGNALS = (("eom", "altitude"), ("mda", "leg_1"), ("aero", "CL"))
UNITS = ("atmosphere", "eom", "aero", "propulsion", "controls", "mda", "pilot")


@pytest.fixture(scope="module")
def default_system_ssp(build_fmu, tmp_path_factory):
    """The default system as .ssp for libcosim, the EOM started at 200 m/s and 3,000 m."""
    from master.ssp import read_ssd
    from upset.system_file import DEFAULT_SSD

    for unit in UNITS:
        build_fmu(unit)
    system = read_ssd(DEFAULT_SSD)
    system.components["eom"].bindings.append(ParameterBinding(
        [ParameterValue("init_V_tas", "Real", 200.0), ParameterValue("init_altitude", "Real", 3000.0)]))
    ssp = write_ssp(system, tmp_path_factory.mktemp("ssp") / "default.ssp", [libcosim_annotation(0.01)])
    return DEFAULT_SSD, ssp


@pytest.mark.parametrize("order", ["libcosim,ours", "ours,libcosim"])
def test_libcosim_and_our_master_share_a_process_on_the_real_units(default_system_ssp, tmp_path, order):
    """Exit status 0 and our trajectories unchanged, whichever runs first.

    Two hazards of one process are handled by master.instances: pythonfmu's double release of
    its interpreter state at exit (in libcosim's copies of the libraries as in ours), and the
    modules libcosim's copy left in sys.modules after removing its extraction folder (our
    instances would run them: the motion platform found no parameter sets there).
    """
    import json
    import os
    import subprocess
    import sys

    from upset.build import PROJECT_ROOT

    ssd, ssp = default_system_ssp
    script = tmp_path / "both.py"
    script.write_text(ONE_PROCESS)
    env = dict(os.environ, PYTHONPATH=str(PROJECT_ROOT))
    done = subprocess.run([sys.executable, str(script), order, str(ssd), str(ssp)], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    shared = json.loads(done.stdout.strip().splitlines()[-1])
    alone = run_system(ssd, 0.1, 0.01, {"eom": {"init_V_tas": 200.0, "init_altitude": 3000.0}})
    for unit, name in SIGNALS:
        assert shared[f"{unit}.{name}"] == alone.series(unit, name).tolist(), f"{unit}.{name}"

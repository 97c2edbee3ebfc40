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

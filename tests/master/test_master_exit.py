"""A plain script that runs the seven-unit default system exits with status 0, every time.

pythonfmu 0.7 keeps one process-wide interpreter state per FMU library in a namespace-scope
``std::shared_ptr``; at process exit its C++ static destructor releases it, then the library's
destructor (``onLibraryUnload`` -> ``finalizePythonInterpreter``) releases the destroyed object a
second time, decrementing a reference count inside a freed heap chunk. glibc then aborts in a
later ``free`` (``free(): corrupted unsorted chunks``, in libgfortran's ``close_units``) in most
runs. The master empties that state at interpreter exit
(:func:`master.instances.release_fmu_library_states`), so both releases find it empty.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from master.build import PROJECT_ROOT
from master.instances import loaded_fmu_libraries, release_fmu_library_states
from master.runner import run_system
from master.ssp import Component, Connection, System
from master.system_file import DEFAULT_SSD

UNITS = ("atmosphere", "eom", "aero", "propulsion", "controls", "mda", "pilot")
RUNS = 20
SCENARIO = PROJECT_ROOT / "scenarios" / "s1_nagoya_deep_stall.toml"
HAS_API = importlib.util.find_spec("master.api") is not None

SCRIPT = textwrap.dedent('''
    import sys
    from pathlib import Path

    from master.runner import Simulation, run_system
    from master.ssp import read_ssd

    ssd, out = sys.argv[1], Path(sys.argv[2])
    start = {"eom": {"init_V_tas": 200.0, "init_altitude": 3000.0}}
    result = run_system(ssd, 0.1, 0.01, start)
    assert result.steps == 10, result.steps
    Simulation(read_ssd(ssd), 0.01, start).run(0.05, out / "sim.mcap")
    if len(sys.argv) > 3:
        from master import api

        api.run(sys.argv[3], out / "api.mcap", duration=0.1, trim=False)
    print("finished")
''')


@pytest.fixture(scope="module")
def default_ssd(build_fmu) -> Path:
    for unit in UNITS:
        build_fmu(unit)
    return DEFAULT_SSD


def test_a_script_running_the_default_system_exits_cleanly_every_time(default_ssd, tmp_path):
    script = tmp_path / "fly.py"
    script.write_text(SCRIPT)
    env = dict(os.environ, PYTHONPATH=str(PROJECT_ROOT))
    arguments = [sys.executable, str(script), str(default_ssd), str(tmp_path)]
    if HAS_API:
        arguments.append(str(SCENARIO))
    failures = []
    for run in range(RUNS):
        done = subprocess.run(arguments, cwd=tmp_path, env=env, capture_output=True, text=True,
                              timeout=300)
        if done.returncode != 0 or "finished" not in done.stdout:
            failures.append(f"run {run}: exit code {done.returncode}: {done.stderr[-400:]}")
    assert not failures, f"{len(failures)} of {RUNS} runs failed:\n" + "\n".join(failures)


def test_the_exit_release_finds_the_fmu_libraries_and_runs_stay_correct_after_it(test_fmus):
    system = System("one")
    system.add_component(Component("src", str(test_fmus["tsource"])))
    system.add_component(Component("gain", str(test_fmus["tgain"])))
    system.connections.append(Connection("src", "y", "gain", "u"))
    before = run_system(system, 0.5, 0.1)
    libraries = loaded_fmu_libraries()
    assert any(Path(p).name == "Tsource.so" for p in libraries), libraries
    assert release_fmu_library_states() >= 2
    # a later instantiation builds a fresh interpreter state: the next run is the same
    after = run_system(system, 0.5, 0.1)
    assert (after.series("gain", "y") == before.series("gain", "y")).all()

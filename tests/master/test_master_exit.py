"""A plain script that runs the seven-unit default system exits with status 0, every time.

pythonfmu 0.7 keeps one process-wide interpreter state per FMU library in a namespace-scope
``std::shared_ptr``; at process exit its C++ static destructor releases it, then the library's
destructor (``onLibraryUnload`` -> ``finalizePythonInterpreter``) releases the destroyed object a
second time, decrementing a reference count inside a freed heap chunk. glibc then aborts in a
later ``free`` (``free(): corrupted unsorted chunks``, in libgfortran's ``close_units``) in most
runs. The master empties that state at interpreter exit
(:func:`master.instances.release_fmu_library_states`), so both releases find it empty. These runs
use the ``fmi`` engine: the in-process engine loads no FMU library.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from master.instances import ENGINE_ENV, loaded_fmu_libraries, release_fmu_library_states
from master.runner import Simulation
from master.ssp import Component, Connection, System
from upset.build import PROJECT_ROOT
from upset.system_file import DEFAULT_SSD

UNITS = ("atmosphere", "eom", "aero", "propulsion", "controls", "mda", "pilot")
RUNS = 20
SCENARIO = PROJECT_ROOT / "scenarios" / "s1_nagoya_deep_stall.toml"
HAS_API = importlib.util.find_spec("upset.api") is not None

#: each fresh process flies the default system for 0.1 s one way: runner, Simulation, scenario API
SCRIPT = textwrap.dedent('''
    import sys
    from pathlib import Path

    way, ssd, out = sys.argv[1], sys.argv[2], Path(sys.argv[3])
    start = {"eom": {"init_V_tas": 200.0, "init_altitude": 3000.0}}
    if way == "run_system":
        from master.runner import run_system

        assert run_system(ssd, 0.1, 0.01, start).steps == 10
    elif way == "simulation":
        from master.runner import Simulation
        from master.ssp import read_ssd

        assert Simulation(read_ssd(ssd), 0.01, start).run(0.1, out / "run.mcap").steps == 10
    else:
        from upset import api

        api.run(sys.argv[4], out / "api.mcap", duration=0.1, trim=False)
    print("finished")
''')
WAYS = ("run_system", "simulation") + (("api",) if HAS_API else ())
PARALLEL = 2


@pytest.fixture(scope="module")
def default_ssd(build_fmu) -> Path:
    for unit in UNITS:
        build_fmu(unit)
    return DEFAULT_SSD


def _start(script: Path, way: str, ssd: Path, out: Path) -> subprocess.Popen:
    out.mkdir()
    env = dict(os.environ, PYTHONPATH=str(PROJECT_ROOT), **{ENGINE_ENV: "fmi"})  # the binaries' exit
    return subprocess.Popen([sys.executable, str(script), way, str(ssd), str(out), str(SCENARIO)], cwd=out,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_a_script_running_the_default_system_exits_cleanly_every_time(default_ssd, tmp_path):
    script = tmp_path / "fly.py"
    script.write_text(SCRIPT)
    failures = []
    for first in range(0, RUNS, PARALLEL):
        batch = [(run, WAYS[run % len(WAYS)]) for run in range(first, min(first + PARALLEL, RUNS))]
        started = [(run, way, _start(script, way, default_ssd, tmp_path / f"run{run}")) for run, way in batch]
        for run, way, process in started:
            stdout, stderr = process.communicate(timeout=300)
            if process.returncode != 0 or "finished" not in stdout:
                failures.append(f"run {run} ({way}): exit code {process.returncode}: {stderr[-400:]}")
    assert not failures, f"{len(failures)} of {RUNS} runs failed:\n" + "\n".join(failures)


def test_the_exit_release_finds_the_fmu_libraries_and_runs_stay_correct_after_it(test_fmus):
    system = System("one")
    system.add_component(Component("src", str(test_fmus["tsource"])))
    system.add_component(Component("gain", str(test_fmus["tgain"])))
    system.connections.append(Connection("src", "y", "gain", "u"))
    before = Simulation(system, 0.1, engine="fmi").run(0.5)
    libraries = loaded_fmu_libraries()
    assert any(Path(p).name == "Tsource.so" for p in libraries), libraries
    assert release_fmu_library_states() >= 2
    # a later instantiation builds a fresh interpreter state: the next run is the same
    after = Simulation(system, 0.1, engine="fmi").run(0.5)
    assert (after.series("gain", "y") == before.series("gain", "y")).all()

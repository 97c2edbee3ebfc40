"""Module-name isolation: two FMUs of this project and a third-party pythonfmu FMU in one process.

pythonfmu runs every FMU in the host's one interpreter and puts each FMU's resources folder on
the same ``sys.path``; a bundled top-level package shared by name between two FMUs would be
imported once, the second FMU silently getting the first one's module. The master hides the other
copies while an FMU instantiates (``master.instances.own_bundled_modules``), and the project build
also bundles ``upset_common`` as ``upset_common_<digest of its files>`` in each FMU; the
third-party FMU here (built with plain ``pythonfmu build``) bundles its own, different, package
literally named ``upset_common``. Two FMUs bundling byte-identical copies of a package share one
module, as pythonfmu alone would.

The run happens in a fresh interpreter whose ``sys.path`` does not hold the repository's
``fmus/common`` (as for ``upset run``), so only the FMUs' own copies can be imported.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from master.instances import ENGINE_ENV
from master.ssp import Component, Connection, System, write_ssd
from upset.build import PROJECT_ROOT

THIRD_PARTY_SCRIPT = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Real

from upset_common.helper import register, scale


class Thirdparty(Fmi2Slave):
    """Not built by this project: y(t+h) = 10 u(t) via its own package named upset_common;
    ``seen``: how many slaves that package's module has registered (shared copies count all)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.y = 0.0
        self.seen = float(register(self))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))
        self.register_variable(Real("seen", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.y = scale(self.u)
        return True
'''

RUN = '''
import json, sys
from master.runner import run_system
result = run_system(sys.argv[1], 0.5, 0.1)
print(json.dumps({unit: {name: result.series(unit, name).tolist() for name in result.columns[unit]}
                  for unit in result.columns}))
'''


def _build_third_party(root: Path, class_name: str, factor: float) -> Path:
    """A plain pythonfmu FMU bundling a package named ``upset_common`` (scale = factor * x)."""
    root.mkdir(parents=True)
    package = root / "upset_common"
    package.mkdir()
    (package / "__init__.py").write_text('"""A third party\'s package that happens to share our name."""\n')
    (package / "helper.py").write_text(f"SLAVES = []\n\n\ndef scale(x):\n    return {factor!r} * x\n\n\n"
                                       "def register(slave):\n    SLAVES.append(slave)\n"
                                       "    return len(SLAVES)\n")
    script = root / f"{class_name.lower()}.py"
    script.write_text(textwrap.dedent(THIRD_PARTY_SCRIPT).replace("Thirdparty", class_name))
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(script), "-d", str(root),
                    str(package)], check=True, capture_output=True, text=True, cwd=root)
    return root / f"{class_name}.fmu"


@pytest.fixture(scope="module")
def third_party_fmu(tmp_path_factory) -> Path:
    return _build_third_party(tmp_path_factory.mktemp("third_party") / "a", "Thirdparty", 10.0)


@pytest.fixture(scope="module")
def second_third_party_fmu(tmp_path_factory) -> Path:
    return _build_third_party(tmp_path_factory.mktemp("third_party") / "b", "Otherparty", 100.0)


def test_project_and_third_party_fmus_run_together(test_fmus, third_party_fmu, tmp_path):
    system = System("mixed")
    system.add_component(Component("src", str(test_fmus["tsource"])))
    system.add_component(Component("gain", str(test_fmus["tgain"])))
    system.add_component(Component("lag", str(test_fmus["tlag"])))
    system.add_component(Component("third", str(third_party_fmu)))
    system.connections += [Connection("src", "y", "gain", "u"), Connection("gain", "y", "lag", "u"),
                           Connection("src", "y", "third", "u")]
    out = _run_in_fresh_interpreter(system, tmp_path)
    times = [0.1 * k for k in range(6)]
    src = [2.0 * math.sin(3.0 * t) for t in times]
    assert out["src"]["y"] == pytest.approx(src, abs=1e-14)
    assert out["gain"]["y"] == pytest.approx([2.0 * v for v in src], abs=1e-14)  # project facade
    # third party: y(t) = 10 u(t - h), its own upset_common.helper.scale
    assert out["third"]["y"] == pytest.approx([0.0] + [10.0 * v for v in src[:-1]], abs=1e-13)
    assert out["lag"]["x"][-1] > 0.0


def _run_in_fresh_interpreter(system: System, tmp_path: Path, engine: str = "in_process") -> dict:
    ssd = write_ssd(system, tmp_path / "mixed.ssd")
    env = dict(os.environ, PYTHONPATH=str(PROJECT_ROOT), **{ENGINE_ENV: engine})
    done = subprocess.run([sys.executable, "-c", RUN, str(ssd)], capture_output=True, text=True, env=env,
                          cwd=tmp_path, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_two_third_party_fmus_sharing_a_package_name_each_run_their_own(test_fmus, third_party_fmu,
                                                                        second_third_party_fmu, tmp_path):
    # Two third-party FMUs bundling different packages both named upset_common (scale 10 x and
    # 100 x). pythonfmu alone would import the name once and hand the second FMU the first one's
    # module; the master hides the first copy while the second instantiates
    # (master.instances.own_bundled_modules), so each runs its own.
    system = System("trap")
    system.add_component(Component("src", str(test_fmus["tsource"])))
    system.add_component(Component("first", str(third_party_fmu)))
    system.add_component(Component("second", str(second_third_party_fmu)))
    system.connections += [Connection("src", "y", "first", "u"), Connection("src", "y", "second", "u")]
    out = _run_in_fresh_interpreter(system, tmp_path)
    assert out["second"]["y"] == pytest.approx([10.0 * v for v in out["first"]["y"]], abs=1e-12)
    assert max(abs(v) for v in out["first"]["y"]) > 1.0
    assert out["first"]["seen"][-1] == out["second"]["seen"][-1] == 1.0   # each its own module


@pytest.fixture(scope="module")
def identical_third_party_fmu(tmp_path_factory) -> Path:
    """Another FMU (another class) bundling a byte-identical copy of the first one's package."""
    return _build_third_party(tmp_path_factory.mktemp("third_party") / "c", "Sameparty", 10.0)


@pytest.mark.parametrize("engine", ["in_process", "fmi"])
def test_two_fmus_bundling_byte_identical_packages_share_one_module(test_fmus, third_party_fmu,
                                                                    identical_third_party_fmu, tmp_path,
                                                                    engine):
    # The same package name and the same files in both FMUs: one module in the process, as
    # pythonfmu alone would import it (master.instances.identical_copy_loaded), so the second
    # instance is the second slave its helper module registers.
    system = System("shared")
    system.add_component(Component("src", str(test_fmus["tsource"])))
    system.add_component(Component("first", str(third_party_fmu)))
    system.add_component(Component("second", str(identical_third_party_fmu)))
    system.connections += [Connection("src", "y", "first", "u"), Connection("src", "y", "second", "u")]
    out = _run_in_fresh_interpreter(system, tmp_path, engine)
    assert sorted([out["first"]["seen"][-1], out["second"]["seen"][-1]]) == [1.0, 2.0]
    assert out["second"]["y"] == pytest.approx(out["first"]["y"], abs=0.0)
    assert max(abs(v) for v in out["first"]["y"]) > 1.0

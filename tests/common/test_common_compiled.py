"""What ``upset build`` compiles with Cython (pure-Python mode) and the .py fallback beside it.

The facade base of every unit and the hot modules of its core run compiled; here eom, controls and
propulsion (the units with a compiled-vs-pure test of their own: mda, atmosphere, pilot). A
unit built compiled and built with ``UPSET_COMPILE=0`` gives bit-identical outputs over the same
inputs (the compiled code keeps the source's order of operations: tolerance zero), each FMU says in
its log which of its packages run compiled, and an extension module that does not load leaves the
``.py`` beside it to run.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from upset.build import (
    COMMON_NAME,
    COMPILE_ENV,
    COMPILED,
    PURE_PYTHON,
    UnitSource,
    build_unit,
    built_common,
    built_core,
    compile_unavailable,
)

PROJECT_ROOT = Path(__file__).resolve().parents[2]
#: per unit, inputs varied as offset + amplitude * sin(2 pi t / period) [SI units, period s]
INPUTS: dict[str, dict[str, tuple[float, float, float]]] = {
    "eom": {"aero_fz": (0.0, -3.0e6, 4.0), "aero_my": (0.0, 2.0e6, 3.0), "aero_mx": (0.0, 5.0e5, 2.0),
            "prop_fx": (0.0, 2.0e5, 5.0), "wind_east": (0.0, 5.0, 6.0)},
    "controls": {"column": (0.0, 0.6, 1.5), "wheel": (0.0, 0.8, 1.0), "pedal": (0.0, 0.5, 2.0),
                 "speedbrake_handle": (0.5, 0.5, 3.0), "stab_trim_cmd": (0.0, 1.0, 2.5)},
    # the throttles move the spools up and down, the flight condition crosses the lapse's Mach
    # blend (0.4-0.7)
    "propulsion": {"throttle_1": (0.5, 0.5, 1.5), "throttle_2": (0.4, 0.4, 2.0),
                   "throttle_3": (0.6, 0.4, 0.7), "throttle_4": (0.5, 0.5, 3.0),
                   "V_tas": (170.0, 120.0, 2.0), "rho": (0.8, 0.4, 1.5),
                   "speed_of_sound": (320.0, 20.0, 1.0)},
}
#: fmpy's simulate_fmu in a fresh interpreter (two builds of one unit share module names): every
#: Real output at each step of 2 s at 100 Hz, and the FMU's log lines naming its packages.
PROBE = r"""
import json, math, sys
import numpy as np
from fmpy import read_model_description, simulate_fmu
path, inputs = sys.argv[1], json.loads(sys.argv[2])
outputs = [v.name for v in read_model_description(path).modelVariables
           if v.causality == "output" and v.type == "Real"]
times = np.arange(0.0, 2.0 + 1e-9, 0.01)
signal = np.zeros(len(times), dtype=[("time", float)] + [(name, float) for name in inputs])
signal["time"] = times
for name, (offset, amplitude, period) in inputs.items():
    signal[name] = offset + amplitude * np.sin(2.0 * math.pi * times / period)
lines = []
def logger(component, instance, status, category, message):
    lines.append(message.decode())
result = simulate_fmu(path, stop_time=2.0, step_size=0.01, output_interval=0.01, output=outputs,
                      input=signal, logger=logger, debug_logging=True)
print(json.dumps({"outputs": {n: result[n].tolist() for n in outputs},
                  "log": [line for line in lines if " core" in line]}))
"""


def probe(fmu: Path, unit: str) -> dict:
    done = subprocess.run([sys.executable, "-c", PROBE, str(fmu), json.dumps(INPUTS[unit])],
                          capture_output=True, text=True, timeout=300, cwd=PROJECT_ROOT)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.splitlines()[-1])


@pytest.fixture(scope="module")
def pure_build(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("pure_build")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(COMPILE_ENV, "0")
        fmus = {unit: build_unit(UnitSource(unit, PROJECT_ROOT / "fmus" / unit), folder) for unit in INPUTS}
    for unit in INPUTS:
        assert built_common(unit, folder) == f"{PURE_PYTHON} common: {COMPILE_ENV}=0"
        assert built_core(unit, folder) == {"core": PURE_PYTHON, "detail": f"{COMPILE_ENV}=0"}
    return fmus


@pytest.fixture(scope="module")
def compiled_build(build_fmu) -> dict[str, Path]:
    blocker = compile_unavailable()
    if blocker:
        pytest.skip(f"nothing is compiled here: {blocker}")
    fmus = {unit: build_fmu(unit) for unit in INPUTS}
    for unit, fmu in fmus.items():
        assert built_common(unit, fmu.parents[1]).startswith(COMPILED)
        assert built_core(unit, fmu.parents[1])["core"] == COMPILED
    return fmus


@pytest.mark.parametrize("unit", list(INPUTS))
def test_compiled_and_pure_builds_give_bit_identical_outputs(compiled_build, pure_build, unit):
    compiled, pure = probe(compiled_build[unit], unit), probe(pure_build[unit], unit)
    assert compiled["outputs"] == pure["outputs"]
    first = next(iter(compiled["outputs"].values()))
    assert len(first) == 201
    moving = [n for n, values in compiled["outputs"].items() if max(values) != min(values)]
    assert len(moving) >= 5, f"{unit}: the inputs move too few outputs ({moving})"
    common = f"{COMMON_NAME.pattern}: compiled core \\(extension modules facade"
    assert any(re.search(common, line) for line in compiled["log"])
    assert any(f"{unit}: upset_{unit}: compiled core" in line for line in compiled["log"])
    pure_line = rf"{unit}: upset_{unit}: pure-Python core; {COMMON_NAME.pattern}: pure-Python core"
    assert any(re.search(pure_line, line) for line in pure["log"])


def test_the_pure_build_carries_no_extension_module(pure_build):
    with zipfile.ZipFile(pure_build["eom"]) as archive:
        names = archive.namelist()
    assert [n for n in names if re.fullmatch(rf"resources/{COMMON_NAME.pattern}/facade\.py", n)]
    assert not [n for n in names if n.startswith("resources/") and n.endswith(".so")]


def test_an_extension_module_that_does_not_load_falls_back_to_its_source(compiled_build, tmp_path):
    broken = tmp_path / "Eom.fmu"
    with zipfile.ZipFile(compiled_build["eom"]) as source, zipfile.ZipFile(broken, "w") as target:
        for info in source.infolist():
            junk = info.filename.startswith("resources/") and info.filename.endswith(".so")
            target.writestr(info, b"not a shared library" if junk else source.read(info))
    result = probe(broken, "eom")
    assert result["outputs"] == probe(compiled_build["eom"], "eom")["outputs"]
    line = next(line for line in result["log"] if re.search(COMMON_NAME.pattern, line))
    assert "upset_eom: pure-Python core" in line and "rigid_body" in line
    assert re.search(f"{COMMON_NAME.pattern}: pure-Python core", line)
    assert "did not load" in line and "facade" in line

"""The propulsion FMU built compiled (engines.pxd, lapse.pxd) and built pure-Python give
bit-identical outputs over the same inputs: the compiled core keeps the source's order of
operations and calls the C library functions Python's math module calls (tolerance zero)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from upset.build import (
    COMPILE_ENV,
    COMPILED,
    PURE_PYTHON,
    UnitSource,
    build_unit,
    built_core,
    compile_unavailable,
)

PROJECT_ROOT = Path(__file__).resolve().parents[2]
#: inputs varied as offset + amplitude * sin(2 pi t / period) [SI units, period s]: the throttles
#: move the spools up and down, the flight condition crosses the lapse's Mach blend (0.4-0.7)
INPUTS = {"throttle_1": (0.5, 0.5, 1.5), "throttle_2": (0.4, 0.4, 2.0), "throttle_3": (0.6, 0.4, 0.7),
          "throttle_4": (0.5, 0.5, 3.0), "V_tas": (170.0, 120.0, 2.0), "rho": (0.8, 0.4, 1.5),
          "speed_of_sound": (320.0, 20.0, 1.0)}
#: fmpy's simulate_fmu in a fresh interpreter: every Real output at each step of 2 s at 100 Hz,
#: and the FMU's log lines naming its packages.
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


def probe(fmu: Path) -> dict:
    done = subprocess.run([sys.executable, "-c", PROBE, str(fmu), json.dumps(INPUTS)],
                          capture_output=True, text=True, timeout=300, cwd=PROJECT_ROOT)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.splitlines()[-1])


def test_compiled_and_pure_propulsion_give_bit_identical_outputs(build_fmu, tmp_path):
    blocker = compile_unavailable()
    if blocker:
        pytest.skip(f"nothing is compiled here: {blocker}")
    compiled_fmu = build_fmu("propulsion")
    assert built_core("propulsion", compiled_fmu.parents[1])["core"] == COMPILED
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(COMPILE_ENV, "0")
        pure_fmu = build_unit(UnitSource("propulsion", PROJECT_ROOT / "fmus" / "propulsion"), tmp_path)
    assert built_core("propulsion", tmp_path) == {"core": PURE_PYTHON, "detail": f"{COMPILE_ENV}=0"}
    compiled, pure = probe(compiled_fmu), probe(pure_fmu)
    assert compiled["outputs"] == pure["outputs"]
    moving = [n for n, values in compiled["outputs"].items() if max(values) != min(values)]
    assert len(moving) >= 8, f"the inputs move too few outputs ({moving})"
    assert any("propulsion: upset_propulsion: compiled core" in line for line in compiled["log"])
    assert any("propulsion: upset_propulsion: pure-Python core" in line for line in pure["log"])

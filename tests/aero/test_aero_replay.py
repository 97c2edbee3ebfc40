"""The aero core and Aero.fmu replayed over recorded flight inputs: their outputs have not changed.

``aero_replay.npz`` (recorded by ``replay_fixture.py``, see there) holds sample points of the aero
inputs from four flown scenarios (deep stall to alpha 59 deg, rudder hardover to beta 15 deg,
roll, pilot-induced stall) plus random states to alpha 90 deg and beta 30 deg, and every output of
each variant there as the core computed them before it was reorganised by physical job.

The B-747 build-up, the T2 build-up and the t2 / original variants keep their order of operations:
bit-identical. The enhanced and roll variants evaluate Pseudo Code #2 in one form for every
coefficient (``upset_aero.pseudo_codes.pseudo_code_2``) where the old run time wrote it out in
three orders: they agree to the last digits, ``ENHANCED_RTOL`` of each output's largest value.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from replay_fixture import CASES, OUTPUTS, evaluate_case

from upset.build import default_data_dir

FIXTURE = Path(__file__).with_name("aero_replay.npz")
DATA_DIR = default_data_dir()
have_data = ((DATA_DIR / "b747" / "raw").is_dir()
             and (DATA_DIR / "gtm" / "T2_polynomial_aerodatabase.mat").is_file())
pytestmark = pytest.mark.skipif(not have_data, reason=f"B-747 or T2 source data not found under {DATA_DIR}")
#: Cases whose order of operations is kept (module doc): outputs bit-identical.
EXACT_CASES = ("t2", "original_hold", "original_extrapolate")
#: Largest difference of an enhanced / roll output, relative to that output's largest magnitude.
ENHANCED_RTOL = 1e-14
#: Environment variable naming a folder with a compiled copy of upset_aero and upset_common
#: (upset_aero_build.compile_core); the compiled-core test runs only when it is set.
COMPILED_ENV = "UPSET_AERO_COMPILED"


@pytest.fixture(scope="module")
def recorded() -> dict[str, np.ndarray]:
    with np.load(FIXTURE) as data:
        return {k: data[k] for k in data.files}


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    from upset_aero_build.bundle import prebuild

    return prebuild(DATA_DIR, tmp_path_factory.mktemp("replay"))[0]


def assert_same_outputs(case: str, got: dict[str, np.ndarray], recorded: dict[str, np.ndarray]) -> None:
    """Every output of ``got`` equals the recorded one: bit for bit, or within ENHANCED_RTOL."""
    for key in OUTPUTS:
        want = recorded[f"{case}__{key}"]
        if case in EXACT_CASES or key == "flags":
            np.testing.assert_array_equal(got[key], want, err_msg=f"{case} {key}")
        else:
            bound = ENHANCED_RTOL * np.abs(want).max(axis=0)
            diff = np.abs(got[key] - want)
            with np.errstate(divide="ignore", invalid="ignore"):
                worst = float(np.where(bound > 0.0, diff / bound, np.where(diff > 0.0, np.inf, 0.0)).max())
            assert worst <= 1.0, f"{case} {key}: difference {worst:.2f} x the tolerance"


def test_fixture_covers_the_regimes(recorded):
    """The points span the B-747 range, the blend band and the T2 range in alpha, sideslip beyond the
    B-747 data, and every source flight."""
    alpha = np.degrees(recorded["inputs"][:, list(recorded["input_names"]).index("alpha")])
    beta = np.degrees(recorded["inputs"][:, list(recorded["input_names"]).index("beta")])
    assert (alpha < 15).sum() > 50 and ((alpha >= 15) & (alpha <= 25)).sum() > 20 and (alpha > 25).sum() > 30
    assert (np.abs(beta) > 15).sum() > 5
    assert {"s1_nagoya_deep_stall", "s3_stansted_roll", "s4_pittsburgh_rudder", "s6_pilot_induced_stall",
            "random"} == set(recorded["source"])


@pytest.mark.parametrize("case", list(CASES))
def test_core_outputs_equal_the_recorded_ones(folder, recorded, case):
    got = evaluate_case(folder, case, recorded["inputs"], tuple(recorded["input_names"]))
    assert_same_outputs(case, got, recorded)


def test_enhanced_b747_regime_is_bit_identical(folder, recorded):
    """Where the B-747 data carry all the weight (body alpha below 15 deg, |beta| below 5 deg) the
    enhanced outputs are the recorded ones bit for bit (no blend is evaluated there)."""
    names = list(recorded["input_names"])
    alpha = np.degrees(recorded["inputs"][:, names.index("alpha")])
    beta = np.degrees(recorded["inputs"][:, names.index("beta")])
    regime = (alpha < 15.0) & (np.abs(beta) < 5.0)
    assert regime.sum() > 50
    got = evaluate_case(folder, "enhanced", recorded["inputs"][regime], tuple(names))
    for key in OUTPUTS:
        np.testing.assert_array_equal(got[key], recorded[f"enhanced__{key}"][regime], err_msg=key)


def fmu_outputs(fmu_path: str, case: str, inputs: np.ndarray,
                names: tuple[str, ...]) -> dict[str, np.ndarray]:
    """The FMU's outputs of one case at every input row (fmpy, one instance, inputs set per row)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    from upset_aero.state import COEFFICIENTS
    from upset_aero_fmu import BREAKDOWN, FORCES, MOMENTS

    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    folder = extract(fmu_path)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="replay")
    variant, kwargs = CASES[case]
    slave.instantiate()
    try:
        slave.setupExperiment(startTime=0.0)
        slave.setString([vr["variant"]], [variant])
        slave.setInteger([vr["aero_asym"]], [kwargs.get("aero_asym", 0)])
        slave.setReal([vr["cg_frac_mac"]], [kwargs.get("cg_frac_mac", 0.25)])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        in_refs = [vr[n] for n in names]
        groups = {"coefficients": COEFFICIENTS, "forces": FORCES, "moments": MOMENTS,
                  "breakdown": tuple(name for name, _, _ in BREAKDOWN)}
        out: dict[str, list] = {k: [] for k in OUTPUTS}
        for row in inputs:
            slave.setReal(in_refs, list(row))
            for key, group in groups.items():
                out[key].append(slave.getReal([vr[n] for n in group]))
            out["flags"].append(slave.getInteger([vr["out_of_database"]])[0])
        slave.terminate()
    finally:
        slave.freeInstance()
    got = {k: np.array(v, dtype=float if k != "flags" else int) for k, v in out.items()}
    got["breakdown"] = got["breakdown"].reshape(len(inputs), -1, 6)
    return got


@pytest.mark.parametrize("case", ["enhanced", "roll_asym", "t2"])
def test_fmu_outputs_equal_the_recorded_ones(build_fmu, recorded, case):
    """The built Aero.fmu gives the recorded outputs (the facade adds nothing to the core)."""
    got = fmu_outputs(str(build_fmu("aero")), case, recorded["inputs"], tuple(recorded["input_names"]))
    assert_same_outputs(case, got, recorded)


@pytest.mark.skipif(not os.environ.get(COMPILED_ENV), reason=f"{COMPILED_ENV} names no compiled aero core")
def test_compiled_core_outputs_equal_the_recorded_ones(folder):
    """The aero core compiled by Cython (pure-Python mode) gives the recorded outputs too (same
    tolerances), in a fresh interpreter with the compiled copy first on the path."""
    here = Path(__file__).resolve().parent
    script = f"""
import sys
sys.path[:0] = [{os.environ[COMPILED_ENV]!r}, {str(here)!r}, {str(here.parents[1])!r}]
import numpy as np
import upset_aero.tables
import test_aero_replay as t
assert upset_aero.tables.__file__.endswith(".so"), upset_aero.tables.__file__
data = np.load(t.FIXTURE)
recorded = {{k: data[k] for k in data.files}}
for case in t.CASES:
    t.assert_same_outputs(case, t.evaluate_case({str(folder)!r}, case, recorded["inputs"],
                                                tuple(recorded["input_names"])), recorded)
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]

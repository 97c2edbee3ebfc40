"""The aero core and Aero.fmu replayed over recorded flight inputs: their outputs have not changed.

``aero_replay.npz`` (recorded by ``replay_fixture.py``, see there) holds sample points of the aero
inputs from four flown scenarios (deep stall to alpha 59 deg, rudder hardover to beta 15 deg,
roll, pilot-induced stall) plus random states to alpha 90 deg and beta 30 deg, and every output of
each variant there as the core computed them before it was reorganised by physical job.

Every variant agrees with the recording to the last digits, ``REORDERED_RTOL`` of each output's
largest value (the flags exactly), because sums changed order: the B-747 tables stacked on the same
variables (and the enhanced tables) are interpolated by ``upset_aero.tables.KeptLookup``, which sums
each output over its cell's corners left to right, and the T2 build-up sums each term row over its
slab rows, each interpolated over its cell's corners, in a plain loop
(``upset_aero.t2_build_up._sum_terms``), where the recording used numpy's dot product and bincount
(their summation order, and whether they fuse multiply-adds, is the BLAS kernel's); the enhanced and
roll variants evaluate Pseudo Code #2 in one form for every coefficient
(``upset_aero.pseudo_codes.pseudo_code_2``) where the old run time wrote it out in three orders.
The tolerance of a breakdown row is relative to its largest value over all six coefficients: a
group's coefficient sums terms of that size (the T2 flap segments' rolling and yawing moments cancel
to rounding noise of their own size). Compiled and pure-Python cores run the same operations in the
same order: bit-identical.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from replay_fixture import CASES, OUTPUTS, evaluate_case

from upset.build import COMPILE_ENV, COMPILED, built_core, default_data_dir

FIXTURE = Path(__file__).with_name("aero_replay.npz")
DATA_DIR = default_data_dir()
have_data = ((DATA_DIR / "b747" / "raw").is_dir()
             and (DATA_DIR / "gtm" / "T2_polynomial_aerodatabase.mat").is_file())
pytestmark = pytest.mark.skipif(not have_data, reason=f"B-747 or T2 source data not found under {DATA_DIR}")
#: Cases whose order of operations is the recording's (module doc): outputs bit-identical. None:
#: every case sums in another order than the BLAS kernel the recording used.
EXACT_CASES: tuple[str, ...] = ()
#: Largest difference of a case's output, relative to that output's largest magnitude
#: (module doc: sums in another order, a few units in the last place).
REORDERED_RTOL = 1e-14
#: Environment variable naming a folder with a compiled copy of upset_aero and its shared package
#: to test instead of the one in the Aero.fmu of this build.
COMPILED_ENV = "UPSET_AERO_COMPILED"
#: Replays in a fresh interpreter (its doc says why).
PROBE = Path(__file__).with_name("core_probe.py")


@pytest.fixture(scope="module")
def recorded() -> dict[str, np.ndarray]:
    with np.load(FIXTURE) as data:
        return {k: data[k] for k in data.files}


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    from upset_aero_build.bundle import prebuild

    return prebuild(DATA_DIR, tmp_path_factory.mktemp("replay"))[0]


def assert_same_outputs(case: str, got: dict[str, np.ndarray], recorded: dict[str, np.ndarray]) -> None:
    """Every output of ``got`` equals the recorded one: bit for bit, or within REORDERED_RTOL."""
    for key in OUTPUTS:
        want = recorded[f"{case}__{key}"]
        if case in EXACT_CASES or key == "flags":
            np.testing.assert_array_equal(got[key], want, err_msg=f"{case} {key}")
        else:
            scale = np.abs(want).max(axis=0)
            if key == "breakdown":   # a group's terms are of the size of its largest coefficient
                scale = np.broadcast_to(scale.max(axis=-1, keepdims=True), scale.shape)
            bound = REORDERED_RTOL * scale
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


def test_enhanced_b747_regime_equals_the_recorded_outputs(folder, recorded):
    """Where the B-747 data carry all the weight (body alpha below 15 deg, |beta| below 5 deg) the
    enhanced outputs are the recorded ones (no blend is evaluated there; the tolerance of the B-747
    tables' corner sums, module doc) and the flags are equal."""
    names = list(recorded["input_names"])
    alpha = np.degrees(recorded["inputs"][:, names.index("alpha")])
    beta = np.degrees(recorded["inputs"][:, names.index("beta")])
    regime = (alpha < 15.0) & (np.abs(beta) < 5.0)
    assert regime.sum() > 50
    got = evaluate_case(folder, "enhanced", recorded["inputs"][regime], tuple(names))
    assert_same_outputs("enhanced", got, {f"enhanced__{key}": recorded[f"enhanced__{key}"][regime]
                                          for key in OUTPUTS})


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


def probe(*args: str) -> dict:
    """core_probe.py in a fresh interpreter (see there): its JSON report."""
    done = subprocess.run([sys.executable, str(PROBE), *args], capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.splitlines()[-1])


@pytest.fixture(scope="session")
def compiled_core(build_fmu, tmp_path_factory) -> Path:
    """A folder holding the compiled upset_aero and its shared package: ``UPSET_AERO_COMPILED`` if
    set, else the resources of the Aero.fmu that ``upset build`` compiled (skipped, with the
    build's reason, where it made a pure-Python core: no Cython or no C compiler)."""
    if os.environ.get(COMPILED_ENV):
        return Path(os.environ[COMPILED_ENV])
    fmu = build_fmu("aero")
    core = built_core("aero")
    if core.get("core") != COMPILED:
        pytest.skip(f"no compiled aero core here: the build made a pure-Python one ({core.get('detail')})")
    folder = tmp_path_factory.mktemp("compiled_aero")
    with zipfile.ZipFile(fmu) as archive:
        for name in archive.namelist():
            if name.startswith(("resources/upset_aero", "resources/upset_common")):
                archive.extract(name, folder)
    return folder / "resources"


def test_compiled_core_outputs_equal_the_recorded_ones(compiled_core, folder):
    """The aero core compiled by Cython (pure-Python mode) gives the recorded outputs with the same
    tolerances as the source (bit-identical where the order of operations is kept; compiled code
    keeps it), every hot module loaded from its extension module."""
    from upset_aero_build.compile_core import HOT_MODULES

    assert all((compiled_core / "upset_aero" / f"{m}.py").is_file() for m in HOT_MODULES)  # the fallback
    result = probe("core", str(compiled_core), str(folder))
    assert result["failures"] == []
    assert all(result["compiled"][m] for m in HOT_MODULES), result["compiled"]
    assert "upset_aero: compiled core" in result["report"]


def test_compiled_core_outputs_equal_the_source_core_bit_for_bit(compiled_core, folder, recorded, tmp_path):
    """Compiled and uncompiled, the same .py files give the same bits: every output of every case
    (the compiled core keeps the order of operations of its source; the numpy calls left, in the T2
    build-up, are the same calls in both)."""
    out = tmp_path / "compiled_outputs.npz"
    result = probe("core", str(compiled_core), str(folder), str(out))
    assert "upset_aero: compiled core" in result["report"]
    names = tuple(recorded["input_names"])
    with np.load(out) as compiled:
        for case in CASES:
            got = evaluate_case(folder, case, recorded["inputs"], names)
            for key in OUTPUTS:
                np.testing.assert_array_equal(compiled[f"{case}__{key}"], got[key], err_msg=f"{case} {key}")


def test_core_with_broken_extension_modules_falls_back_to_its_python_source(compiled_core, folder,
                                                                            tmp_path):
    """Extension modules that do not load (here: overwritten with junk) leave the .py beside them to
    run: the same recorded outputs, and the core report says pure-Python and why."""
    copy = tmp_path / "broken"
    shutil.copytree(compiled_core, copy)
    extensions = list((copy / "upset_aero").glob("*.so"))
    assert extensions
    for path in extensions:
        path.write_bytes(b"not a shared library")
    result = probe("core", str(copy), str(folder))
    assert result["failures"] == []
    assert not any(result["compiled"].values()), result["compiled"]
    assert result["report"].startswith("upset_aero: pure-Python core")
    assert "did not load" in result["report"] and "tables" in result["report"]


def test_built_fmu_logs_its_core_and_gives_the_recorded_outputs(build_fmu):
    """The Aero.fmu of this build says in its FMI log which core it runs, as build/fmus/cores.json
    records it, and replays the recorded inputs (its own core, in a fresh interpreter)."""
    fmu = build_fmu("aero")
    core = built_core("aero", fmu.parents[1])["core"]
    result = probe("fmu", str(fmu))
    assert result["failures"] == []
    assert f"upset_aero: {core} core" in result["report"]
    assert any(result["compiled"].values()) == (core == COMPILED)


def test_pure_python_build_says_so(tmp_path, monkeypatch):
    """``UPSET_COMPILE=0`` (as where no compiler is present) builds an Aero.fmu with the pure-Python
    core: build/fmus/cores.json records why, the FMU has no extension module and logs
    "pure-Python core"."""
    from upset.build import PURE_PYTHON, UnitSource, build_unit

    monkeypatch.setenv(COMPILE_ENV, "0")
    fmu = build_unit(UnitSource("aero", Path(__file__).resolve().parents[2] / "fmus" / "aero"), tmp_path)
    assert built_core("aero", tmp_path) == {"core": PURE_PYTHON, "detail": f"{COMPILE_ENV}=0"}
    with zipfile.ZipFile(fmu) as archive:
        core_files = [n for n in archive.namelist() if n.startswith("resources/upset_aero/")]
    assert "resources/upset_aero/tables.py" in core_files
    assert not [n for n in core_files if n.endswith(".so")]
    result = probe("fmu", str(fmu))
    assert result["failures"] == []
    assert "upset_aero: pure-Python core" in result["report"]

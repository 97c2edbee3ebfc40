"""Enhanced and roll variants through the Aero FMU (fmpy): default variant, equality with the core,
roll asymmetry parameter, bad parameters."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from upset.build import default_data_dir
from upset_aero.model import AeroModel
from upset_aero.state import COEFFICIENTS, AeroState

DATA_DIR = default_data_dir()
pytestmark = pytest.mark.skipif(not ((DATA_DIR / "b747" / "raw").is_dir()
                                     and (DATA_DIR / "gtm" / "T2_polynomial_aerodatabase.mat").is_file()),
                                reason="B-747 or T2 source data not found")
R = math.radians
INPUTS = dict(alpha=R(27.0), beta=R(4.0), V_tas=95.0, p=0.05, q=0.03, r=-0.02, rho=1.0,
              speed_of_sound=330.0, altitude=2500.0, elevator=R(-10.0), rudder=R(3.0),
              aileron_left_inboard=R(5.0), aileron_right_inboard=R(-5.0), flaps=0.0, stabilizer=0.0)


@pytest.fixture(scope="module")
def aero_fmu(build_fmu):
    return str(build_fmu("aero"))


def run(fmu, **start):
    out = list(COEFFICIENTS) + ["fx", "fz", "my", "out_of_database"]
    res = simulate_fmu(fmu, start_values={**INPUTS, **start}, stop_time=0.02, step_size=0.01,
                       output_interval=0.01, output=out)
    return {k: res[k][-1] for k in out}


def core(variant: str, aero_asym: int = 0) -> np.ndarray:
    import tempfile
    from pathlib import Path

    from upset_aero_build.bundle import prebuild

    with tempfile.TemporaryDirectory() as tmp:
        model = AeroModel(variant, prebuild(DATA_DIR, Path(tmp))[0], aero_asym=aero_asym)
        st = AeroState(alpha=INPUTS["alpha"], beta=INPUTS["beta"], V_tas=95.0, p=0.05, q=0.03, r=-0.02,
                       rho=1.0, mach=95.0 / 330.0, altitude=2500.0, elevator=R(-10.0), rudder=R(3.0),
                       aileron_left_inboard=R(5.0), aileron_right_inboard=R(-5.0))
        return model.evaluate(st).coefficients.copy()


def test_fmu_validates(aero_fmu):
    assert validate_fmu(aero_fmu) == []


def test_default_variant_is_enhanced_and_equals_the_core(aero_fmu):
    default = run(aero_fmu)
    expected = core("enhanced")
    np.testing.assert_allclose([default[c] for c in COEFFICIENTS], expected, rtol=1e-12, atol=1e-14)
    assert all(math.isfinite(default[k]) for k in default)
    explicit = run(aero_fmu, variant="enhanced")
    assert [explicit[c] for c in COEFFICIENTS] == [default[c] for c in COEFFICIENTS]


def test_roll_variant_and_asymmetry_through_the_fmu(aero_fmu):
    r0, r1, rm = (run(aero_fmu, variant="roll", aero_asym=k) for k in (0, 1, -1))
    np.testing.assert_allclose([r1[c] for c in COEFFICIENTS], core("roll", 1), rtol=1e-12, atol=1e-14)
    assert r1["Cl"] > r0["Cl"] > rm["Cl"]
    assert r1["Cl"] - r0["Cl"] == pytest.approx(r0["Cl"] - rm["Cl"], rel=1e-9)
    enh = run(aero_fmu, variant="enhanced")
    assert r0["Cl"] != enh["Cl"] and r0["CL"] == pytest.approx(enh["CL"], abs=1e-12)


def test_asymmetry_with_the_enhanced_variant_is_an_error(aero_fmu):
    messages: list[str] = []
    with pytest.raises(Exception):
        simulate_fmu(aero_fmu, start_values={**INPUTS, "variant": "enhanced", "aero_asym": 1}, stop_time=0.02,
                     step_size=0.01, debug_logging=True, logger=lambda *a: messages.append(str(a[-1])))
    text = " ".join(messages)
    assert "aero" in text and "aero_asym" in text

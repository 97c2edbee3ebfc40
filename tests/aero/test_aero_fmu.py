"""Aero FMU through fmpy: validation, interface, coefficients/forces against physics and the core,
CG term, variants, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from upset.build import default_data_dir
from upset_aero.model import B747_GEOMETRY, GROUPS
from upset_aero.state import COEFFICIENTS
from upset_aero_build.import_t2 import MAT_RELATIVE

pytestmark = pytest.mark.skipif(not (default_data_dir() / MAT_RELATIVE).is_file(),
                                reason="T2 source data not found")
R = math.radians
ICD_INPUTS = ({"alpha", "beta", "V_tas", "p", "q", "r", "alpha_dot", "beta_dot", "rho", "speed_of_sound",
               "altitude", "nz", "elevator", "stabilizer", "aileron_left_inboard", "aileron_left_outboard",
               "aileron_right_inboard", "aileron_right_outboard", "rudder", "flaps", "gear"}
              | {f"spoiler_{i}" for i in range(1, 13)})
#: The clean sea-level state these tests are written for (the FMU's own defaults are the
#: CR-2144 FC2 approach of upset_common.signals: flaps 20, stabilizer -2.1 deg).
CLEAN = {"alpha": 0.05, "V_tas": 100.0, "rho": 1.225, "speed_of_sound": 340.294, "altitude": 1000.0,
         "flaps": 0.0, "stabilizer": 0.0}


@pytest.fixture(scope="module")
def aero_fmu(build_fmu):
    return str(build_fmu("aero"))


@pytest.fixture(scope="module")
def variables(aero_fmu):
    return {v.name: v for v in read_model_description(aero_fmu).modelVariables}


def _text(message) -> str:
    return message.decode() if isinstance(message, bytes) else str(message)


def run(fmu, outputs, **start):
    result = simulate_fmu(fmu, start_values={**CLEAN, **start}, stop_time=0.02, step_size=0.01,
                          output_interval=0.01,
                          output=list(outputs))
    return {name: result[name][-1] for name in outputs}


def fails(fmu, **start) -> str:
    messages: list[str] = []
    with pytest.raises(Exception):
        simulate_fmu(fmu, start_values={**CLEAN, **start}, stop_time=0.02, step_size=0.01, debug_logging=True,
                     logger=lambda *args: messages.append(_text(args[-1])))
    return " ".join(messages)


def test_aero_fmu_passes_fmpy_validation(aero_fmu):
    assert validate_fmu(aero_fmu) == []


def test_interface_matches_icd(variables):
    inputs = {n for n, v in variables.items() if v.causality == "input"}
    assert inputs == ICD_INPUTS
    outputs = {n for n, v in variables.items() if v.causality == "output"}
    assert set(COEFFICIENTS) | {"fx", "fy", "fz", "mx", "my", "mz", "out_of_database"} <= outputs
    assert {f"{c}_{g}" for g in GROUPS for c in COEFFICIENTS} <= outputs
    assert {"variant", "aero_asym", "cg_frac_mac", "t2_keep_fo_offsets"} <= {n for n, v in variables.items()
                                                     if v.causality == "parameter"}
    assert variables["alpha"].unit == "rad" and variables["alpha"].declaredType is None
    assert variables["fx"].unit == "N" and variables["mx"].unit == "N.m"
    assert variables["out_of_database"].type == "Integer"


def test_t2_lift_forces_and_breakdown(aero_fmu):
    """T2 at alpha 8 deg: CL = 0.697 (INVENTORY 7); body forces = q S x (inverse eqs 3.15-3.16)."""
    alpha, V, rho = R(8), 150.0, 0.9
    names = list(COEFFICIENTS) + ["fx", "fy", "fz", "mx", "my", "mz", "out_of_database"] + \
        [f"{c}_{g}" for g in GROUPS for c in ("CL", "Cm")]
    out = run(aero_fmu, names, variant="t2", alpha=alpha, V_tas=V, rho=rho)
    assert out["CL"] == pytest.approx(0.697, abs=6e-4)
    qs = 0.5 * rho * V * V * B747_GEOMETRY.area
    assert out["fz"] == pytest.approx(-qs * (out["CL"] * math.cos(alpha) + out["CD"] * math.sin(alpha)))
    assert out["fx"] == pytest.approx(qs * (out["CL"] * math.sin(alpha) - out["CD"] * math.cos(alpha)))
    assert out["my"] == pytest.approx(qs * B747_GEOMETRY.chord * out["Cm"])
    assert out["fy"] == out["mx"] == out["mz"] == 0.0
    assert out["out_of_database"] == 0
    for c in ("CL", "Cm"):
        total = sum(out[f"{c}_{g}"] for g in GROUPS if g not in CONTROL_PARTS)
        assert total == pytest.approx(out[c], abs=1e-12)


CONTROL_PARTS = ("elevator", "stabilizer", "aileron", "spoiler", "rudder", "flaps", "gear")


def test_breakdown_per_control_group(aero_fmu):
    out = run(aero_fmu, ["CL_controls", "Cl_aileron", "Cn_rudder", "CL", "Cm_elevator", "Cm_stabilizer"]
              + [f"CL_{g}" for g in CONTROL_PARTS],
              variant="t2", alpha=R(4), elevator=R(-10), stabilizer=R(-2),
              aileron_left_inboard=R(-10), aileron_right_inboard=R(10), rudder=R(10))
    # TE up: tail down-load -> less lift, nose up
    assert out["CL_elevator"] < 0.0 and out["CL_stabilizer"] < 0.0
    assert out["Cm_elevator"] > 0.0 and out["Cm_stabilizer"] > 0.0
    assert out["Cl_aileron"] < 0.0    # right TE down / left TE up -> roll left (negative)
    assert out["Cn_rudder"] < 0.0     # + TE left -> nose left
    assert out["CL_controls"] == pytest.approx(sum(out[f"CL_{g}"] for g in CONTROL_PARTS), abs=1e-12)
    assert out["CL_flaps"] == out["CL_spoiler"] == out["CL_gear"] == 0.0


def test_cg_term_of_eq_3_9(aero_fmu):
    base = run(aero_fmu, ["CL", "Cm", "Cm_cg"], variant="t2", alpha=R(6), cg_frac_mac=0.25)
    aft = run(aero_fmu, ["CL", "Cm", "Cm_cg"], variant="t2", alpha=R(6), cg_frac_mac=0.32)
    assert base["Cm_cg"] == 0.0
    assert aft["Cm"] - base["Cm"] == pytest.approx(base["CL"] * 0.07, rel=1e-12)
    assert aft["Cm_cg"] == pytest.approx(base["CL"] * 0.07, rel=1e-12)


def test_forced_oscillation_offset_parameter(aero_fmu):
    """t2_keep_fo_offsets = 1 adds the zero-rate forced-oscillation values (GTM_DesignSim), 0 removes them."""
    names = ["Cm_dynamic", "CY_dynamic", "CL_dynamic"]
    removed = run(aero_fmu, names, variant="t2", alpha=R(40))
    kept = run(aero_fmu, names, variant="t2", alpha=R(40), t2_keep_fo_offsets=1)
    assert removed == {n: 0.0 for n in names}
    assert kept["Cm_dynamic"] < -0.005 and kept["CY_dynamic"] < -0.005


def test_deflection_beyond_data_is_flagged_and_finite(aero_fmu):
    out = run(aero_fmu, ["CL", "Cm", "out_of_database"], variant="t2", alpha=R(5), elevator=R(35))
    assert out["out_of_database"] & 32
    assert math.isfinite(out["CL"]) and math.isfinite(out["Cm"])
    out = run(aero_fmu, ["CL", "out_of_database"], variant="t2", alpha=R(88), beta=R(50))
    assert out["out_of_database"] & 2 and out["out_of_database"] & 4 and math.isfinite(out["CL"])


@pytest.mark.parametrize("name, value", [("alpha", math.nan), ("beta", math.inf), ("p", math.nan),
                                         ("q", -math.inf), ("r", math.nan), ("V_tas", math.nan)])
def test_non_finite_input_is_an_error_naming_it(aero_fmu, name, value):
    message = fails(aero_fmu, **{name: value})
    assert "aero" in message and f"'{name}'" in message


@pytest.mark.parametrize("value", [0.0, -10.0])
def test_non_positive_airspeed_is_an_error(aero_fmu, value):
    message = fails(aero_fmu, V_tas=value)
    assert "aero" in message and "'V_tas'" in message


def test_enhanced_variants_dispatch_and_bad_choices_are_named(aero_fmu):
    """enhanced and roll evaluate through the FMU; an unknown variant, or an asymmetry on a variant
    other than roll, is an error naming the parameter."""
    out = run(aero_fmu, ["CL", "CD", "Cm", "out_of_database"], variant="enhanced", alpha=R(5))
    assert 0.2 < out["CL"] < 0.9 and out["CD"] > 0.0
    assert math.isfinite(run(aero_fmu, ["Cl"], variant="roll", aero_asym=1, alpha=R(30))["Cl"])
    assert "unknown" in fails(aero_fmu, variant="nonsense")
    message = fails(aero_fmu, variant="t2", aero_asym=1)
    assert "aero_asym" in message and "roll" in message


def test_baseline_variants_dispatch(aero_fmu):
    hold = run(aero_fmu, ["CL", "CD", "out_of_database"], variant="original_hold", alpha=R(5))
    assert 0.3 < hold["CL"] < 0.9 and hold["CD"] > 0.0
    beyond = {v: run(aero_fmu, ["CL", "out_of_database"], variant=v, alpha=R(40))
              for v in ("original_hold", "original_extrapolate")}
    assert beyond["original_hold"]["out_of_database"] & 2
    assert beyond["original_hold"]["CL"] != beyond["original_extrapolate"]["CL"]


def test_step_matches_core_and_two_instances_coexist(aero_fmu, tmp_path):
    """Set inputs, step, get outputs through FMU2Slave; a second instance in the same process agrees."""
    from upset_aero.model import AeroModel
    from upset_aero.state import AeroState
    from upset_aero_build.import_t2 import import_t2

    md = read_model_description(aero_fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slaves = []
    for k in range(2):
        unzip = extract(aero_fmu)
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName=f"aero{k}")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.setString([vr["variant"]], ["t2"])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        slaves.append(fmu)
    import_t2(default_data_dir(), tmp_path)
    core = AeroModel("t2", tmp_path)
    inputs = {**CLEAN, "alpha": R(14), "beta": R(-6), "V_tas": 90.0, "p": 0.05, "q": -0.02, "r": 0.03,
              "elevator": R(-5), "aileron_left_inboard": R(5), "aileron_right_inboard": R(-5),
              "rudder": R(3), "spoiler_10": R(20)}
    names = list(COEFFICIENTS) + ["fx", "fy", "fz", "mx", "my", "mz"]
    results = []
    for fmu in slaves:
        fmu.setReal([vr[n] for n in inputs], list(inputs.values()))
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
        results.append(np.array(fmu.getReal([vr[n] for n in names])))
    spoilers = tuple(inputs["spoiler_10"] if i == 10 else 0.0 for i in range(1, 13))
    st = AeroState(alpha=inputs["alpha"], beta=inputs["beta"], V_tas=90.0, p=0.05, q=-0.02, r=0.03,
                   elevator=R(-5), aileron_left_inboard=R(5), aileron_right_inboard=R(-5), rudder=R(3),
                   spoilers=spoilers, mach=90.0 / 340.294)
    res = core.evaluate(st)
    expected = np.concatenate([res.coefficients, res.forces, res.moments])
    for got in results:
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-9)
    for fmu in slaves:
        fmu.terminate()
        fmu.freeInstance()


def test_instances_sharing_one_model_interleave_without_mixing_states(aero_fmu):
    """Instances of one unzipped FMU share the process's model (``shared_model``): evaluated in
    turn with different inputs, each gives what it gives alone."""
    md = read_model_description(aero_fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(aero_fmu)
    names = list(COEFFICIENTS) + ["fx", "fy", "fz", "mx", "my", "mz"]
    states = [{"alpha": R(4), "V_tas": 120.0, "elevator": R(-2)},
              {"alpha": R(38), "V_tas": 70.0, "elevator": R(-20), "q": 0.1}]

    def instance(name):
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName=name)
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.setString([vr["variant"]], ["enhanced"])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        return fmu

    def outputs(fmu, state):
        fmu.setReal([vr[n] for n in state], list(state.values()))
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
        return fmu.getReal([vr[n] for n in names])

    alone = []
    for k, state in enumerate(states):
        fmu = instance(f"alone{k}")
        alone.append(outputs(fmu, state))
        fmu.terminate()
        fmu.freeInstance()
    pair = [instance("a"), instance("b")]
    for _ in range(3):
        for fmu, state, expected in zip(pair, states, alone, strict=True):
            assert outputs(fmu, state) == expected
    assert alone[0] != alone[1]
    for fmu in pair:
        fmu.terminate()
        fmu.freeInstance()


def test_breakdown_sums_to_total_for_every_variant(tmp_path):
    """Core dispatch: for each available variant the groups (without 'controls') sum to the total,
    'controls' is the sum of the control groups, and forces follow from the coefficients."""
    from upset_aero.model import VARIANTS, AeroModel, AeroModelError
    from upset_aero.state import AeroState
    from upset_aero_build.bundle import prebuild

    (data,) = prebuild(default_data_dir(), tmp_path)
    st = AeroState(alpha=R(18), beta=R(4), V_tas=85.0, p=0.08, q=0.02, r=0.04, elevator=R(-6),
                   aileron_left_inboard=R(6), aileron_right_inboard=R(-6), rudder=R(4), flaps=R(10),
                   spoilers=(0.0,) * 8 + (R(10),) * 4, gear=1.0, rho=1.0, mach=0.25)
    parts = [i for i, g in enumerate(GROUPS) if g != "controls"]
    tested = 0
    for variant in VARIANTS:
        try:
            model = AeroModel(variant, data, cg_frac_mac=0.3)
        except AeroModelError:
            continue
        res = model.evaluate(st)
        np.testing.assert_allclose(res.breakdown[parts].sum(axis=0), res.coefficients, atol=1e-12)
        np.testing.assert_allclose(res.breakdown[2], res.breakdown[3:10].sum(axis=0), atol=1e-12)
        qs = 0.5 * st.rho * st.V_tas ** 2 * B747_GEOMETRY.area
        cl, cd = res.coefficient("CL"), res.coefficient("CD")
        assert res.forces[2] == pytest.approx(-qs * (cl * math.cos(st.alpha) + cd * math.sin(st.alpha)))
        assert np.all(np.isfinite(res.breakdown))
        tested += 1
    assert tested >= 1

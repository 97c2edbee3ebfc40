"""The modes of the linearisation through the FMUs against NASA CR-2144 (b747_facts.json).

Targets: Table IX-5 (short period and phugoid at FC1 and FC2, ``dimensional_derivatives_CR2144.
modes_TableIX5``) and, for the FC2 lateral modes, the roots of the textbook lateral A matrix that
this test builds from the Table IX-2 derivatives. Table IX-2 is in stability axes: rotated by the
trim alpha into body axes, its longitudinal set gives Table IX-4's body-axis Xw = 0.106 and
Zw = -0.613, so the lateral reference is built in stability axes, with the Table IX-3 inertias
rotated into them. One trim and one linearisation per condition, shared by the module.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from master.runner import Swap
from master.ssp import read_ssd
from upset import api, cli
from upset.modes.conditions import ConditionError, find_condition, load_facts
from upset.modes.linearize import STATES
from upset.system_file import DEFAULT_SSD

#: The variant CR-2144 describes (as tests/system/test_trim_b747.py; enhanced: identical below the stall).
VARIANT = "original_extrapolate"
#: Relative tolerance of a mode's frequency, damping ratio or time constant against its target.
TOLERANCE = 0.10
#: The spiral root is a small difference of large products (Cl_beta Cn_r - Cn_beta Cl_r), and the
#: minus signs of Cn_r and Cn_dr are faint in the Table IX-2 scan (b747_facts.json note): 20 %.
SPIRAL_TOLERANCE = 0.20
G_FT = 32.174          # ft/s2, standard gravity in the table's units
DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def facts() -> dict:
    return load_facts()


@pytest.fixture(scope="module")
def fc1(built_fmus):
    return api.linearize("FC1", variant=VARIANT)


@pytest.fixture(scope="module")
def fc2(built_fmus):
    return api.linearize("FC2", variant=VARIANT)


def _analysis(request, name: str):
    return request.getfixturevalue(name.lower())


def _table_ix5(facts: dict, name: str) -> dict[str, float]:
    return facts["dimensional_derivatives_CR2144"]["modes_TableIX5"][name]


def _within(value: float, target: float, tolerance: float = TOLERANCE) -> bool:
    return abs(value / target - 1.0) <= tolerance


@pytest.mark.parametrize("name", ["FC1", "FC2"])
def test_short_period_frequency_and_damping_match_cr2144_table_ix5(request, facts, name):
    mode = _analysis(request, name).mode("short period")
    target = _table_ix5(facts, name)
    line = (f"{name} short period: wn {mode.natural_frequency:.3f} rad/s (CR-2144 {target['sp_wn']}), "
            f"zeta {mode.damping_ratio:.3f} (CR-2144 {target['sp_zeta']})")
    print(line)
    assert _within(mode.natural_frequency, target["sp_wn"]), line
    assert _within(mode.damping_ratio, target["sp_zeta"]), line


@pytest.mark.parametrize("name", ["FC1", "FC2"])
def test_phugoid_frequency_matches_cr2144_table_ix5(request, facts, name):
    mode = _analysis(request, name).mode("phugoid")
    target = _table_ix5(facts, name)["phugoid_wn"]
    line = f"{name} phugoid: wn {mode.natural_frequency:.4f} rad/s (CR-2144 {target})"
    print(line)
    assert _within(mode.natural_frequency, target), line


@pytest.mark.xfail(strict=True, reason="phugoid damping 30-45 % above CR-2144 Table IX-5: the model's "
                   "speed damping Xu and pitch damping Mq are 9 % and 14 % above Table IX-4's, and the "
                   "phugoid damping (about 0.02) is a small difference of their effects (docs/modes.md)")
@pytest.mark.parametrize("name", ["FC1", "FC2"])
def test_phugoid_damping_matches_cr2144_table_ix5(request, facts, name):
    mode = _analysis(request, name).mode("phugoid")
    target = _table_ix5(facts, name)["phugoid_zeta"]
    print(f"{name} phugoid: zeta {mode.damping_ratio:.4f} (CR-2144 {target})")
    assert _within(mode.damping_ratio, target)


def lateral_reference(facts: dict) -> dict[str, float]:
    """FC2 lateral modes of the stability-axis A(beta, p, r, phi) of the Table IX-2 derivatives.

    beta_dot = Yv beta - r + g/V phi (CY_p, CY_r are not tabulated), phi_dot = p, and
    [Ix -Ixz; -Ixz Iz] [p_dot r_dot] = [L N] with the derivatives made dimensional by
    q S b (sideslip) and q S b^2 / (2 V) (rates); imperial units as the tables.
    """
    derivatives = facts["nondimensional_derivatives"]["FC2_power_approach_TableIX2"]
    condition = find_condition("FC2", facts)[1]
    inertia = facts["mass_inertia"]["approach_landing_TableIX3_FC1_FC2"]
    area, span = facts["geometry"]["S_ft2"]["value"], facts["geometry"]["b_ft"]["value"]
    speed, pressure = condition["VT_fps"], condition["q_psf"]
    mass = condition["W_lb"] / G_FT
    alpha = condition["alpha_deg"] * DEG
    to_stability = np.array([[math.cos(alpha), math.sin(alpha)], [-math.sin(alpha), math.cos(alpha)]])
    tensor = to_stability @ np.array([[inertia["Ix"], -inertia["Ixz"]],
                                      [-inertia["Ixz"], inertia["Iz"]]]) @ to_stability.T
    sideslip = pressure * area * span
    rate = pressure * area * span ** 2 / (2.0 * speed)
    moments = np.array([[sideslip * derivatives[f"{axis}_beta"], rate * derivatives[f"{axis}_p"],
                         rate * derivatives[f"{axis}_r"]] for axis in ("Cl", "Cn")])
    rows = np.linalg.solve(tensor, moments)
    side_force = pressure * area * derivatives["CY_beta"] / (mass * speed)
    a_matrix = np.array([[side_force, 0.0, -1.0, G_FT / speed], [*rows[0], 0.0], [*rows[1], 0.0],
                         [0.0, 1.0, 0.0, 0.0]])
    roots = np.linalg.eigvals(a_matrix)
    pair = next(r for r in roots if r.imag > 0)
    real = sorted(r.real for r in roots if abs(r.imag) < 1e-12)
    return {"dutch_roll_wn": abs(pair), "dutch_roll_zeta": -pair.real / abs(pair),
            "roll_tau": -1.0 / real[0], "spiral_tau": -1.0 / real[1]}


def test_fc2_lateral_modes_match_the_roots_of_the_table_ix2_derivatives(fc2, facts):
    reference = lateral_reference(facts)
    dutch_roll, roll, spiral = (fc2.mode(n) for n in ("Dutch roll", "roll", "spiral"))
    values = {"dutch_roll_wn": dutch_roll.natural_frequency, "dutch_roll_zeta": dutch_roll.damping_ratio,
              "roll_tau": roll.time_constant, "spiral_tau": spiral.time_constant}
    lines = [f"FC2 {key}: {values[key]:.4f} (Table IX-2 roots {reference[key]:.4f})" for key in reference]
    print("\n".join(lines))
    for key in ("dutch_roll_wn", "dutch_roll_zeta", "roll_tau"):
        assert _within(values[key], reference[key]), lines
    assert _within(values["spiral_tau"], reference["spiral_tau"], SPIRAL_TOLERANCE), lines


def test_elevator_column_of_b_matches_cr2144_table_ix4_m_delta_e(fc2, facts):
    """B is per radian of elevator (measured at the controls unit's output), body axes."""
    target = facts["dimensional_derivatives_CR2144"]["FC2_TableIX4_body"]["Mde"]
    value = fc2.state_space.B[STATES.index("q"), 0]
    assert _within(value, target), f"M_delta_e {value:.4f} 1/s2 (CR-2144 {target})"


def test_the_rigid_body_kinematics_in_a_are_exact_to_the_one_step_error(fc2):
    """Entries that only the rigid-body equations set, against their closed forms at a level trim
    (phi = 0). A one-step derivative with the forces held is A + (h/2) A A to first order in the
    step h (docs/modes.md): each entry is within that term of its closed form."""
    a, x0, step = fc2.state_space.A, fc2.state_space.x0, fc2.state_space.step
    theta, speed = x0[STATES.index("theta")], float(np.linalg.norm(x0[:3]))
    one_step_error = 0.5 * step * np.abs(a @ a)
    i = STATES.index
    expected = {("u", "theta"): -9.80665 * math.cos(theta), ("w", "theta"): -9.80665 * math.sin(theta),
                ("v", "phi"): 9.80665 * math.cos(theta), ("theta", "q"): 1.0, ("phi", "p"): 1.0,
                ("phi", "r"): math.tan(theta), ("psi", "r"): 1.0 / math.cos(theta),
                ("h", "theta"): speed, ("h", "u"): math.sin(theta), ("h", "w"): -math.cos(theta)}
    for (row, column), value in expected.items():
        entry = a[i(row), i(column)]
        bound = 1.2 * one_step_error[i(row), i(column)] + 1e-6 * abs(value)
        assert abs(entry - value) <= bound, f"d({row}_dot)/d{column} = {entry:.6g}, closed form {value:.6g}"
    assert np.abs(a[:, i("psi")]).max() < 1e-9                # heading changes nothing
    assert np.abs(fc2.state_space.x_dot0).max() < 1e-6        # the trim is steady


def test_longitudinal_and_lateral_motion_are_uncoupled_at_a_level_trim(fc2):
    a = fc2.state_space.A
    longitudinal, lateral = [0, 2, 4, 7], [1, 3, 5, 6]
    assert np.abs(a[np.ix_(longitudinal, lateral)]).max() < 1e-6
    assert np.abs(a[np.ix_(lateral, longitudinal)]).max() < 1e-6



def test_a_swapped_unit_with_other_names_is_linearised_through_its_own_fmu(fc2, tmp_path, renamed_fmu):
    """The EOM swapped for an FMU that calls its sideslip start value, its yaw rate and its pitch
    acceleration otherwise (with the name map): the same A and B."""
    renames = {"init_beta": "sideslip_at_start", "r": "yaw_rate", "q_dot": "pitch_acceleration"}
    source = read_ssd(DEFAULT_SSD).source_path("eom")
    swap = Swap("eom", renamed_fmu(source, tmp_path / "Eom.fmu", renames), dict(renames))
    swapped = api.linearize("FC2", variant=VARIANT, use=(swap,))
    np.testing.assert_allclose(swapped.state_space.A, fc2.state_space.A, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(swapped.state_space.B, fc2.state_space.B, rtol=1e-9, atol=1e-12)


def test_upset_linearize_prints_the_modes_table_and_json(fc2, monkeypatch, capsys):
    calls = []
    monkeypatch.setattr(api, "linearize", lambda target, **kw: calls.append((target, kw)) or fc2)
    assert cli.main(["linearize", "FC2", "--variant", VARIANT]) == 0
    text = capsys.readouterr().out
    assert "through the FMUs" in text and "communication step 0.01 s" in text
    for name in ("short period", "phugoid", "Dutch roll", "roll", "spiral"):
        assert name in text
    assert calls[0][0] == "FC2" and calls[0][1]["variant"] == VARIANT
    assert cli.main(["linearize", "FC2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [s["name"] for s in data["states"]] == list(STATES)
    assert [i["name"] for i in data["inputs"]] == ["elevator", "aileron", "rudder", "throttle"]
    assert np.array(data["A"]).shape == (10, 10) and np.array(data["B"]).shape == (10, 4)
    assert data["modes"][0]["name"] == "short period"
    assert data["modes"][0]["natural_frequency_rad_s"] == pytest.approx(fc2.modes[0].natural_frequency)


def test_an_initialization_that_does_not_settle_is_an_error_naming_the_value(built_fmus, monkeypatch):
    import master.initialization
    from upset.modes.linearize import LinearizationError

    # three sweeps leave the alpha_dot loop (eom -> aero -> eom) unsettled at FC2
    monkeypatch.setattr(master.initialization, "INITIALIZATION_SWEEPS", (2, 3))
    with pytest.raises(LinearizationError, match=r"did not settle in 3 sweeps: '(aero|eom)\."):
        api.linearize("FC2", variant=VARIANT)


def test_an_unknown_flight_condition_is_an_error_naming_the_known_ones(capsys):
    assert cli.main(["linearize", "FC99"]) == 1
    error = capsys.readouterr().err
    assert "flight condition 'FC99'" in error and "FC2_power_approach" in error


def test_a_missing_facts_file_is_an_error_naming_it(tmp_path):
    with pytest.raises(ConditionError, match="b747_facts.json"):
        load_facts(tmp_path)

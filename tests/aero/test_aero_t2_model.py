"""NASA T2 build-up (variant "t2") against the sample values of gtm/INVENTORY.md section 7,
mirror symmetry, the Hybrid Kalviste case logic (thesis eqs 3.21-3.23) and the flags."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from t2_reference import T2Reference

from upset.build import default_data_dir
from upset_aero.database import AeroDatabase, TableRecord
from upset_aero.dynamic import kalviste_split
from upset_aero.model import B747_GEOMETRY, AeroModel
from upset_aero.state import AeroState, OutOfDatabase
from upset_aero.t2_build_up import (
    MIRROR,
    T2Model,
    T2Options,
    T2SurfaceMap,
    T2Surfaces,
    map_b747_surfaces,
)
from upset_aero_build.import_t2 import MAT_RELATIVE, build_database

DATA_DIR = default_data_dir()
pytestmark = pytest.mark.skipif(not (DATA_DIR / MAT_RELATIVE).is_file(),
                                reason="T2 source data not found")
R = math.radians
BODY = {c: k for k, c in enumerate(("CX", "CY", "CZ", "Cl", "Cm", "Cn"))}
V = 120.0  # m/s


@pytest.fixture(scope="module")
def db() -> AeroDatabase:
    return build_database(DATA_DIR / MAT_RELATIVE)


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory, db):
    out = tmp_path_factory.mktemp("t2")
    db.save(out)
    return out


@pytest.fixture(scope="module")
def aero(model_dir) -> AeroModel:
    return AeroModel("t2", model_dir)


@pytest.fixture(scope="module")
def t2(db) -> T2Model:
    return T2Model(db)


def state(alpha_deg=0.0, beta_deg=0.0, **kw) -> AeroState:
    return AeroState(alpha=R(alpha_deg), beta=R(beta_deg), V_tas=kw.pop("V_tas", V), **kw)


def body(t2: T2Model, st: AeroState) -> np.ndarray:
    rows, _ = t2.evaluate(st)
    return rows.sum(axis=0).copy()


# ---------------------------------------------------------------- INVENTORY 7: static table
CL_TABLE = {0: 0.022, 4: 0.375, 8: 0.697, 10: 0.847, 11: 0.898, 12: 0.925, 13: 0.942, 14: 0.960,
            16: 0.991, 20: 1.045, 30: 1.196, 35: 1.221, 40: 1.219, 50: 1.121, 60: 0.948, 85: 0.295}
CM_TABLE = {0: 0.156, 4: 0.046, 8: -0.053, 12: -0.112, 16: -0.320, 30: -0.668, 85: -1.498}


@pytest.mark.parametrize("alpha", sorted(CL_TABLE))
def test_lift_coefficient_matches_inventory(aero, alpha):
    res = aero.evaluate(state(alpha))
    assert res.coefficient("CL") == pytest.approx(CL_TABLE[alpha], abs=6e-4)


@pytest.mark.parametrize("alpha", sorted(CM_TABLE))
def test_pitching_moment_matches_inventory(aero, alpha):
    assert aero.evaluate(state(alpha)).coefficient("Cm") == pytest.approx(CM_TABLE[alpha], abs=6e-4)


def test_drag_and_slopes_match_inventory(aero):
    assert aero.evaluate(state(0)).coefficient("CD") == pytest.approx(0.028, abs=6e-4)
    assert aero.evaluate(state(12)).coefficient("CD") == pytest.approx(0.145, abs=6e-4)
    assert aero.evaluate(state(85)).coefficient("CD") == pytest.approx(1.95, abs=6e-3)
    cl0, cl4 = (aero.evaluate(state(a)).coefficient("CL") for a in (0, 4))
    cm0, cm4 = (aero.evaluate(state(a)).coefficient("Cm") for a in (0, 4))
    assert (cl4 - cl0) / R(4) == pytest.approx(5.06, abs=0.02)
    assert (cm4 - cm0) / R(4) == pytest.approx(-1.57, abs=0.01)
    # CL max 1.221 at 35 deg; no local maximum at the 11-12 deg lift break
    cls = [aero.evaluate(state(a)).coefficient("CL") for a in range(0, 36)]
    assert np.all(np.diff(cls) > 0)


def test_trim_plausibility(aero):
    """INVENTORY 7: CL_req = 0.525 is reached at alpha ~ 6 deg."""
    assert aero.evaluate(state(6)).coefficient("CL") == pytest.approx(0.525, abs=0.02)


@pytest.mark.parametrize("alpha, cy_b, cl_b, cn_b", [
    (0, -0.0173, -0.00220, 0.00384), (10, -0.0178, -0.00272, 0.00334), (20, -0.0178, -0.00024, 0.00159)])
def test_lateral_derivatives_match_inventory(t2, alpha, cy_b, cl_b, cn_b):
    """+-5 deg central differences of the body-axis coefficients (per deg)."""
    d = (body(t2, state(alpha, 5)) - body(t2, state(alpha, -5))) / 10.0
    assert d[BODY["CY"]] == pytest.approx(cy_b, abs=6e-5)
    assert d[BODY["Cl"]] == pytest.approx(cl_b, abs=6e-6)
    assert d[BODY["Cn"]] == pytest.approx(cn_b, abs=6e-6)


def test_lateral_stability_trends(t2):
    """Cl_beta slightly positive near alpha 24-28 deg; Cn_beta negative above ~26 deg (INVENTORY 7)."""
    def deriv(alpha, k):
        return (body(t2, state(alpha, 2)) - body(t2, state(alpha, -2)))[k] / 4.0
    assert max(deriv(a, BODY["Cl"]) for a in (24, 26, 28)) > 0.0
    assert deriv(30, BODY["Cn"]) < 0.0 and deriv(20, BODY["Cn"]) > 0.0


# ---------------------------------------------------------------- INVENTORY 7: control powers
def delta(t2, **surfaces) -> np.ndarray:
    return body(t2, state(0, 0, **surfaces)) - body(t2, state(0, 0))


def test_control_powers_match_inventory(t2):
    d = delta(t2, elevator=R(10))
    assert d[BODY["Cm"]] == pytest.approx(-0.316, abs=6e-4)
    assert d[BODY["CZ"]] == pytest.approx(-0.081, abs=6e-4)
    assert delta(t2, stabilizer=R(4))[BODY["Cm"]] == pytest.approx(-0.238, abs=6e-4)
    assert delta(t2, aileron_right_inboard=R(10))[BODY["Cl"]] == pytest.approx(-0.0058, abs=6e-5)
    d = delta(t2, rudder=R(-30))
    assert d[BODY["CY"]] == pytest.approx(-0.130, abs=6e-4)
    assert d[BODY["Cn"]] == pytest.approx(0.067, abs=6e-4)
    right_wing = tuple(R(30) if panel >= 7 else 0.0 for panel in range(1, 13))
    d = delta(t2, spoilers=right_wing)
    assert d[BODY["CZ"]] == pytest.approx(0.117, abs=6e-4)
    assert d[BODY["Cl"]] == pytest.approx(0.023, abs=6e-4)
    assert delta(t2, gear=1.0)[BODY["CX"]] == pytest.approx(-0.017, abs=6e-4)


def test_rudder_mirroring_of_negative_only_table(t2):
    """+delta uses the -delta table at -beta with lateral signs flipped (INVENTORY 5.1)."""
    for beta in (0.0, 7.0):
        plus = body(t2, state(10, beta, rudder=R(20))) - body(t2, state(10, beta))
        minus_mirrored = body(t2, state(10, -beta, rudder=R(-20))) - body(t2, state(10, -beta))
        np.testing.assert_allclose(plus, MIRROR * minus_mirrored, atol=1e-13)
    assert (body(t2, state(0, 0, rudder=R(30))) - body(t2, state(0, 0)))[BODY["Cn"]] == \
        pytest.approx(-0.067, abs=6e-4)  # + = TE left -> nose left


def test_left_aileron_is_mirrored_right_table(t2):
    left = body(t2, state(12, 4, aileron_left_inboard=R(15))) - body(t2, state(12, 4))
    right = body(t2, state(12, -4, aileron_right_inboard=R(15))) - body(t2, state(12, -4))
    np.testing.assert_allclose(left, MIRROR * right, atol=1e-13)


def test_elevator_segment_coupling_arms(t2):
    """Right-only elevator segments give Cl = sum(a_i CZ_i) with a = +0.03, +0.07 (INVENTORY 5.1)."""
    surfaces = T2Surfaces(elevator=(0.0, 0.0, 10.0, 10.0))
    rows, _ = t2.evaluate_t2(0.0, 0.0, V, 0.0, 0.0, 0.0, surfaces)
    seg = rows[2]
    cz_seg = seg[BODY["CZ"]] / 2.0  # two equal segments
    assert seg[BODY["Cl"]] == pytest.approx((0.03 + 0.07) * cz_seg, rel=1e-12)
    all_four = T2Surfaces(elevator=(10.0,) * 4)
    rows4, _ = t2.evaluate_t2(0.0, 0.0, V, 0.0, 0.0, 0.0, all_four)
    assert rows4[2][BODY["Cl"]] == pytest.approx(0.0, abs=1e-15)
    assert rows4[2][BODY["CZ"]] == pytest.approx(2 * seg[BODY["CZ"]], rel=1e-12)


def test_flaps_are_per_degree_constants(t2, db):
    d = delta(t2, flaps=R(20))
    expected = 20.0 * sum(db.constant(k) for k in ("flaplob", "flaplib", "flaprib", "flaprob"))
    np.testing.assert_allclose(d, expected, atol=1e-14)


def test_b747_surface_mapping():
    """Thesis 3.4.2: equal angles; T2 spoilers = mean of the B-747 panel groups; inboard aileron drives T2."""
    spoilers = tuple(R(v) for v in (1, 2, 3, 4, 10, 12, 14, 16, 5, 6, 7, 8))
    st = state(5, 0, elevator=R(-7), stabilizer=R(-2), aileron_left_inboard=R(-8),
               aileron_left_outboard=R(-20), aileron_right_inboard=R(8), aileron_right_outboard=R(3),
               spoilers=spoilers, rudder=R(4), flaps=R(10), gear=0.5)
    s = map_b747_surfaces(st, T2SurfaceMap())
    assert s.elevator == pytest.approx((-7,) * 4) and s.stabilizer == pytest.approx(-2)
    assert (s.aileron_left, s.aileron_right) == pytest.approx((-8, 8))
    assert s.spoiler_left_outboard == pytest.approx(2.5) and s.spoiler_left_inboard == pytest.approx(11)
    assert s.spoiler_right_inboard == pytest.approx(15) and s.spoiler_right_outboard == pytest.approx(6.5)
    assert (s.rudder_upper, s.rudder_lower) == pytest.approx((4, 4)) and s.flaps == pytest.approx((10,) * 4)
    s2 = map_b747_surfaces(st, T2SurfaceMap(aileron_inboard_weight=0.5, aileron_outboard_weight=0.5))
    assert (s2.aileron_left, s2.aileron_right) == pytest.approx((-14, 5.5))


# ---------------------------------------------------------------- dynamic data (INVENTORY 7)
def ls_slope(x, y) -> float:
    x, y = np.asarray(x), np.asarray(y)
    return float(np.polyfit(x, y, 1)[0])


def seven_smallest(axis) -> np.ndarray:
    bp = axis.breakpoints
    return bp[np.argsort(np.abs(bp))[:7]]


def test_roll_damping_table(t2):
    table = t2.t_p
    rates = seven_smallest(table.axes[1])
    cl = [table.lookup(0.0, x)[BODY["Cl"]] for x in rates]
    assert ls_slope(rates, cl) == pytest.approx(-0.36, abs=0.01)


def test_pitch_damping_through_the_build_up(t2):
    """Pure pitch rate: Kalviste case 3 (omega = 0), q^ = q c/2V -> dC3_q slopes CZq ~ -22, Cmq ~ -45."""
    q_hats = seven_smallest(t2.t_q.axes[1])
    values = [body(t2, state(0, 0, q=qh * 2 * V / B747_GEOMETRY.chord)) for qh in q_hats]
    assert t2.last_split.case == 3
    assert ls_slope(q_hats, [v[BODY["CZ"]] for v in values]) == pytest.approx(-22, abs=1.0)
    assert ls_slope(q_hats, [v[BODY["Cm"]] for v in values]) == pytest.approx(-45, abs=1.0)


def test_yaw_damping_through_the_build_up(t2):
    r_hats = seven_smallest(t2.t_r.axes[1])

    def slopes(alpha):
        values = [body(t2, state(alpha, 0, r=rh * 2 * V / B747_GEOMETRY.span)) - body(t2, state(alpha))
                  for rh in r_hats]
        assert t2.last_split.case == 3  # p = 0: no rotation about the velocity vector
        return {c: ls_slope(r_hats, [v[BODY[c]] for v in values]) for c in ("CY", "Cl", "Cn")}

    at0 = slopes(0)
    assert at0["Cn"] == pytest.approx(-0.36, abs=0.01)
    assert at0["CY"] == pytest.approx(0.83, abs=0.01)
    assert at0["Cl"] == pytest.approx(0.07, abs=0.01)
    assert slopes(26)["Cl"] == pytest.approx(0.45, abs=0.01)


def test_rotary_balance_roll_damping(t2):
    """Pure roll at alpha = beta = 0 rotates about the velocity vector: Cl = -+0.14 at Omega^ = +-0.5."""
    for sign in (1.0, -1.0):
        st = state(0, 0, p=sign * 0.5 * 2 * V / B747_GEOMETRY.span)
        rows, _ = t2.evaluate(st)
        assert t2.last_split.case == 1
        assert rows[1][BODY["Cl"]] == pytest.approx(-sign * 0.14, abs=0.005)


def test_forced_oscillation_zero_rate_offsets(db):
    """Option: subtract the zero-rate values (default) or keep them as GTM_DesignSim (INVENTORY 8.3)."""
    subtract = T2Model(db, T2Options(subtract_fo_zero_rate=True))
    keep = T2Model(db, T2Options(subtract_fo_zero_rate=False))
    for alpha in (-20, 0, 20, 40, 55, 80):
        rows, _ = subtract.evaluate(state(alpha))
        np.testing.assert_array_equal(rows[1], np.zeros(6))
    rows, _ = keep.evaluate(state(40))
    q_zero = db.record("dC3_q").data[list(db.record("dC3_q").breakpoints[0]).index(40.0), 7]
    p_zero = db.record("dC3_p").data[list(db.record("dC3_p").breakpoints[0]).index(40.0), 7]
    assert rows[1][BODY["Cm"]] == pytest.approx(q_zero[2], abs=1e-12) and abs(q_zero[2]) > 0.005
    assert rows[1][BODY["CY"]] == pytest.approx(p_zero[0] + keep.t_r.lookup(40.0, 0.0)[BODY["CY"]],
                                                abs=1e-12)
    # slopes are the same with either option
    st = state(40, q=0.002 * 2 * V / B747_GEOMETRY.chord)
    d_sub = subtract.evaluate(st)[0][1].copy() - subtract.evaluate(state(40))[0][1]
    d_keep = keep.evaluate(st)[0][1].copy() - keep.evaluate(state(40))[0][1]
    np.testing.assert_allclose(d_sub, d_keep, atol=1e-12)


# ---------------------------------------------------------------- Hybrid Kalviste (INVENTORY 5.2)
def test_kalviste_coordinated_rotation_selects_case_2():
    """Rates exactly about the velocity vector: both candidates pass, B (thesis case 2) wins."""
    a, b, w = R(30), R(10), 0.2
    s = kalviste_split(w * math.cos(a) * math.cos(b), w * math.sin(b), w * math.sin(a) * math.cos(b), a, b)
    assert s.case == 2
    assert s.omega == pytest.approx(w)
    assert (s.p_osc, s.q_osc, s.r_osc) == pytest.approx((0.0, 0.0, 0.0), abs=1e-15)


def test_kalviste_case_1_roll_dominated_small_alpha():
    a = R(10)
    s = kalviste_split(0.1, 0.03, 0.05, a, 0.0)
    assert s.case == 1
    omega = 0.1 / math.cos(a)
    assert s.omega == pytest.approx(omega)
    assert s.p_osc == 0.0
    assert s.r_osc == pytest.approx(0.05 - omega * math.sin(a))
    assert s.q_osc == pytest.approx(0.03)  # beta = 0


def test_kalviste_case_2_spin_like_high_alpha():
    a, b = R(60), R(5)
    s = kalviste_split(0.08, 0.01, 0.1, a, b)
    assert s.case == 2
    omega = 0.1 / (math.sin(a) * math.cos(b))
    assert s.omega == pytest.approx(omega)
    assert s.r_osc == 0.0
    assert s.p_osc == pytest.approx(0.08 - omega * math.cos(a) * math.cos(b))
    assert s.q_osc == pytest.approx(0.01 - omega * math.sin(b))


def test_kalviste_case_3_uncoordinated():
    s = kalviste_split(0.1, 0.02, -0.05, R(20), R(3))
    assert s.case == 3
    assert (s.omega, s.p_osc, s.q_osc, s.r_osc) == (0.0, 0.1, 0.02, -0.05)
    assert kalviste_split(0.0, 0.1, 0.0, R(20), 0.0).case == 3      # pure pitch
    assert kalviste_split(0.0, 0.0, 0.1, R(20), 0.0).case == 3      # pure yaw at alpha > 0
    assert kalviste_split(0.0, 0.0, 0.0, R(20), 0.0).case == 3


def test_rotary_rate_is_clipped_and_flagged(t2):
    big = state(30, 0, p=2.0 * 2 * V / B747_GEOMETRY.span * math.cos(R(30)),
                r=2.0 * 2 * V / B747_GEOMETRY.span * math.sin(R(30)))
    rows, flags = t2.evaluate(big)
    at_limit = state(30, 0, p=0.5 * 2 * V / B747_GEOMETRY.span * math.cos(R(30)),
                     r=0.5 * 2 * V / B747_GEOMETRY.span * math.sin(R(30)))
    rows_limit, flags_limit = t2.evaluate(at_limit)
    assert flags & OutOfDatabase.RATE and not flags_limit & OutOfDatabase.RATE
    np.testing.assert_allclose(rows[1], rows_limit[1], atol=1e-12)


# ---------------------------------------------------------------- symmetry
def mirrored(st: AeroState) -> AeroState:
    return replace(st, beta=-st.beta, p=-st.p, r=-st.r, beta_dot=-st.beta_dot,
                   aileron_left_inboard=st.aileron_right_inboard,
                   aileron_right_inboard=st.aileron_left_inboard,
                   aileron_left_outboard=st.aileron_right_outboard,
                   aileron_right_outboard=st.aileron_left_outboard,
                   spoilers=tuple(reversed(st.spoilers)), rudder=-st.rudder)


def symmetrised(db: AeroDatabase) -> AeroDatabase:
    """The T2 data made exactly mirror-symmetric (the real data are only nearly so)."""
    out = AeroDatabase("t2sym", constants=dict(db.constants))
    for name, rec in db.tables.items():
        data = rec.data
        if name == "C6_bas":
            data = 0.5 * (data + MIRROR * data[:, ::-1])
        elif name == "dC3_ele":
            data = 0.5 * (data + data[:, ::-1])
        elif name == "dC6_w":
            data = 0.5 * (data + MIRROR * data[:, ::-1, ::-1])
        elif name in ("dC3_p", "dC3_r"):  # [CY Cl Cn] odd in the rate
            data = 0.5 * (data - data[:, ::-1])
        out.add_table(TableRecord(name, rec.axis_names, rec.breakpoints, data, rec.outputs))
    return out


def random_states(n: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        x = rng.uniform(-1.0, 1.0, 30)
        yield AeroState(
            alpha=R(-10 + 100 * (x[0] + 1) / 2), beta=R(50 * x[1]), V_tas=60 + 100 * abs(x[2]),
            p=0.5 * x[3], q=0.2 * x[4], r=0.5 * x[5], elevator=R(25 * x[6]), stabilizer=R(12 * x[7]),
            aileron_left_inboard=R(25 * x[8]), aileron_right_inboard=R(25 * x[9]),
            aileron_left_outboard=R(25 * x[10]), aileron_right_outboard=R(25 * x[11]),
            spoilers=tuple(R(50 * v) if v > 0 else 0.0 for v in x[12:24]), rudder=R(35 * x[24]),
            flaps=R(30 * abs(x[25])), gear=abs(x[26]))


def test_mirror_symmetry_of_the_build_up(db):
    """beta -> -beta with mirrored rates and controls flips CY, Cl, Cn and keeps CX, CZ, Cm."""
    model = T2Model(symmetrised(db))
    for st in random_states(200, 3):
        a = body(model, st)
        b = body(model, mirrored(st))
        np.testing.assert_allclose(b, MIRROR * a, atol=1e-12)


def test_mirror_symmetry_with_the_real_data(t2):
    """Lateral basic data are exactly antisymmetric; the surfaces are mirrored by construction."""
    for st in random_states(100, 4):
        st = replace(st, p=0.0, q=0.0, r=0.0, elevator=0.0, stabilizer=0.0)
        rows, _ = t2.evaluate(st)
        a = rows.copy()
        b, _ = t2.evaluate(mirrored(st))
        lat = [1, 3, 5]
        np.testing.assert_allclose(b[0][lat], -a[0][lat], atol=1e-12)           # basic
        for k in (4, 5, 6):                                                      # aileron spoiler rudder
            np.testing.assert_allclose(b[k], MIRROR * a[k], atol=1e-12)


# ---------------------------------------------------------------- fast path, flags, robustness
def test_fast_path_equals_reference_build_up(db, t2):
    ref = T2Reference(db)
    for st in random_states(300, 5):
        a, fa = t2.evaluate(st)
        a = a.copy()
        b, fb = ref.evaluate(st)
        np.testing.assert_allclose(a, b, atol=1e-12, rtol=0)
        assert fa == fb


def test_out_of_database_flags(t2):
    assert t2.evaluate(state(10, 5))[1] == 0
    assert t2.evaluate(state(88))[1] & OutOfDatabase.ALPHA_HIGH
    assert t2.evaluate(state(-8))[1] & OutOfDatabase.ALPHA_LOW
    assert t2.evaluate(state(10, 50))[1] & OutOfDatabase.BETA
    assert t2.evaluate(state(10, elevator=R(25)))[1] == OutOfDatabase.CONTROL
    assert t2.evaluate(state(10, rudder=R(50)))[1] == OutOfDatabase.CONTROL
    assert t2.evaluate(state(10, flaps=R(35)))[1] == OutOfDatabase.FLAPS
    assert t2.evaluate(state(10, q=0.02 * 2 * V / B747_GEOMETRY.chord))[1] == OutOfDatabase.RATE
    assert t2.evaluate(state(55))[1] == OutOfDatabase.RATE  # dC3_q ends at alpha 50 (extrapolated)


def test_extrapolation_is_linear_and_finite(t2):
    """Beyond the grid every table continues its edge interval (INVENTORY 5.4)."""
    c85, c80, c90 = (body(t2, state(a)) for a in (85, 80, 90))
    np.testing.assert_allclose(c90 - c85, c85 - c80, atol=1e-9)
    extreme = state(179, 89, p=20, q=20, r=-20, elevator=R(89), rudder=R(-89),
                    spoilers=(R(89),) * 12, flaps=R(89), V_tas=0.01)
    rows, flags = t2.evaluate(extreme)
    assert np.all(np.isfinite(rows)) and flags

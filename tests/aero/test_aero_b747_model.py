"""Baseline B-747 model (thesis eqs 3.7-3.12) against NASA CR-2144 and basic physics.

Reference values are read from ``b747/b747_facts.json`` in the data directory
(CR-2144 flight conditions and nondimensional derivatives, as transcribed there).
Deviations beyond the stated tolerance are explained in docs/aero_b747.md
("Validation") and asserted here at their documented value.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as hs
from scipy.optimize import brentq

from upset.build import default_data_dir
from upset_aero.b747_build_up import B_REF, CBAR_REF, FT, B747Original, density_altitude_ft
from upset_aero.database import load_b747_tables as load_database
from upset_aero.state import COEFFICIENTS, AeroState, AeroTerms, OutOfDatabase
from upset_aero.tables import Axis, OutOfRange, Table
from upset_aero_build.import_b747 import JSON_RELPATH, import_b747
from upset_common.physics import RAD_PER_DEG

DATA_DIR = default_data_dir()
FACTS_PATH = DATA_DIR / "b747" / "b747_facts.json"
pytestmark = pytest.mark.skipif(not (DATA_DIR / JSON_RELPATH).is_file() or not FACTS_PATH.is_file(),
                                reason=f"B-747 source data not found under {DATA_DIR}")
I = {c: k for k, c in enumerate(COEFFICIENTS)}


@pytest.fixture(scope="module")
def db_path(tmp_path_factory):
    return import_b747(DATA_DIR, tmp_path_factory.mktemp("b747db"))


@pytest.fixture(scope="module")
def model(db_path):
    return B747Original(db_path, OutOfRange.HOLD)


@pytest.fixture(scope="module")
def model_extrapolate(db_path):
    return B747Original(db_path, OutOfRange.EXTRAPOLATE)


@pytest.fixture(scope="module")
def facts():
    return json.loads(FACTS_PATH.read_text())


def isa(h_m: float) -> tuple[float, float]:
    """ISA density [kg/m3] and speed of sound [m/s] at geopotential height h (to 20 km)."""
    if h_m < 11000.0:
        t = 288.15 - 0.0065 * h_m
        rho = 1.225 * (t / 288.15) ** 4.2558797
    else:
        t = 216.65
        rho = 0.363918 * math.exp(-(h_m - 11000.0) * 9.80665 / (287.05287 * t))
    return rho, math.sqrt(1.4 * 287.05287 * t)


#: Configuration of each CR-2144 condition (b747_facts.json flight_conditions_CR2144 'config').
CONFIG = {"FC1_landing": (30.0, 1.0), "FC2_power_approach": (20.0, 0.0), "FC5": (0.0, 0.0),
          "FC7": (0.0, 0.0), "FC9_cruise": (0.0, 0.0), "FC10": (0.0, 0.0)}


def trim_state(model: B747Original, fc: dict, name: str) -> AeroState:
    """The CR-2144 condition in free air (2000 ft above ground), elevator 0, stabilizer as given or
    trimmed for Cm = 0 (CR-2144 gives it only for FC2)."""
    flaps, gear = CONFIG[name]
    rho, a = isa(fc["h_ft"] * FT)
    st = AeroState(alpha=fc["alpha_deg"] * RAD_PER_DEG, beta=0.0, V_tas=fc["M"] * a, rho=rho, mach=fc["M"],
                   altitude=(fc["h_ft"] + 2000.0) * FT, flaps=flaps * RAD_PER_DEG, gear=gear, nz=1.0)
    if "stab_deg" in fc:
        return replace(st, stabilizer=fc["stab_deg"] * RAD_PER_DEG)
    stab = brentq(lambda s: model.coefficients(replace(st, stabilizer=s * RAD_PER_DEG)).Cm, -12.0, 6.0)
    return replace(st, stabilizer=stab * RAD_PER_DEG)


def reference(facts: dict, name: str, coefficient: str) -> float:
    """CR-2144's trim value of ``coefficient`` (CL, CD) at condition ``name``."""
    nd = facts["nondimensional_derivatives"]
    if name == "FC1_landing":
        return nd["FC1_landing_TableIX1"][coefficient]
    if name == "FC2_power_approach":
        return nd["FC2_power_approach_TableIX2"][coefficient]
    clean = nd["clean_FC5_7_9_10_Caughey_Table5.3"]
    return clean[coefficient][["FC5", "FC7", "FC9_cruise", "FC10"].index(name)]


def reference_CL(facts: dict, name: str) -> float:
    return reference(facts, name, "CL")


# --------------------------------------------------------------------------- trim lift

#: Relative CL error (model/CR-2144 - 1) beyond 5 % that docs/aero_b747.md explains:
#: FC5 (M 0.5): the flaps-up lift graph 2.0-8 is digitised at Mach 0.3 and 0.8 only, so linear
#: interpolation at M 0.5 overstates the compressibility rise; FC10 (M 0.9): transonic lift of
#: graph 2.0-8 between its M 0.84 and 0.97 columns.
EXPLAINED_CL_ERROR = {"FC5": 0.083, "FC10": -0.084}


@pytest.mark.parametrize("name", list(CONFIG))
def test_trim_lift_matches_CR2144(model, facts, name):
    fc = facts["flight_conditions_CR2144"][name]
    CL = model.coefficients(trim_state(model, fc, name)).CL
    err = CL / reference_CL(facts, name) - 1.0
    if name in EXPLAINED_CL_ERROR:
        assert err == pytest.approx(EXPLAINED_CL_ERROR[name], abs=0.01)
    else:
        assert abs(err) < 0.05, f"{name}: CL {CL:.3f} vs {reference_CL(facts, name)} ({100 * err:+.1f} %)"


#: Flaps-up conditions of CR-2144 (clean): their trim drag is compared at the trim lift.
CLEAN = ("FC5", "FC7", "FC9_cruise", "FC10")


def at_trim_lift(model: B747Original, fc: dict, name: str, facts: dict,
                 mach: float | None = None) -> AeroState:
    """The CR-2144 condition at the angle of attack where the model's CL is CR-2144's trim CL (Cm
    trimmed by the stabilizer): the lift a trimmed airplane flies with, whatever the lift-curve
    error, so that the drag is compared at the same lift. ``mach`` moves the condition at constant
    altitude and CL."""
    if mach is not None:
        fc = {**fc, "M": mach}
    target = reference_CL(facts, name)
    alpha = brentq(lambda a: model.coefficients(trim_state(model, {**fc, "alpha_deg": a}, name)).CL - target,
                   -5.0, 15.0)
    return trim_state(model, {**fc, "alpha_deg": alpha}, name)


@pytest.mark.parametrize("name", ["FC1_landing", "FC2_power_approach"])
def test_flaps_down_trim_drag_matches_CR2144(model, facts, name):
    fc = facts["flight_conditions_CR2144"][name]
    CD = model.coefficients(trim_state(model, fc, name)).CD
    err = CD / reference(facts, name, "CD") - 1.0
    assert abs(err) < 0.02, f"{name}: CD {CD:.4f} ({err:+.1%})"


@pytest.mark.parametrize("name", CLEAN)
def test_flaps_up_trim_drag_within_5_percent_of_CR2144(model, facts, name):
    """Graph 3.0-8/9 as imported (a parabolic polar through the digitised CL* rows, Lock's drag rise
    between the M 0.7 and 0.92 columns; docs/aero_b747.md, "Flaps-up drag") at the trim lift."""
    fc = facts["flight_conditions_CR2144"][name]
    CD = model.coefficients(at_trim_lift(model, fc, name, facts)).CD
    err = CD / reference(facts, name, "CD") - 1.0
    assert abs(err) < 0.05, f"{name}: CD {CD:.4f} vs {reference(facts, name, 'CD')} ({err:+.1%})"


def test_cruise_drag_mach_slope_within_30_percent_of_CR2144(model, facts):
    """dCD/dM at constant CL at FC9 (40,000 ft, M 0.8): CR-2144 0.0275; the straight line between
    the M 0.7 and 0.92 columns of graph 3.0-8/9 gave about 0.17 (six times)."""
    fc = facts["flight_conditions_CR2144"]["FC9_cruise"]
    dm = 0.01
    high, low = (model.coefficients(at_trim_lift(model, fc, "FC9_cruise", facts, fc["M"] + s * dm)).CD
                 for s in (1.0, -1.0))
    slope = (high - low) / (2.0 * dm)
    cr2144 = facts["nondimensional_derivatives"]["clean_FC5_7_9_10_Caughey_Table5.3"]["CD_M"][2]
    assert slope == pytest.approx(cr2144, rel=0.30), f"CD_M {slope:.4f} vs {cr2144}"


def test_flaps_up_drag_rises_with_alpha_near_the_CR2144_slope_at_FC5(model, facts):
    """dCD/dalpha at FC5 at the trim lift: CR-2144 0.366 per rad; the straight lines of graph
    3.0-8/9 gave 0.945 (the chord from CL* 0.6 to 1.3)."""
    fc = facts["flight_conditions_CR2144"]["FC5"]
    st = at_trim_lift(model, fc, "FC5", facts)
    h = 0.5 * RAD_PER_DEG
    slope = (model.coefficients(replace(st, alpha=st.alpha + h)).CD
             - model.coefficients(replace(st, alpha=st.alpha - h)).CD) / (2.0 * h)
    reference = facts["nondimensional_derivatives"]["clean_FC5_7_9_10_Caughey_Table5.3"]["CD_alpha"][0]
    print(f"FC5 dCD/dalpha {slope:.3f} vs {reference}")
    assert 0.8 < slope / reference < 1.3


def test_tables_use_wing_alpha_two_degrees_above_body_alpha(db_path, facts):
    """SOURCES.md gap 1: indexing with FRL alpha misses CR-2144 trim lift by 13-51 %, FRL alpha + 2 deg
    by at most 8.4 %."""
    errors = {}
    for offset in (0.0, 2.0):
        m = B747Original(db_path, OutOfRange.HOLD, alpha_offset_deg=offset)
        errors[offset] = [abs(m.coefficients(trim_state(m, facts["flight_conditions_CR2144"][n], n)).CL
                              / reference_CL(facts, n) - 1.0) for n in CONFIG if n != "FC1_landing"]
    assert min(errors[0.0]) > 0.10
    assert max(errors[2.0]) < 0.09
    assert np.mean(errors[2.0]) < 0.06


# --------------------------------------------------------------------------- derivatives


def derivatives(model: B747Original, st: AeroState, flaps_down: bool) -> dict[str, float]:
    """Finite-difference stability derivatives per rad (rates nondimensional, stability axes)."""
    c = model.coefficients

    def central(field: str, h: float, coefficient: str) -> float:
        x = getattr(st, field)
        hi = c(replace(st, **{field: x + h})).total[I[coefficient]]
        lo = c(replace(st, **{field: x - h})).total[I[coefficient]]
        return (hi - lo) / (2.0 * h)

    ca, sa = math.cos(st.alpha), math.sin(st.alpha)
    hat_lat = B_REF / (2.0 * st.V_tas)
    hat_lon = CBAR_REF / (2.0 * st.V_tas)
    rate = 0.01 / hat_lat

    def stab_rate(p_s: float, r_s: float, coefficient: str) -> float:
        p, r = p_s * ca - r_s * sa, p_s * sa + r_s * ca
        hi = c(replace(st, p=p, r=r)).total[I[coefficient]]
        lo = c(replace(st, p=-p, r=-r)).total[I[coefficient]]
        return (hi - lo) / (2.0 * 0.01)

    def ailerons(x: float) -> AeroState:
        # wheel schedule assumed for CR-2144's "outboard effects included": outboard at 15/20 of the
        # inboard deflection TE down and 25/20 TE up (full wheel = full travel, thesis Table 3.1);
        # outboard ailerons locked out flaps up.
        g = (lambda d: d * 15.0 / 20.0 if d > 0 else d * 25.0 / 20.0) if flaps_down else (lambda d: 0.0)
        return replace(st, aileron_left_inboard=x, aileron_right_inboard=-x,
                       aileron_left_outboard=g(x), aileron_right_outboard=g(-x))

    x = 2.0 * RAD_PER_DEG  # each inboard aileron; CR-2144 delta_a = left + right = 2x
    return {
        "CL_alpha": central("alpha", 0.5 * RAD_PER_DEG, "CL"),
        "Cm_alpha": central("alpha", 0.5 * RAD_PER_DEG, "Cm"),
        "Cm_q": central("q", 0.01 / hat_lon, "Cm") / hat_lon,
        "Cl_beta": central("beta", 1.0 * RAD_PER_DEG, "Cl"),
        "Cn_beta": central("beta", 1.0 * RAD_PER_DEG, "Cn"),
        "CY_beta": central("beta", 1.0 * RAD_PER_DEG, "CY"),
        "Cl_p": stab_rate(rate, 0.0, "Cl"),
        "Cn_r": stab_rate(0.0, rate, "Cn"),
        "Cl_da": (c(ailerons(x)).Cl - c(ailerons(-x)).Cl) / (4.0 * x),
        "Cn_dr": central("rudder", 2.0 * RAD_PER_DEG, "Cn"),
    }


#: (condition, derivative) -> model value for deviations beyond 15 % that docs/aero_b747.md explains.
EXPLAINED = {
    # flaps-30 lift graph 2.0-7 is piecewise linear on a 5-deg grid; trim alpha_wing 10.5 deg sits
    # just above the 10-deg breakpoint where the table slope drops to 4.7/rad
    ("FC1_landing", "CL_alpha"): 4.46,
    # graph 5.0-27 (outboard ailerons) digitised flap- and alpha-independent: no FC1/FC2 difference
    ("FC1_landing", "Cl_da"): 0.0435,
    # D6-30643 graph 4.0-10 (Mach effect on the flaps-up basic Cm) is missing in the digitisation
    # (TODO in the source file), and FC5's trim alpha sits on the kink of graph 4.0-8 at 9 deg
    ("FC5", "Cm_alpha"): -0.812,
    ("FC10", "Cm_alpha"): -0.940,
}


def reference_derivatives(facts: dict, name: str) -> dict[str, float]:
    nd = facts["nondimensional_derivatives"]
    keys = ("CL_alpha", "Cm_alpha", "Cm_q", "Cl_beta", "Cn_beta", "Cl_p", "Cn_r", "Cl_da", "Cn_dr")
    if name in ("FC1_landing", "FC2_power_approach"):
        table = nd["FC1_landing_TableIX1" if name == "FC1_landing" else "FC2_power_approach_TableIX2"]
        return {k: table[k] for k in keys}
    clean = nd["clean_FC5_7_9_10_Caughey_Table5.3"]
    k = ["FC5", "FC7", "FC9_cruise", "FC10"].index(name)
    ref = {d: clean[d][k] for d in ("CL_alpha", "Cm_alpha", "Cm_q")}
    if name == "FC9_cruise":  # lateral set of the same condition, Etkin stability axes (same signs)
        etkin = nd["FC9_Etkin_stability_axes"]
        ref.update({d: etkin[d] for d in ("Cl_beta", "Cn_beta", "Cl_p", "Cn_r", "Cn_dr")})
    return ref


def _cases() -> list[tuple[str, str]]:
    """Every (condition, derivative) with a CR-2144 value in b747_facts.json."""
    if not FACTS_PATH.is_file():
        return []
    facts = json.loads(FACTS_PATH.read_text())
    return [(n, d) for n in CONFIG for d in reference_derivatives(facts, n)]


CASES = _cases()


@pytest.fixture(scope="module")
def model_derivatives(model, facts):
    return {n: derivatives(model, trim_state(model, facts["flight_conditions_CR2144"][n], n),
                           CONFIG[n][0] > 0) for n in CONFIG}


@pytest.mark.parametrize(("name", "derivative"), CASES)
def test_derivative_matches_CR2144(model_derivatives, facts, name, derivative):
    ref = reference_derivatives(facts, name)
    value = model_derivatives[name][derivative]
    if (name, derivative) in EXPLAINED:
        assert value == pytest.approx(EXPLAINED[(name, derivative)], rel=0.03)
        assert abs(value / ref[derivative] - 1.0) > 0.15   # still a real deviation: keep the docs honest
    else:
        assert value == pytest.approx(ref[derivative], rel=0.15), f"{name} {derivative}"


# --------------------------------------------------------------------------- symmetry and signs

BASE = AeroState(alpha=6.0 * RAD_PER_DEG, beta=0.0, V_tas=140.0, rho=1.1, mach=0.42, altitude=500.0,
                 flaps=20 * RAD_PER_DEG)


def test_mirror_symmetry(model, model_extrapolate):
    asym = replace(BASE, beta=7.0 * RAD_PER_DEG, p=0.1, r=-0.05, beta_dot=0.02, rudder=5 * RAD_PER_DEG,
                   aileron_left_inboard=8 * RAD_PER_DEG, aileron_right_inboard=-8 * RAD_PER_DEG,
                   aileron_left_outboard=6 * RAD_PER_DEG, aileron_right_outboard=-10 * RAD_PER_DEG,
                   spoilers=tuple(d * RAD_PER_DEG for d in (0, 10, 12, 14, 5, 0, 0, 0, 0, 0, 0, 3)),
                   altitude=12.0)
    for m in (model, model_extrapolate):
        for st in (asym, replace(asym, alpha=30 * RAD_PER_DEG, beta=25 * RAD_PER_DEG)):
            a, b = m.coefficients(st), m.coefficients(st.mirrored())
            sign = np.array([1, 1, -1, -1, 1, -1])   # CL CD CY Cl Cm Cn
            np.testing.assert_allclose(b.total, sign * a.total, atol=1e-12)
            assert a.Cl != 0.0 and a.Cn != 0.0 and a.CY != 0.0


def test_control_signs_follow_the_icd(model):
    c = model.coefficients
    d = 5 * RAD_PER_DEG
    assert c(replace(BASE, elevator=-d)).Cm > c(BASE).Cm and c(replace(BASE, elevator=-d)).CL < c(BASE).CL
    assert c(replace(BASE, stabilizer=-d)).Cm > c(BASE).Cm
    left_down = replace(BASE, aileron_left_inboard=d, aileron_right_inboard=-d)
    assert c(left_down).Cl > 0.0                                 # left TE down -> right wing down
    rud = c(replace(BASE, rudder=d))
    assert rud.Cn < 0.0 and rud.CY > 0.0 and rud.Cl > 0.0         # TE left: nose left, force right
    left_spoiler = c(replace(BASE, spoilers=(20 * RAD_PER_DEG,) + (0.0,) * 11))
    assert left_spoiler.Cl < 0.0 and left_spoiler.Cn < 0.0 and left_spoiler.CL < c(BASE).CL
    both = c(replace(BASE, spoilers=tuple(s * RAD_PER_DEG
                                          for s in (20, 20, 20, 20, 10, 10, 10, 10, 20, 20, 20, 20))))
    assert both.Cl == pytest.approx(0.0, abs=1e-12) and both.CD > c(BASE).CD
    assert c(replace(BASE, gear=1.0)).CD > c(BASE).CD
    assert c(replace(BASE, flaps=30 * RAD_PER_DEG)).CL > c(replace(BASE, flaps=10 * RAD_PER_DEG)).CL


def test_ground_effect_raises_lift_near_the_ground(model):
    near, far = replace(BASE, altitude=8.0), replace(BASE, altitude=300.0)
    assert model.coefficients(near).term("ground_effect", "CL") > 0.05
    assert model.coefficients(far).term("ground_effect", "CL") == 0.0


def test_cg_term_of_eq_3_9(db_path):
    aft = B747Original(db_path, OutOfRange.HOLD, cg_frac_mac=0.30)
    ref = B747Original(db_path, OutOfRange.HOLD, cg_frac_mac=0.25)
    st = replace(BASE, altitude=300.0)
    a, r = aft.coefficients(st), ref.coefficients(st)
    assert a.term("cg", "Cm") == pytest.approx(a.CL * 0.05)
    assert r.term("cg", "Cm") == 0.0


def test_rudder_drag_scale(db_path):
    st = replace(BASE, rudder=25 * RAD_PER_DEG, altitude=300.0)
    full = B747Original(db_path, OutOfRange.HOLD).coefficients(st).term("rudder", "CD")
    scaled = B747Original(db_path, OutOfRange.HOLD, rudder_drag_scale=0.1)
    tenth = scaled.coefficients(st).term("rudder", "CD")
    assert full == pytest.approx(0.008) and tenth == pytest.approx(0.0008)   # graph 3.0-19 (corrected)


def test_breakdown_sums_to_total(model):
    t = model.coefficients(replace(BASE, beta=3 * RAD_PER_DEG, q=0.05, rudder=0.05, gear=1.0, altitude=10.0))
    np.testing.assert_allclose(sum(t.terms.values()), t.total, atol=1e-15)


def test_stability_to_body_axes():
    alpha = 10 * RAD_PER_DEG
    body = AeroTerms(total=np.array([1.0, 0.1, 0.2, 0.01, -0.05, 0.02])).body_coefficients(alpha)
    cx, cy, cz, cl, cm, cn = body
    # thesis eqs 3.15-3.20 take the body values back to stability axes
    assert cx * math.sin(alpha) - cz * math.cos(alpha) == pytest.approx(1.0)
    assert -cx * math.cos(alpha) - cz * math.sin(alpha) == pytest.approx(0.1)
    assert cl * math.cos(alpha) + cn * math.sin(alpha) == pytest.approx(0.01)
    assert -cl * math.sin(alpha) + cn * math.cos(alpha) == pytest.approx(0.02)
    assert (cy, cm) == (0.2, -0.05)


def test_density_altitude_inverts_isa():
    for h in (0.0, 3000.0, 11000.0, 12192.0):
        assert density_altitude_ft(isa(h)[0]) * FT == pytest.approx(h, abs=1.0)


# --------------------------------------------------------------------------- envelope variants


def test_hold_and_extrapolate_agree_inside_and_differ_beyond_the_data(model, model_extrapolate):
    inside = replace(BASE, alpha=12 * RAD_PER_DEG)
    np.testing.assert_allclose(model.coefficients(inside).total, model_extrapolate.coefficients(inside).total)
    beyond = replace(BASE, alpha=40 * RAD_PER_DEG)
    edge = replace(BASE, alpha=23 * RAD_PER_DEG)                       # alpha_wing 25 = last breakpoint
    held = model.coefficients(beyond)
    assert held.term("basic", "CL") == pytest.approx(model.coefficients(edge).term("basic", "CL"))
    ext = model_extrapolate.coefficients(beyond)
    assert ext.term("basic", "CL") != pytest.approx(held.term("basic", "CL"))
    assert held.flags & OutOfDatabase.ALPHA_HIGH and ext.flags & OutOfDatabase.ALPHA_HIGH


def test_hold_variant_holds_every_coefficient_beyond_the_envelope(model):
    """Thesis fig 3.4(c, d) 'hold last value': beyond alpha_wing 25 deg (body 23) and |beta| 15 deg
    the static coefficients stay at their edge values, whatever the flaps."""
    for flaps in (0.0, 20 * RAD_PER_DEG):
        st = replace(BASE, flaps=flaps, altitude=300.0)
        edge = model.coefficients(replace(st, alpha=23 * RAD_PER_DEG, beta=15 * RAD_PER_DEG)).total
        for a, b in ((40, 15), (23, 30), (85, 45)):
            at = replace(st, alpha=a * RAD_PER_DEG, beta=b * RAD_PER_DEG)
            np.testing.assert_allclose(model.coefficients(at).total,
                                       edge, atol=1e-14)
        low = model.coefficients(replace(st, alpha=-7 * RAD_PER_DEG)).total
        np.testing.assert_allclose(model.coefficients(replace(st, alpha=-10 * RAD_PER_DEG)).total, low,
                                   atol=1e-14)


def test_out_of_database_flags(model):
    assert model.coefficients(BASE).flags == 0
    assert model.coefficients(replace(BASE, alpha=-10 * RAD_PER_DEG)).flags & OutOfDatabase.ALPHA_LOW
    assert model.coefficients(replace(BASE, beta=20 * RAD_PER_DEG)).flags & OutOfDatabase.BETA
    assert model.coefficients(replace(BASE, mach=0.99)).flags & OutOfDatabase.MACH
    assert model.coefficients(replace(BASE, rudder=30 * RAD_PER_DEG)).flags & OutOfDatabase.CONTROL
    spoiler_beyond = replace(BASE, spoilers=(50 * RAD_PER_DEG,) + (0.0,) * 11)
    assert model.coefficients(spoiler_beyond).flags & OutOfDatabase.CONTROL


# --------------------------------------------------------------------------- bad input

SCALAR_FIELDS = [f for f in AeroState.__dataclass_fields__ if f != "spoilers"]


@pytest.mark.parametrize("field", SCALAR_FIELDS)
@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_input_names_the_field(model, field, bad):
    with pytest.raises(ValueError, match=field):
        model.coefficients(replace(BASE, **{field: bad}))


def test_bad_spoiler_and_airspeed_are_named(model):
    with pytest.raises(ValueError, match="spoiler_4"):
        model.coefficients(replace(BASE, spoilers=(0.0,) * 3 + (math.nan,) + (0.0,) * 8))
    with pytest.raises(ValueError, match="V_tas"):
        model.coefficients(replace(BASE, V_tas=0.0))
    with pytest.raises(ValueError, match="rho"):
        model.coefficients(replace(BASE, rho=-1.0))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(alpha=hs.floats(-10.0, 90.0), beta=hs.floats(-45.0, 45.0),
       rates=hs.tuples(*[hs.floats(-1.0, 1.0)] * 5), surfaces=hs.tuples(*[hs.floats(-1.0, 1.0)] * 7),
       flaps=hs.floats(0.0, 30.0), mach=hs.floats(0.05, 0.95), h=hs.floats(0.0, 13000.0),
       extrapolate=hs.booleans())
def test_no_nan_anywhere_in_the_envelope(model, model_extrapolate, alpha, beta, rates, surfaces, flaps,
                                         mach, h, extrapolate):
    rho, a = isa(h)
    p, q, r, ad, bd = rates
    e, s, al, ar, ol, orr, rud = surfaces
    st = AeroState(alpha=alpha * RAD_PER_DEG, beta=beta * RAD_PER_DEG, V_tas=mach * a, p=p, q=q, r=r,
                   alpha_dot=ad, beta_dot=bd,
                   rho=rho, mach=mach, altitude=h, elevator=e * 0.4, stabilizer=s * 0.2,
                   aileron_left_inboard=al * 0.35, aileron_right_inboard=ar * 0.35,
                   aileron_left_outboard=ol * 0.44, aileron_right_outboard=orr * 0.44,
                   spoilers=tuple(abs(x) * 0.5 for x in surfaces[:6] + surfaces[:6]), rudder=rud * 0.44,
                   flaps=flaps * RAD_PER_DEG, gear=abs(s))
    t = (model_extrapolate if extrapolate else model).coefficients(st)
    assert np.all(np.isfinite(t.total))
    assert all(np.all(np.isfinite(v)) for v in t.terms.values())


# --------------------------------------------------------------------------- table stacking


@pytest.mark.parametrize("policy", [OutOfRange.HOLD, OutOfRange.EXTRAPOLATE])
def test_stacked_tables_reproduce_every_source_table(db_path, policy):
    """The union-grid stacking of the model is exact: each table value equals a lookup in the
    table as digitised, inside and outside the data."""
    model = B747Original(db_path, policy)
    tables, _ = load_database(db_path)
    rng = np.random.default_rng(7)
    for _ in range(25):
        st = replace(BASE, alpha=rng.uniform(-15, 60) * RAD_PER_DEG, beta=rng.uniform(-30, 30) * RAD_PER_DEG,
                     mach=rng.uniform(0.05, 0.99), rho=rng.uniform(0.2, 1.3),
                     flaps=rng.uniform(0, 30) * RAD_PER_DEG,
                     altitude=rng.uniform(0, 40), V_tas=rng.uniform(60, 280),
                     spoilers=tuple(rng.uniform(0, 0.8, 12)), rudder=rng.uniform(-0.5, 0.5))
        model.coefficients(st)
        for key, value in model.values.items():
            t = tables[key]
            pol = [policy if v in ("alpha_wing_deg", "beta_deg") else OutOfRange.HOLD for v in t.variables]
            raw = Table(key, [Axis(v, bp) for v, bp in zip(t.variables, t.breakpoints)], t.data[..., None],
                        pol, (key,))
            x = [model.variables[model._variable_of(key, v)] for v in t.variables]
            assert value == pytest.approx(float(raw.lookup(*x)[0]), abs=1e-12), key


def test_slot_constants_name_their_table_key_and_variable():
    """Each S_<key> constant is the slot of its table key (TABLE_KEYS, then SIDE_KEYS), each
    V_<variable> that of its variable; the spoiler panel tables and variables are consecutive."""
    from upset_aero import b747_build_up as m

    def name(key: str) -> str:
        return "S_" + key.replace("#", "_").replace("[", "_").replace("]", "").replace(":", "_")

    for slot, key in enumerate(m.TABLE_KEYS + m.SIDE_KEYS):
        assert getattr(m, name(key)) == slot, key
    for slot, variable in enumerate(m.VARIABLES):
        assert getattr(m, f"V_{variable}") == slot, variable
    assert [m.TABLE_KEYS[m.S_dCLspoilers_0 + i] for i in range(12)] == [f"dCLspoilers#{i}" for i in range(12)]
    assert [m.TABLE_KEYS[m.S_dCnsp_0 + k] for k in range(10)] == [
        f"dCnsp[{i}]" for i in (0, 1, 2, 3, 4, 7, 8, 9, 10, 11)]
    assert [m.VARIABLES[m.V_spoiler_1_deg + i] for i in range(12)] == [f"spoiler_{i + 1}_deg"
                                                                       for i in range(12)]


def test_values_view_reads_the_value_buffer_by_table_key(db_path):
    model = B747Original(db_path, OutOfRange.HOLD)
    model.coefficients(BASE)
    from upset_aero import b747_build_up as m

    assert model.values["CLalpha#1"] == model.value_buffer[m.S_CLalpha_1]
    assert model.variables["alpha_wing_deg"] == BASE.alpha / RAD_PER_DEG + model.alpha_offset_deg
    assert set(model.values) >= set(m.TABLE_KEYS)


def test_breakdown_into_writes_the_breakdown_rows_and_total(db_path):
    """breakdown_into (the list-free form for the model's result arrays) equals breakdown_rows."""
    model = B747Original(db_path, OutOfRange.HOLD)
    rng = np.random.default_rng(12)
    breakdown, total = np.zeros((12, 6)), np.zeros(6)
    for _ in range(20):
        st = replace(BASE, alpha=rng.uniform(-10, 40) * RAD_PER_DEG, beta=rng.uniform(-20, 20) * RAD_PER_DEG,
                     spoilers=tuple(rng.uniform(0, 0.5, 12)), gear=float(rng.uniform(0, 1)))
        rows, want_total, want_flags = model.breakdown_rows(st)
        assert model.breakdown_into(st, breakdown, total) == want_flags
        assert breakdown.tolist() == rows and total.tolist() == want_total

"""Enhanced B-747 database validation (thesis 3.5.1) and the roll variant (thesis 3.5.3).

Reference data: the baseline B-747 model (variant ``original_hold``) and the NASA T2 model
(variant ``t2``), both validated on their own in test_aero_b747_model.py / test_aero_t2_model.py.
Angles are body (FRL) alpha: the default band is the thesis' 15-25 deg in the model's alpha.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from upset.build import default_data_dir
from upset_aero.database import ENHANCED_DATABASE, AeroDatabase, DatabaseError
from upset_aero.model import AeroModel
from upset_aero.pseudo_codes import ALPHA_GRID_DEG as ALPHA_DEG
from upset_aero.pseudo_codes import Bands
from upset_aero.pseudo_codes import blend_weight as weight
from upset_aero.state import COEFFICIENTS, AeroState
from upset_aero.variants import EnhancedOptions, make_variant
from upset_aero_build import roll_profile as roll
from upset_aero_build.enhanced_tables import fitted_curve, t2_basic_stability

DATA_DIR = default_data_dir()
have_data = ((DATA_DIR / "b747" / "raw").is_dir()
             and (DATA_DIR / "gtm" / "T2_polynomial_aerodatabase.mat").is_file())
pytestmark = pytest.mark.skipif(not have_data, reason=f"B-747 or T2 source data not found under {DATA_DIR}")
R = math.radians
C = {c: i for i, c in enumerate(COEFFICIENTS)}
CONTROLS = ("elevator", "stabilizer", "aileron", "spoiler", "rudder", "gear")


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    from upset_aero_build.bundle import prebuild

    return prebuild(DATA_DIR, tmp_path_factory.mktemp("enhanced"))[0]


@pytest.fixture(scope="module")
def control_fit(folder):
    share, rudder = AeroDatabase.load(folder, ENHANCED_DATABASE).constant("control_fit")
    return float(share), float(rudder)


@pytest.fixture(scope="module")
def models(folder, control_fit):
    from upset_aero.t2_build_up import T2SurfaceMap

    out = {v: AeroModel(v, folder) for v in ("enhanced", "roll", "original_hold", "t2")}
    share, _ = control_fit
    # T2 with the enhanced model's aileron split: the "fitted" T2 controls (rudder scaled apart)
    out["t2_fitted"] = AeroModel("t2", folder, t2_mapping=T2SurfaceMap(aileron_inboard_weight=share,
                                                                       aileron_outboard_weight=1.0 - share))
    return out


def fitted_t2_control(bd_t, group, control_fit):
    return term(bd_t, group) * (control_fit[1] if group == "rudder" else 1.0)


def state(alpha_deg: float, beta_deg: float = 0.0, **kw) -> AeroState:
    base = dict(V_tas=110.0, rho=1.0, mach=0.33, altitude=3000.0)
    base.update(kw)
    return AeroState(alpha=R(alpha_deg), beta=R(beta_deg), **base)


DEFLECTED = dict(elevator=R(-8.0), stabilizer=R(-2.0), aileron_left_inboard=R(10.0),
                 aileron_right_inboard=R(-10.0), rudder=R(6.0),
                 spoilers=(0.0,) * 8 + (R(10.0),) * 4)


def run(models, variant, st):
    res = models[variant].evaluate(st)
    return res.coefficients.copy(), res.breakdown.copy(), res.flags


def term(bd, group):
    from upset_aero.model import GROUPS

    return bd[GROUPS.index(group)]


# ----------------------------------------------------------------- stored database

def test_fitted_t2_controls_continue_the_b747_at_small_alpha(models, control_fit):
    """The T2 aileron split reproduces the B-747 rolling moment with the outboard ailerons moving
    (flaps 20) and locked (flaps up) within 35 %, the fitted rudder within 25 %, at alpha 5 deg."""
    share, rudder = control_fit
    assert 0.1 < share < 0.6 and 0.5 < rudder < 1.0
    d = R(15.0)
    for flaps, kw in ((20.0, dict(aileron_left_outboard=d, aileron_right_outboard=-d)), (0.0, {})):
        st = state(5.0, flaps=R(flaps), aileron_left_inboard=d, aileron_right_inboard=-d, **kw)
        b = term(run(models, "original_hold", st)[1], "aileron")[3]
        t = term(run(models, "t2_fitted", st)[1], "aileron")[3]
        assert t == pytest.approx(b, rel=0.35), flaps
    st = state(5.0, rudder=R(-20.0))
    b = term(run(models, "original_hold", st)[1], "rudder")[5]
    t = rudder * term(run(models, "t2", st)[1], "rudder")[5]
    assert t == pytest.approx(b, rel=0.25)


def test_prebuild_stores_the_enhanced_database_with_provenance(folder):
    db = AeroDatabase.load(folder, ENHANCED_DATABASE)
    for name in ("cl_fit_down", "cl_fit_up", "cm_fit", "clbeta_pre", "clbeta_post", "t2_beta_slope",
                 "shape_p", "shape_q", "shape_r", "roll_scale", "roll_asym"):
        assert np.all(np.isfinite(db.record(name).data)), name
    alphas = db.record("cl_fit_down").breakpoints[0]
    assert alphas[0] == -5 and alphas[-1] == 85
    assert db.sources and "b747_provenance" in db.info and "license_notice" in db.info["b747_provenance"]
    npz = folder / f"{ENHANCED_DATABASE}.npz"
    data = npz.read_bytes()
    npz.write_bytes(data[:-10] + b"0123456789")
    with pytest.raises(DatabaseError, match=ENHANCED_DATABASE):
        AeroDatabase.load(folder, ENHANCED_DATABASE)
    npz.write_bytes(data)


def test_weights_are_pseudo_code_1_and_2():
    assert [weight(a, (15, 25)) for a in (10, 15, 17.5, 25, 30)] == [1, 1, 0.75, 0, 0]
    assert [weight(b, (5, 15)) for b in (0, 5, 10, 15, 40)] == [1, 1, 0.5, 0, 0]


# ----------------------------------------------------------------- thesis 3.5.1: below / above / between

@pytest.mark.parametrize("flaps", [0.0, 20.0])
def test_below_15_deg_at_zero_sideslip_equals_the_original(models, flaps):
    """alpha < 15 deg, beta = 0, zero rates: every coefficient and term equals the baseline model."""
    for a in np.arange(-4.0, 15.0, 1.7):
        for kw in ({}, DEFLECTED):
            st = state(a, flaps=R(flaps), gear=1.0 if flaps else 0.0, alpha_dot=0.01, **kw)
            enh, bd_e, _ = run(models, "enhanced", st)
            org, bd_o, _ = run(models, "original_hold", st)
            np.testing.assert_allclose(enh, org, rtol=0, atol=1e-12)
            for g in ("basic",) + CONTROLS:
                np.testing.assert_allclose(term(bd_e, g), term(bd_o, g), rtol=0, atol=1e-12)


def test_below_15_deg_small_sideslip_and_rates_follow_the_original(models):
    """|beta| <= 4 deg and small rates: longitudinal static exactly the original; lateral basic (Pseudo
    Code #3: slope-matched T2 curve) and damping terms (T2 rate shapes) within 10 % + 2e-4."""
    for a in (0.0, 5.0, 10.0, 14.0):
        for b in (-4.0, -1.5, 2.0, 4.0):
            st = state(a, b, p=0.02, q=0.01, r=-0.015)
            _, bd_e, _ = run(models, "enhanced", st)
            _, bd_o, _ = run(models, "original_hold", st)
            e, o = term(bd_e, "basic"), term(bd_o, "basic")
            np.testing.assert_allclose(e[[0, 1, 4]], o[[0, 1, 4]], atol=1e-12)
            assert np.all(np.abs(e[[2, 3, 5]] - o[[2, 3, 5]]) <= 0.10 * np.abs(o[[2, 3, 5]]) + 2e-4), (a, b)
            de, do = term(bd_e, "dynamic"), term(bd_o, "dynamic")
            assert np.all(np.abs(de - do) <= 0.10 * np.abs(do) + 2e-4), (a, b, de, do)


def test_above_25_deg_equals_t2_or_its_fit(models, folder, control_fit):
    """alpha > 25 deg: controls (aileron split and rudder factor of the fitted T2 controls), CD and
    the lateral basic terms are the T2 data, CL and Cm the fitted T2 curves, the lateral damping
    the T2 Hybrid Kalviste term (pitch part scaled)."""
    db = AeroDatabase.load(folder, ENHANCED_DATABASE)
    fit = db.info["fits"]["cl_fit_up"]["mach=0.3"]
    cm_fit = db.info["fits"]["cm_fit"]["flaps_deg=0"]
    t2_grid = t2_basic_stability(AeroDatabase.load(folder, "t2"), ALPHA_DEG, np.array([0.0]))[:, 0]
    for a in (26.0, 33.0, 47.0, 62.0, 85.0):
        for kw in ({}, DEFLECTED, dict(p=0.05, r=0.03)):
            st = state(a, 0.0, mach=0.3, **kw)
            enh, bd_e, _ = run(models, "enhanced", st)
            _, bd_t, _ = run(models, "t2", st)
            _, bd_f, _ = run(models, "t2_fitted", st)
            for g in CONTROLS:
                np.testing.assert_allclose(term(bd_e, g), fitted_t2_control(bd_f, g, control_fit), atol=1e-12,
                                           err_msg=g)
            np.testing.assert_allclose(term(bd_e, "flaps"), 0.0)
            e, t = term(bd_e, "basic"), term(bd_t, "basic")
            np.testing.assert_allclose(e[[1, 2, 3, 5]], t[[1, 2, 3, 5]], atol=1e-12)
            cl_fit = fitted_curve(np.array([a]), t2_grid[:, 0], fit)[0]
            assert e[0] == pytest.approx(cl_fit, abs=1e-9)
            cm = cm_fit["scale"] * t[4] + cm_fit["d_cm"]
            assert e[4] == pytest.approx(cm, abs=1e-9)
            np.testing.assert_allclose(term(bd_e, "dynamic")[[2, 3, 5]], term(bd_t, "dynamic")[[2, 3, 5]],
                                       atol=1e-12)


def test_in_the_band_it_lies_between_original_and_t2(models, control_fit):
    for a in np.arange(15.0, 25.01, 1.25):
        for kw in ({}, DEFLECTED):
            st = state(a, **kw)
            _, bd_e, _ = run(models, "enhanced", st)
            _, bd_o, _ = run(models, "original_hold", st)
            _, bd_t, _ = run(models, "t2", st)
            _, bd_f, _ = run(models, "t2_fitted", st)
            pairs = [(term(bd_e, g), term(bd_o, g), fitted_t2_control(bd_f, g, control_fit))
                     for g in CONTROLS]
            pairs.append((term(bd_e, "basic")[[1]], term(bd_o, "basic")[[1]], term(bd_t, "basic")[[1]]))
            for e, o, t in pairs:
                assert np.all(e >= np.minimum(o, t) - 1e-12) and np.all(e <= np.maximum(o, t) + 1e-12), a


def test_no_jump_across_the_bands(models):
    """Sweeps in 0.05-deg steps through both alpha band edges and both sideslip band edges:
    no step larger than 0.006 (CL, CD, Cm) or 0.0015 (CY/Cl/Cn per 0.05 deg); the largest
    source-curve slopes there are ~0.03/deg (CD, Cm), i.e. 0.0015 per step."""
    limits = np.array([0.006, 0.006, 0.0015, 0.0015, 0.006, 0.0015])
    for variant in ("enhanced", "roll"):
        for b in (0.0, 8.0):
            prev = None
            for a in np.arange(13.0, 27.0, 0.05):
                c, _, _ = run(models, variant, state(a, b, **DEFLECTED))
                if prev is not None:
                    assert np.all(np.abs(c - prev) <= limits), (variant, a, b, c - prev)
                prev = c
        for a in (5.0, 20.0):
            prev = None
            for b in np.arange(2.0, 18.0, 0.05):
                c, _, _ = run(models, variant, state(a, b))
                if prev is not None:
                    assert np.all(np.abs(c - prev) <= limits), (variant, a, b, c - prev)
                prev = c


def test_wing_alpha_band_option_moves_the_band(folder):
    """band_on_wing_alpha: the band starts at body 13 deg (wing 15), so body 14 is blended."""
    enh = make_variant("enhanced", folder)
    wing = make_variant("enhanced", folder, options=EnhancedOptions(bands=Bands(on_wing_alpha=True)))
    org = AeroModel("original_hold", folder)
    st = state(14.0)
    assert enh.coefficients(st).total[0] == pytest.approx(org.evaluate(st).coefficients[0], abs=1e-12)
    assert abs(wing.coefficients(st).total[1] - org.evaluate(st).coefficients[1]) > 1e-3


# ----------------------------------------------------------------- physics of the extended data

def basic_curve(models, variant, alphas, flaps=0.0, beta=0.0, mach=0.25):
    return np.array([term(run(models, variant, state(a, beta, flaps=R(flaps), mach=mach))[1], "basic")
                     for a in alphas])


@pytest.mark.parametrize("flaps", [0.0, 5.0, 10.0, 20.0, 25.0, 30.0])
def test_lift_falls_after_stall_and_cm_keeps_static_stability(models, flaps):
    """Figs 3.4(a, b): CL peaks and falls well below its maximum; Cm keeps falling with alpha."""
    a = np.arange(-5.0, 86.0, 1.0)
    cb = basic_curve(models, "enhanced", a, flaps)
    k = int(np.argmax(cb[:, 0]))
    assert 15.0 <= a[k] <= 45.0
    assert cb[-1, 0] < 0.55 * cb[k, 0] and cb[a == 60, 0][0] < cb[k, 0] - 0.2
    cm = cb[:, 4]
    for lo in range(0, 75, 5):
        assert cm[a == lo + 10][0] < cm[a == lo][0], (flaps, lo)


def test_drag_keeps_rising_past_stall(models):
    """Fig 3.5: the extended drag rises to ~2 at 85 deg; the original (hold) stays at its edge value."""
    a = np.arange(20.0, 86.0, 5.0)
    cd_e = basic_curve(models, "enhanced", a)[:, 1]
    cd_o = basic_curve(models, "original_hold", a)[:, 1]
    assert np.all(np.diff(cd_e) > 0) and cd_e[-1] > 1.5
    assert np.all(cd_e[a >= 30] > 2.0 * cd_o[a >= 30])


def beta_derivatives(models, variant, alphas, db=2.0):
    plus = basic_curve(models, variant, alphas, beta=db)
    minus = basic_curve(models, variant, alphas, beta=-db)
    return (plus - minus) / (2 * db)


def test_lateral_static_stability_trends(models):
    """Fig 3.7(c, d): Cl_beta turns unstable (> 0) near stall and is stable again at higher alpha;
    Cn_beta loses its stability at high alpha."""
    a = np.arange(0.0, 66.0, 1.0)
    d = beta_derivatives(models, "enhanced", a)
    cl_b, cn_b = d[:, 3], d[:, 5]
    assert np.all(cl_b[a <= 15] < 0)
    assert np.any(cl_b[(a >= 20) & (a <= 32)] > 0)
    assert np.all(cl_b[(a >= 40) & (a <= 60)] < 0)
    assert cn_b[a == 5][0] > 0.002
    assert np.any(cn_b[(a >= 28) & (a <= 36)] < 0)


def test_control_effectiveness_falls_with_alpha(models):
    def effect(a, group, idx, **kw):
        return term(run(models, "enhanced", state(a, **kw))[1], group)[idx]

    for group, idx, kw in (("elevator", 4, dict(elevator=R(-15.0))),
                           ("stabilizer", 4, dict(stabilizer=R(-8.0))),
                           ("aileron", 3, dict(aileron_left_inboard=R(15.0), aileron_right_inboard=R(-15.0))),
                           ("rudder", 5, dict(rudder=R(20.0)))):
        low, high = effect(5.0, group, idx, **kw), effect(60.0, group, idx, **kw)
        assert abs(high) < 0.6 * abs(low), (group, low, high)


def test_t2_roll_damping_goes_unstable_post_stall(models):
    """Fig 3.14: the T2 Cl_p (dCl/dp^ of the dynamic term, stability axes) is stable at small alpha
    and positive (unstable) at some post-stall alpha; the enhanced model follows it above 25 deg."""
    def clp(variant, a):
        v = 110.0
        dp = 0.02 * 2 * v / 59.6
        hi = term(run(models, variant, state(a, p=dp, V_tas=v))[1], "dynamic")[3]
        lo = term(run(models, variant, state(a, p=-dp, V_tas=v))[1], "dynamic")[3]
        return (hi - lo) / 0.04

    assert clp("t2", 0.0) < -0.3
    post = [clp("t2", a) for a in (45.0, 50.0, 55.0, 80.0)]
    assert max(post) > 0.0
    assert clp("enhanced", 50.0) == pytest.approx(clp("t2", 50.0), abs=1e-9)


def test_b747_damping_extended_to_large_rates_with_t2_shapes(models):
    """Pseudo Code #3 with beta -> q: at alpha 5 deg the extended B-747 pitch damping equals
    CL_q q^ at small q^ and follows the T2 nonlinearity (normalised by its slope) at large q^."""
    v = 110.0
    small = 0.0005 * 2 * v / 8.32
    _, bd_e, _ = run(models, "enhanced", state(5.0, q=small, V_tas=v))
    _, bd_o, _ = run(models, "original_hold", state(5.0, q=small, V_tas=v))
    assert term(bd_e, "dynamic")[4] == pytest.approx(term(bd_o, "dynamic")[4], rel=0.05)
    big = 0.02 * 2 * v / 8.32      # q^ = 0.02, beyond the T2 data (0.0075): extrapolated shape
    de = term(run(models, "enhanced", state(5.0, q=big, V_tas=v))[1], "dynamic")[4]
    do = term(run(models, "original_hold", state(5.0, q=big, V_tas=v))[1], "dynamic")[4]
    assert np.sign(de) == np.sign(do) and 0.5 < de / do < 2.0


def test_pitch_forced_oscillation_hold_option(folder):
    """Footnote 12: beyond alpha 50 deg the pitch data extrapolate (default) or hold."""
    ext = make_variant("enhanced", folder)
    hold = make_variant("enhanced", folder, options=EnhancedOptions(pitch_fo_hold=True))
    at50 = hold.coefficients(state(50.0, q=0.1)).terms["dynamic"]
    for a in (60.0, 75.0):
        h = hold.coefficients(state(a, q=0.1)).terms["dynamic"]
        e = ext.coefficients(state(a, q=0.1)).terms["dynamic"]
        assert abs(h[4] - e[4]) > 1e-4
        assert np.isfinite(h).all() and np.isfinite(e).all()
    assert at50[4] == pytest.approx(ext.coefficients(state(50.0, q=0.1)).terms["dynamic"][4], abs=1e-12)


# ----------------------------------------------------------------- roll variant

def test_roll_variant_is_more_unstable_than_enhanced(models):
    a = np.arange(0.0, 86.0, 1.0)
    de, dr = beta_derivatives(models, "enhanced", a), beta_derivatives(models, "roll", a)
    tol = 1e-6   # the profile is set from the +-4 deg slopes, these are +-2 deg: equal where ~0
    assert np.all(dr[:, 3] >= de[:, 3] - tol) and np.all(dr[:, 5] <= de[:, 5] + tol)
    np.testing.assert_allclose(dr[a <= 12], de[a <= 12], atol=1e-12)
    post = a >= 25
    assert np.mean(dr[post, 3] - de[post, 3]) > 2e-4 and np.mean(de[post, 5] - dr[post, 5]) > 2e-4

    def clp(variant, alpha):
        v, dp = 110.0, 0.02 * 2 * 110.0 / 59.6
        hi = term(run(models, variant, state(alpha, p=dp, V_tas=v))[1], "dynamic")[3]
        lo = term(run(models, variant, state(alpha, p=-dp, V_tas=v))[1], "dynamic")[3]
        return (hi - lo) / 0.04

    diffs = [clp("roll", x) - clp("enhanced", x) for x in (10.0, 30.0, 40.0, 50.0, 70.0)]
    assert abs(diffs[0]) < 1e-9 and all(d >= -1e-9 for d in diffs) and max(diffs) > 0.02


def test_roll_asymmetry_follows_aero_asym(folder):
    enh = make_variant("roll", folder, aero_asym=0)
    for asym in (-1, 1):
        m = make_variant("roll", folder, aero_asym=asym)
        for a in (5.0, 20.0, 30.0, 60.0):
            d = m.coefficients(state(a)).total[3] - enh.coefficients(state(a)).total[3]
            assert d == pytest.approx(asym * float(roll.asymmetry(np.array([a]))[0]), abs=1e-12)
    assert roll.asymmetry(np.array([5.0]))[0] == 0 and roll.asymmetry(np.array([25.0]))[0] > 0
    with pytest.raises(ValueError, match="roll"):
        make_variant("enhanced", folder, aero_asym=1)
    with pytest.raises(ValueError, match="aero_asym"):
        make_variant("roll", folder, aero_asym=2)


# ----------------------------------------------------------------- envelope, symmetry, flags

def test_no_nan_over_the_whole_envelope(models):
    rng = np.random.default_rng(5)
    for variant in ("enhanced", "roll"):
        for _ in range(250):
            u = rng.uniform
            st = AeroState(alpha=R(u(-10, 90)), beta=R(u(-45, 45)), V_tas=u(30, 260), p=u(-1, 1),
                           q=u(-1, 1), r=u(-1, 1), alpha_dot=u(-0.5, 0.5), beta_dot=u(-0.5, 0.5),
                           rho=u(0.3, 1.3), mach=u(0.1, 0.9), altitude=u(0, 9000),
                           elevator=R(u(-23, 17)), stabilizer=R(u(-12, 3)),
                           aileron_left_inboard=R(u(-20, 20)), aileron_right_inboard=R(u(-20, 20)),
                           aileron_left_outboard=R(u(-25, 15)), aileron_right_outboard=R(u(-25, 15)),
                           spoilers=tuple(R(x) for x in u(0, 20, 12)), rudder=R(u(-25, 25)),
                           flaps=R(rng.choice([0, 1, 5, 10, 20, 25, 30])), gear=float(rng.integers(0, 2)))
            res = models[variant].evaluate(st)
            assert np.all(np.isfinite(res.coefficients)) and np.all(np.isfinite(res.forces))
            assert np.all(np.isfinite(res.moments))


def test_mirror_symmetry(models, folder):
    """beta -> -beta with mirrored surfaces: CY, Cl, Cn change sign exactly; CL, CD, Cm stay
    (to the published asymmetry of the T2 longitudinal data, < 0.02 below alpha 30 deg)."""
    rng = np.random.default_rng(9)
    for variant in ("enhanced", "roll"):
        for _ in range(60):
            a = rng.uniform(-5, 80)
            st = state(a, rng.uniform(-40, 40), aileron_left_inboard=R(rng.uniform(-20, 20)),
                       aileron_right_inboard=R(rng.uniform(-20, 20)), rudder=R(rng.uniform(-25, 25)),
                       spoilers=tuple(R(x) for x in rng.uniform(0, 20, 12)), flaps=R(rng.choice([0, 10, 30])))
            c, _, _ = run(models, variant, st)
            m, _, _ = run(models, variant, st.mirrored())
            np.testing.assert_allclose(m[[2, 3, 5]], -c[[2, 3, 5]], atol=1e-12)
            if a < 30:
                np.testing.assert_allclose(m[[0, 1, 4]], c[[0, 1, 4]], atol=0.02)
    plus, minus = make_variant("roll", folder, aero_asym=1), make_variant("roll", folder, aero_asym=-1)
    st = state(25.0, 7.0, rudder=R(5.0))
    np.testing.assert_allclose(minus.coefficients(st.mirrored()).total[[2, 3, 5]],
                               -plus.coefficients(st).total[[2, 3, 5]], atol=1e-12)


def test_flags_and_bad_input(models):
    _, _, flags = run(models, "enhanced", state(10.0))
    assert flags == 0
    _, _, flags = run(models, "enhanced", state(90.0))
    assert flags & 2
    _, _, flags = run(models, "enhanced", state(30.0, 50.0))
    assert flags & 4
    with pytest.raises(ValueError, match="beta"):
        models["enhanced"].evaluate(replace(state(10.0), beta=float("nan")))
    with pytest.raises(ValueError, match="V_tas"):
        models["roll"].evaluate(replace(state(10.0), V_tas=0.0))


def test_cg_term(models, folder):
    aft = AeroModel("enhanced", folder, cg_frac_mac=0.35)
    st = state(8.0, 3.0)
    c0 = models["enhanced"].evaluate(st).coefficients.copy()
    c1 = aft.evaluate(st).coefficients
    assert c1[4] - c0[4] == pytest.approx(0.10 * c0[0], rel=1e-9)
    assert c1[5] - c0[5] == pytest.approx(0.10 * c0[2] * 27.31 / 195.68, rel=1e-9)


def test_figure_functions_write_pngs(folder, tmp_path):
    """Two of the database figures (the full set: python -m upset_aero.figures) render from the models."""
    from upset_aero_build import figures

    m = figures.Models(folder)
    paths = [figures.fig_3_6(m, tmp_path), figures.fig_3_24(m, tmp_path)]
    for p in paths:
        assert p.is_file() and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    t, states = figures.stall_trajectory(41)
    alphas = [math.degrees(s.alpha) for s in states]
    assert alphas[0] < 5 and max(alphas) == pytest.approx(60.0, abs=0.5) and len(t) == 41

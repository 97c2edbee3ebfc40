"""Pseudo Codes #1-#3 (thesis 3.4.1): the blends of the B-747 and NASA T2 data, alone and on the grids
(upset_aero.pseudo_codes, upset_aero_build.extension_grids); bands on the body alpha."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from upset.build import default_data_dir
from upset_aero.b747_build_up import B747Original
from upset_aero.pseudo_codes import (
    ALPHA_BAND_DEG,
    ALPHA_GRID_DEG,
    BETA_GRID_DEG,
    blend_weight,
    pseudo_code_2,
    pseudo_code_3,
)
from upset_aero.state import AeroState
from upset_aero.tables import OutOfRange
from upset_aero_build.extension_grids import (
    ExtensionOptions,
    alpha_blend,
    b747_basic_curves,
    control_increment_grids,
    extended_basic,
    extended_control,
    extended_static,
    fit_t2_to_b747,
    lateral_blend,
    sideslip_blend,
    t2_basic_curves,
    t2_basic_grid,
)
from upset_common.physics import RAD_PER_DEG

DATA_DIR = default_data_dir()


def test_grid_is_minus5_to_85_by_1():
    assert ALPHA_GRID_DEG[0] == -5.0 and ALPHA_GRID_DEG[-1] == 85.0 and np.all(np.diff(ALPHA_GRID_DEG) == 1.0)


def test_blend_weight_is_pseudo_code_1_ff():
    a = np.array([-5.0, 14.9, 15.0, 17.5, 20.0, 25.0, 25.1, 85.0])
    np.testing.assert_allclose(blend_weight(a, ALPHA_BAND_DEG), [1, 1, 1, 0.75, 0.5, 0, 0, 0])
    assert [blend_weight(float(x), ALPHA_BAND_DEG) for x in a] == list(blend_weight(a, ALPHA_BAND_DEG))
    with pytest.raises(ValueError, match="band"):
        blend_weight(a, (25.0, 15.0))


def test_blend_uses_each_source_in_its_range_and_lies_between():
    a = ALPHA_GRID_DEG
    b747 = np.column_stack([0.1 * a, np.ones_like(a)])
    t2 = np.column_stack([2.0 - 0.01 * a, -np.ones_like(a)])
    c = alpha_blend(a, b747, t2)
    below, above, band = a < 15, a > 25, (a >= 15) & (a <= 25)
    np.testing.assert_array_equal(c[below], b747[below])
    np.testing.assert_array_equal(c[above], t2[above])
    lo, hi = np.minimum(b747, t2)[band], np.maximum(b747, t2)[band]
    assert np.all((c[band] >= lo - 1e-15) & (c[band] <= hi + 1e-15))
    with pytest.raises(ValueError, match="shapes"):
        alpha_blend(a, b747, t2[:-1])


def test_fit_recovers_an_affine_map():
    a = ALPHA_GRID_DEG
    t2 = np.sin(a * RAD_PER_DEG)
    s, o = fit_t2_to_b747(a, t2, 1.3 * t2 - 0.2, (-5.0, 10.0))
    assert (s, o) == (pytest.approx(1.3), pytest.approx(-0.2))


# --------------------------------------------------------------------------- on the real data

T2_MAT = DATA_DIR / "gtm" / "T2_polynomial_aerodatabase.mat"
have_data = (DATA_DIR / "b747" / "raw").is_dir() and T2_MAT.is_file()


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    if not have_data:
        pytest.skip(f"B-747 or T2 source data not found under {DATA_DIR}")
    from upset_aero.database import AeroDatabase
    from upset_aero.t2_build_up import T2Model, T2Options
    from upset_aero_build import import_t2
    from upset_aero_build.import_b747 import import_b747

    out = tmp_path_factory.mktemp("enh")
    b747 = B747Original(import_b747(DATA_DIR, out), OutOfRange.HOLD)
    import_t2.import_t2(DATA_DIR, out)
    return b747, T2Model(AeroDatabase.load(out, "t2"), T2Options())


TEMPLATE = AeroState(alpha=0.0, beta=0.0, V_tas=80.0, rho=1.225, mach=0.235, altitude=1000.0)


def test_extended_basic_equals_b747_below_and_t2_above_the_band(models):
    b747, t2 = models
    a = ALPHA_GRID_DEG
    ext = extended_basic(b747, t2, TEMPLATE)
    wing = a                       # the bands apply to the body alpha
    cb, ct = b747_basic_curves(b747, TEMPLATE, a), t2_basic_curves(t2, TEMPLATE, a)
    np.testing.assert_allclose(ext[wing < 15], cb[wing < 15])
    np.testing.assert_allclose(ext[wing > 25], ct[wing > 25])
    band = (wing >= 15) & (wing <= 25)
    lo, hi = np.minimum(cb, ct)[band], np.maximum(cb, ct)[band]
    assert np.all((ext[band] >= lo - 1e-12) & (ext[band] <= hi + 1e-12))
    assert np.all(np.isfinite(ext))


def test_no_jump_at_the_band_edges(models):
    """A 1-deg step across a band edge changes CL, CD, Cm by no more than the largest 1-deg step
    of either source curve in the band plus the source mismatch spread over the 10-deg band."""
    b747, t2 = models
    a = ALPHA_GRID_DEG
    ext = extended_basic(b747, t2, TEMPLATE)
    cb, ct = b747_basic_curves(b747, TEMPLATE, a), t2_basic_curves(t2, TEMPLATE, a)
    wing = a                       # the bands apply to the body alpha
    band = (wing >= 14) & (wing <= 26)
    for k in (0, 1, 4):   # CL CD Cm
        step = np.abs(np.diff(ext[band, k]))
        bound = max(np.abs(np.diff(cb[band, k])).max(), np.abs(np.diff(ct[band, k])).max()) \
            + np.abs(cb[band, k] - ct[band, k]).max() / 10.0
        assert step.max() <= bound + 1e-12


def test_extension_past_stall_behaves_as_thesis_figs_3_4_and_3_5(models):
    """Raw T2 beyond the band: lift falls after its maximum, drag keeps rising, Cm keeps falling
    (static pitch stability). (The sharper B-747 stall needs the Menzies fit, not done yet.)"""
    b747, t2 = models
    ext = extended_basic(b747, t2, TEMPLATE)
    a = ALPHA_GRID_DEG
    cl, cd, cm = ext[:, 0], ext[:, 1], ext[:, 4]
    assert cl[-1] < cl.max() - 0.5
    past = a >= 25
    assert np.all(np.diff(cd[past]) > 0.0)
    assert np.all(np.diff(cm[past]) < 0.0)


def test_fitted_t2_option_changes_only_the_fitted_coefficient(models):
    b747, t2 = models
    raw = extended_basic(b747, t2, TEMPLATE)
    fitted = extended_basic(b747, t2, TEMPLATE, ExtensionOptions(fit_ranges=((4, (-5.0, 12.0)),)))
    np.testing.assert_allclose(np.delete(fitted, 4, axis=1), np.delete(raw, 4, axis=1))
    assert not np.allclose(fitted[:, 4], raw[:, 4])


# --------------------------------------------------------------------------- Pseudo Codes #2 and #3


def test_pseudo_code_2_in_each_region():
    """B-747 value (its increment 7 on 1 at zero sideslip) below both bands, its increment replaced by
    the T2 one (100) as |beta| crosses 5..15 deg, the T2 value (3 + 100) above the alpha band."""
    def c(ff, fb):
        return pseudo_code_2(ff, fb, 1.0 + 7.0, 7.0, 3.0 + 100.0, 100.0)

    assert c(1.0, 1.0) == 8.0
    assert c(1.0, 0.5) == pytest.approx(1.0 + 3.5 + 50.0)
    assert c(1.0, 0.0) == pytest.approx(101.0)
    assert c(0.0, 0.3) == pytest.approx(103.0)
    assert c(0.5, 1.0) == pytest.approx(0.5 * 8.0 + 0.5 * 103.0)


def test_sideslip_blend_on_the_grid_is_pseudo_code_2_at_every_point():
    a = np.array([0.0, 20.0, 30.0])            # below, mid band, above (body alpha)
    b = np.array([-20.0, -10.0, 0.0, 3.0, 10.0])
    c1 = np.array([1.0, 2.0, 3.0])
    dc_b = np.array([9.0, 8.0, 0.0, 7.0, 6.0])
    dc_t = np.full((3, 5), 100.0)
    c = sideslip_blend(a, b, c1[:, None] + dc_b, dc_b, 50.0 + dc_t, dc_t)
    # alpha < 15: B-747 increment for |beta| < 5, half-half at |beta| = 10, T2 at 20
    np.testing.assert_allclose(c[0], [1 + 100, 1 + 54, 1 + 0, 1 + 7, 1 + 53])
    np.testing.assert_allclose(c[2], 50 + dc_t[2])                 # alpha > 25: T2
    np.testing.assert_allclose(c[1], 0.5 * (2 + c[0] - 1) + 0.5 * 150)
    for i, ff in enumerate((1.0, 0.5, 0.0)):
        for j, fb in enumerate((0.0, 0.5, 1.0, 1.0, 0.5)):
            assert c[i, j] == pseudo_code_2(ff, fb, c1[i] + dc_b[j], dc_b[j], 50.0 + dc_t[i, j], dc_t[i, j])


def test_pseudo_code_3_scales_t2_to_the_b747_slope_and_moves_to_the_b747_data():
    """Slope ratio 2 (the band's lower edge): T2 curve times the ratio; 3: halfway to the B-747
    data; 5 or a zero T2 slope: the B-747 data."""
    c_t2, c_b747 = 0.01, 0.05
    assert pseudo_code_3(-0.002, -0.001, c_t2, c_b747) == pytest.approx(0.02)
    assert pseudo_code_3(-0.003, -0.001, c_t2, c_b747) == pytest.approx(0.5 * 0.03 + 0.5 * 0.05)
    assert pseudo_code_3(-0.005, -0.001, c_t2, c_b747) == c_b747
    assert pseudo_code_3(-0.002, 0.0, c_t2, c_b747) == c_b747
    slopes_t2 = np.array([-0.001, -0.001, -0.001, 0.0])
    slopes_b = np.array([-0.002, -0.003, -0.005, -0.002])
    got = pseudo_code_3(slopes_b, slopes_t2, c_t2, c_b747)
    one_by_one = [pseudo_code_3(float(b), float(s), c_t2, c_b747) for b, s in zip(slopes_b, slopes_t2)]
    assert got.tolist() == one_by_one


def test_lateral_blend_takes_the_b747_slope_below_the_band_and_raw_t2_above():
    a = np.array([0.0, 20.0, 30.0])
    b = BETA_GRID_DEG
    c_t2 = np.outer([0.01, 0.02, 0.03], np.sin(b * RAD_PER_DEG))
    slope_t2 = (c_t2[:, list(b).index(4.0)] - c_t2[:, list(b).index(-4.0)]) / 8.0
    slope_b747 = 1.5 * slope_t2
    c = lateral_blend(a, slope_b747, slope_t2, c_t2, np.zeros_like(c_t2))
    j4, jm4 = list(b).index(4.0), list(b).index(-4.0)
    assert (c[0, j4] - c[0, jm4]) / 8.0 == pytest.approx(slope_b747[0])   # B-747 slope below the band
    np.testing.assert_allclose(c[2], c_t2[2])                             # raw T2 above


@pytest.fixture(scope="module")
def static(models):
    b747, t2 = models
    return extended_static(b747, t2, TEMPLATE)


def test_static_extension_equals_the_original_at_small_alpha_and_beta(models, static):
    b747, _ = models
    a, b = static.alpha_deg, static.beta_deg
    for i in np.flatnonzero(a < 15.0)[::4]:
        for j in np.flatnonzero(np.abs(b) < 5.0):
            st = replace(TEMPLATE, alpha=a[i] * RAD_PER_DEG, beta=b[j] * RAD_PER_DEG)
            orig = b747.coefficients(st).terms["basic"]
            got = static.coefficients[i, j]
            np.testing.assert_allclose(got[[0, 1, 4]], orig[[0, 1, 4]], atol=1e-12)   # CL CD Cm
    # lateral (Pseudo Code #3): the secant over the T2 linear section equals the B-747 slope
    i = int(np.flatnonzero(a == 5.0)[0])
    o1 = b747.coefficients(replace(TEMPLATE, alpha=5 * RAD_PER_DEG, beta=1 * RAD_PER_DEG)).terms["basic"]
    om1 = b747.coefficients(replace(TEMPLATE, alpha=5 * RAD_PER_DEG, beta=-1 * RAD_PER_DEG)).terms["basic"]
    j4, jm4 = list(b).index(4.0), list(b).index(-4.0)
    for k in (2, 3, 5):   # CY Cl Cn
        ext_slope = (static.coefficients[i, j4, k] - static.coefficients[i, jm4, k]) / 8.0
        assert ext_slope == pytest.approx((o1[k] - om1[k]) / 2.0, rel=1e-9)


def test_static_extension_equals_t2_above_the_band(models, static):
    _, t2 = models
    a = static.alpha_deg
    raw = t2_basic_grid(t2, TEMPLATE, a, static.beta_deg)
    above = a > 25.0
    np.testing.assert_allclose(static.coefficients[above][..., 1:], raw[above][..., 1:], atol=1e-12)


def test_lateral_stability_changes_with_alpha_as_thesis_fig_3_7(static):
    """Cl_beta (stability axes) turns unstable near stall and recovers at higher alpha; Cn_beta
    loses stability at high alpha (thesis 3.4.1, figs 3.7 c, d)."""
    a, b, c = static.alpha_deg, static.beta_deg, static.coefficients
    j1, jm1 = list(b).index(1.0), list(b).index(-1.0)
    clb = (c[:, j1, 3] - c[:, jm1, 3]) / 2.0
    cnb = (c[:, j1, 5] - c[:, jm1, 5]) / 2.0
    low = a <= 10
    assert np.all(clb[low] < 0.0) and np.all(cnb[low] > 0.0)
    near_stall = (a >= 20) & (a <= 30)
    assert clb[near_stall].max() > 0.0 and cnb[near_stall].min() < 0.0
    assert np.all(clb[(a >= 35) & (a <= 60)] < 0.0)
    assert np.all(np.isfinite(c))


# --------------------------------------------------------------------------- control effects (3.4.2)

ALPHA_COARSE = np.arange(-5.0, 86.0, 2.0)
BETA_COARSE = np.array([-20.0, -10.0, -4.0, 0.0, 4.0, 10.0, 20.0])
CONTROL_CASES = {
    "elevator": (dict(elevator=-10 * RAD_PER_DEG), 4),                                    # Cm
    "rudder": (dict(rudder=10 * RAD_PER_DEG), 5),                                         # Cn
    "aileron": (dict(aileron_left_inboard=10 * RAD_PER_DEG, aileron_right_inboard=-10 * RAD_PER_DEG), 3),
}


@pytest.mark.parametrize("group", list(CONTROL_CASES))
def test_control_extension_b747_below_t2_above_effectiveness_falls(models, group):
    b747, t2 = models
    deflection, k = CONTROL_CASES[group]
    st = replace(TEMPLATE, **deflection)
    ext = extended_control(b747, t2, st, group, alpha_deg=ALPHA_COARSE, beta_deg=BETA_COARSE)
    cb, ct = control_increment_grids(b747, t2, st, group, ALPHA_COARSE, BETA_COARSE)
    wing = ALPHA_COARSE            # the bands apply to the body alpha
    small_beta = np.abs(BETA_COARSE) < 5.0
    np.testing.assert_allclose(ext[wing < 15][:, small_beta], cb[wing < 15][:, small_beta], atol=1e-12)
    np.testing.assert_allclose(ext[wing > 25], ct[wing > 25], atol=1e-12)
    assert np.all(np.isfinite(ext))
    j0 = list(BETA_COARSE).index(0.0)
    low = abs(ext[list(ALPHA_COARSE).index(5.0), j0, k])
    high = abs(ext[list(ALPHA_COARSE).index(61.0), j0, k])
    assert high < 0.6 * low                  # control effectiveness falls with alpha (thesis 3.4.2)


def test_unknown_control_group_is_named(models):
    b747, t2 = models
    with pytest.raises(ValueError, match="flaps"):
        extended_control(b747, t2, TEMPLATE, "flaps", alpha_deg=ALPHA_COARSE, beta_deg=BETA_COARSE)

"""Pseudo Code #1 (thesis 3.4.1): alpha blend of the B-747 and NASA T2 data."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from upset.build import default_data_dir
from upset_aero.b747 import DEG, B747Original
from upset_aero.enhanced import (
    ALPHA_GRID_DEG,
    BETA_GRID_DEG,
    ExtensionOptions,
    alpha_blend,
    b747_basic_curves,
    blend_weight,
    control_increment_grids,
    extended_basic,
    extended_control,
    extended_static,
    fit_t2_to_b747,
    pseudo_code_2,
    pseudo_code_3,
    t2_basic_curves,
    t2_basic_grid,
)
from upset_aero.state import AeroState
from upset_aero.tables import OutOfRange

DATA_DIR = default_data_dir()


def test_grid_is_minus5_to_85_by_1():
    assert ALPHA_GRID_DEG[0] == -5.0 and ALPHA_GRID_DEG[-1] == 85.0 and np.all(np.diff(ALPHA_GRID_DEG) == 1.0)


def test_blend_weight_is_pseudo_code_1_ff():
    a = np.array([-5.0, 14.9, 15.0, 17.5, 20.0, 25.0, 25.1, 85.0])
    np.testing.assert_allclose(blend_weight(a), [1, 1, 1, 0.75, 0.5, 0, 0, 0])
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
    t2 = np.sin(a * DEG)
    s, o = fit_t2_to_b747(a, t2, 1.3 * t2 - 0.2, (-5.0, 10.0))
    assert (s, o) == (pytest.approx(1.3), pytest.approx(-0.2))


# --------------------------------------------------------------------------- on the real data

T2_MAT = DATA_DIR / "gtm" / "T2_polynomial_aerodatabase.mat"
have_data = (DATA_DIR / "b747" / "raw").is_dir() and T2_MAT.is_file()


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    if not have_data:
        pytest.skip(f"B-747 or T2 source data not found under {DATA_DIR}")
    from upset_aero import import_t2
    from upset_aero.database import AeroDatabase
    from upset_aero.import_b747 import import_b747
    from upset_aero.t2 import T2Model, T2Options

    out = tmp_path_factory.mktemp("enh")
    b747 = B747Original(import_b747(DATA_DIR, out), OutOfRange.HOLD)
    import_t2.import_t2(DATA_DIR, out)
    return b747, T2Model(AeroDatabase.load(out, "t2"), T2Options())


TEMPLATE = AeroState(alpha=0.0, beta=0.0, V_tas=80.0, rho=1.225, mach=0.235, altitude=1000.0)


def test_extended_basic_equals_b747_below_and_t2_above_the_band(models):
    b747, t2 = models
    a = ALPHA_GRID_DEG
    ext = extended_basic(b747, t2, TEMPLATE)
    wing = a + 2.0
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
    wing = a + 2.0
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


def test_pseudo_code_2_regions():
    a = np.array([0.0, 20.0, 30.0])            # below, mid band, above
    b = np.array([-20.0, -10.0, 0.0, 3.0, 10.0])
    c1 = np.array([1.0, 2.0, 3.0])
    dc_b = np.array([9.0, 8.0, 0.0, 7.0, 6.0])  # only |beta| < 15 is B-747 data
    dc_t = np.full((3, 5), 100.0)
    c = pseudo_code_2(a, b, c1, dc_b, dc_t)
    # alpha < 15: B-747 increment for |beta| < 5, half-half at |beta| = 10, T2 at 20
    np.testing.assert_allclose(c[0], [1 + 100, 1 + 54, 1 + 0, 1 + 7, 1 + 53])
    np.testing.assert_allclose(c[2], 3 + dc_t[2])                 # alpha > 25: raw T2 increment
    np.testing.assert_allclose(c[1], 2 + 0.5 * (c[0] - 1) + 0.5 * 100)


def test_pseudo_code_3_scales_t2_to_the_b747_slope():
    a = np.array([0.0, 20.0, 30.0])
    b = BETA_GRID_DEG
    c_t2 = np.outer([0.01, 0.02, 0.03], np.sin(b * DEG))
    slope_b747 = np.array([-0.002, -0.002, -0.002])
    c, unscaled = pseudo_code_3(a, b, slope_b747, c_t2)
    j4, jm4 = list(b).index(4.0), list(b).index(-4.0)
    assert (c[0, j4] - c[0, jm4]) / 8.0 == pytest.approx(-0.002)        # B-747 slope below the band
    np.testing.assert_allclose(c[2], c_t2[2])                          # raw T2 above
    assert not unscaled.any()
    flat = c_t2.copy()
    flat[1] = 0.0
    _, unscaled = pseudo_code_3(a, b, slope_b747, flat)
    assert list(unscaled) == [False, True, False]


@pytest.fixture(scope="module")
def static(models):
    b747, t2 = models
    return extended_static(b747, t2, TEMPLATE)


def test_static_extension_equals_the_original_at_small_alpha_and_beta(models, static):
    b747, _ = models
    a, b = static.alpha_deg, static.beta_deg
    for i in np.flatnonzero(a + 2.0 < 15.0)[::4]:
        for j in np.flatnonzero(np.abs(b) < 5.0):
            orig = b747.coefficients(replace(TEMPLATE, alpha=a[i] * DEG, beta=b[j] * DEG)).terms["basic"]
            got = static.coefficients[i, j]
            np.testing.assert_allclose(got[[0, 1, 4]], orig[[0, 1, 4]], atol=1e-12)   # CL CD Cm
    # lateral (Pseudo Code #3): the secant over the T2 linear section equals the B-747 slope
    i = int(np.flatnonzero(a == 5.0)[0])
    o1 = b747.coefficients(replace(TEMPLATE, alpha=5 * DEG, beta=1 * DEG)).terms["basic"]
    om1 = b747.coefficients(replace(TEMPLATE, alpha=5 * DEG, beta=-1 * DEG)).terms["basic"]
    j4, jm4 = list(b).index(4.0), list(b).index(-4.0)
    for k in (2, 3, 5):   # CY Cl Cn
        ext_slope = (static.coefficients[i, j4, k] - static.coefficients[i, jm4, k]) / 8.0
        assert ext_slope == pytest.approx((o1[k] - om1[k]) / 2.0, rel=1e-9)


def test_static_extension_equals_t2_above_the_band(models, static):
    _, t2 = models
    a = static.alpha_deg
    raw = t2_basic_grid(t2, TEMPLATE, a, static.beta_deg)
    above = a + 2.0 > 25.0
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
    "elevator": (dict(elevator=-10 * DEG), 4),                                    # Cm
    "rudder": (dict(rudder=10 * DEG), 5),                                         # Cn
    "aileron": (dict(aileron_left_inboard=10 * DEG, aileron_right_inboard=-10 * DEG), 3),  # Cl
}


@pytest.mark.parametrize("group", list(CONTROL_CASES))
def test_control_extension_b747_below_t2_above_effectiveness_falls(models, group):
    b747, t2 = models
    deflection, k = CONTROL_CASES[group]
    st = replace(TEMPLATE, **deflection)
    ext = extended_control(b747, t2, st, group, alpha_deg=ALPHA_COARSE, beta_deg=BETA_COARSE)
    cb, ct = control_increment_grids(b747, t2, st, group, ALPHA_COARSE, BETA_COARSE)
    wing = ALPHA_COARSE + 2.0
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

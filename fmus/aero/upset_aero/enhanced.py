"""Enhanced B-747 database, part 1: the alpha extension of thesis Pseudo Code #1 (section 3.4.1).

Pseudo Code #1 extends a B-747 coefficient curve C_B747(alpha) to alpha = 85 deg on a 1-deg
grid with the NASA T2 curve at zero sideslip:

    alpha < 15:        C = C_B747(alpha)
    15 <= alpha <= 25: C = FF C_B747(alpha) + (1 - FF) C_T2(alpha, beta = 0),  FF = (25 - alpha)/10
    alpha > 25:        C = C_T2(alpha, beta = 0)

optionally with the T2 curve first "fitted" to the B-747 at small alpha (thesis: "When NASA T2
data and B-747 data showed very similar trends at small alpha, NASA T2 data was scaled to fit
the B-747 data"): C_T2 -> s C_T2 + o, least squares over a fit range.

Which alpha: the band edges 15 and 25 deg are where the B-747 data end (its envelope is
alpha -5..25 deg in the tables' own angle of attack). The D6-30643 tables are indexed by wing
angle alpha_wing = alpha_FRL + 2 deg (docs/aero_b747.md), so the band is applied to
alpha_wing by default (``band_on_wing_alpha``): B-747 data are then used only inside their
range. The T2 curve is always taken at the body (FRL) alpha, its own axis.

Sideslip (Pseudo Codes #2, #3, below): CD and Cm get the B-747 sideslip increment for
|beta| < 5 deg, blended to the T2 increment over 5..15 deg, then blended in alpha; CY, Cl, Cn
are the T2 curves scaled to the B-747 beta slope (secant of the T2 linear section, beta +-4
deg) and blended in alpha. :func:`extended_static` builds the basic static table on the
alpha -5:1:85 x beta -45:1:45 grid.

Controls (thesis 3.4.2, below): :func:`extended_control` extends one control group's
increment (elevator, stabilizer, aileron, spoiler, rudder) for given deflections with Pseudo
Code #1 in alpha and #2 in sideslip, deflections matched at equal angle.

This module holds the offline Pseudo Code #1-#3 functions on grids (used by its tests and
for analysis). The variants themselves - Menzies fits, CL sideslip lookup, real-time CD,
control, spoiler and dynamic blends, roll variant - are in :mod:`.enhanced_model` (run time,
``make_variant``) and :mod:`.enhanced_db` (the stored tables); see docs/aero_enhanced.md.
Note: the run-time model applies the bands to the body alpha by default (thesis reading),
these grid functions to the wing alpha (``ExtensionOptions.band_on_wing_alpha``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .b747 import ALPHA_OFFSET_DEG, DEG, B747Original
from .state import AeroState

#: Pseudo Code #1 grid: alpha = -5:1:85 [deg].
ALPHA_GRID_DEG = np.arange(-5.0, 86.0, 1.0)
#: Transition band [deg]: B-747 below, T2 above (thesis 3.4.1).
BLEND_BAND_DEG = (15.0, 25.0)


def blend_weight(alpha_deg: np.ndarray | float, band: tuple[float, float] = BLEND_BAND_DEG) -> np.ndarray:
    """FF of Pseudo Code #1: weight of the B-747 data, 1 below the band, 0 above, linear inside."""
    lo, hi = band
    if not hi > lo:
        raise ValueError(f"blend band {band}: upper edge must exceed the lower")
    return np.clip((hi - np.asarray(alpha_deg, dtype=float)) / (hi - lo), 0.0, 1.0)


def alpha_blend(alpha_deg: np.ndarray, c_b747: np.ndarray, c_t2: np.ndarray,
                band: tuple[float, float] = BLEND_BAND_DEG) -> np.ndarray:
    """Pseudo Code #1 on sampled curves: rows follow ``alpha_deg``, any trailing shape (6 coefficients)."""
    c_b747, c_t2 = np.asarray(c_b747, dtype=float), np.asarray(c_t2, dtype=float)
    if c_b747.shape != c_t2.shape or c_b747.shape[0] != np.size(alpha_deg):
        raise ValueError(f"curve shapes {c_b747.shape}, {c_t2.shape} do not match "
                         f"{np.size(alpha_deg)} alphas")
    ff = blend_weight(alpha_deg, band).reshape((-1,) + (1,) * (c_b747.ndim - 1))
    return ff * c_b747 + (1.0 - ff) * c_t2


def fit_t2_to_b747(alpha_deg: np.ndarray, c_t2: np.ndarray, c_b747: np.ndarray,
                   fit_range: tuple[float, float]) -> tuple[float, float]:
    """Scale s, offset o minimising sum (s C_T2 + o - C_B747)^2 over alpha in fit_range (one coefficient)."""
    alpha_deg = np.asarray(alpha_deg, dtype=float)
    sel = (alpha_deg >= fit_range[0]) & (alpha_deg <= fit_range[1])
    if sel.sum() < 2:
        raise ValueError(f"fit range {fit_range} holds fewer than 2 grid points")
    x, y = np.asarray(c_t2, dtype=float)[sel], np.asarray(c_b747, dtype=float)[sel]
    design = np.column_stack([x, np.ones_like(x)])
    (s, o), *_ = np.linalg.lstsq(design, y, rcond=None)
    return float(s), float(o)


@dataclass(frozen=True)
class ExtensionOptions:
    """How a curve is extended (thesis 3.4.1; defaults: raw T2, band 15-25 deg on the wing alpha)."""

    band: tuple[float, float] = BLEND_BAND_DEG
    band_on_wing_alpha: bool = True
    alpha_offset_deg: float = ALPHA_OFFSET_DEG
    #: Per coefficient index: fit range [deg of band alpha] for the "fitted NASA T2 data"; absent = raw T2.
    fit_ranges: tuple[tuple[int, tuple[float, float]], ...] = ()

    def band_alpha(self, alpha_body_deg: np.ndarray) -> np.ndarray:
        return alpha_body_deg + (self.alpha_offset_deg if self.band_on_wing_alpha else 0.0)


def extend_alpha(alpha_body_deg: np.ndarray, c_b747: np.ndarray, c_t2: np.ndarray,
                 options: ExtensionOptions = ExtensionOptions()) -> np.ndarray:
    """Pseudo Code #1 with the options' band and optional per-coefficient T2 fit.

    ``c_b747`` and ``c_t2`` are (n_alpha, n_coefficients) samples at the body alphas given.
    """
    alpha_band = options.band_alpha(np.asarray(alpha_body_deg, dtype=float))
    t2 = np.array(c_t2, dtype=float, copy=True)
    for k, fit_range in options.fit_ranges:
        s, o = fit_t2_to_b747(alpha_band, t2[:, k], np.asarray(c_b747)[:, k], fit_range)
        t2[:, k] = s * t2[:, k] + o
    return alpha_blend(alpha_band, c_b747, t2, options.band)


def b747_basic_curves(model: B747Original, template: AeroState, alpha_body_deg: np.ndarray) -> np.ndarray:
    """B-747 basic static group (stability axes, CL CD CY Cl Cm Cn) along alpha at the template's
    other inputs (sideslip, flaps, Mach ...). Beyond the data the model's policy applies."""
    out = np.empty((len(alpha_body_deg), 6))
    for i, a in enumerate(alpha_body_deg):
        out[i] = model.coefficients(replace(template, alpha=float(a) * DEG)).terms["basic"]
    return out


def t2_basic_curves(t2_model, template: AeroState, alpha_body_deg: np.ndarray) -> np.ndarray:
    """T2 basic static term (``T2Model.evaluate`` row 0, body axes) in stability axes (eqs 3.15-3.20)."""
    out = np.empty((len(alpha_body_deg), 6))
    for i, a in enumerate(alpha_body_deg):
        alpha = float(a) * DEG
        rows, _ = t2_model.evaluate(replace(template, alpha=alpha))
        out[i] = body_to_stability(rows[0], alpha)
    return out


def body_to_stability(c_body: np.ndarray, alpha: float) -> np.ndarray:
    """(CX CY CZ Cl Cm Cn) body -> (CL CD CY Cl Cm Cn) stability axes, thesis eqs 3.15-3.20."""
    cx, cy, cz, cl, cm, cn = (float(v) for v in c_body)
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array([cx * sa - cz * ca, -cx * ca - cz * sa, cy, cl * ca + cn * sa, cm, -cl * sa + cn * ca])


def extended_basic(model: B747Original, t2_model, template: AeroState,
                   options: ExtensionOptions = ExtensionOptions(),
                   alpha_body_deg: np.ndarray = ALPHA_GRID_DEG) -> np.ndarray:
    """Basic static group extended to alpha 85 deg by Pseudo Code #1, (n_alpha, 6) stability axes."""
    return extend_alpha(alpha_body_deg, b747_basic_curves(model, template, alpha_body_deg),
                        t2_basic_curves(t2_model, template, alpha_body_deg), options)


# ============================================================================ sideslip: Pseudo Codes #2, #3

#: Pseudo Codes #2, #3 sideslip grid: beta = -45:1:45 [deg].
BETA_GRID_DEG = np.arange(-45.0, 46.0, 1.0)
#: Sideslip transition band of Pseudo Code #2 [deg of |beta|]: B-747 below, T2 above.
BETA_BAND_DEG = (5.0, 15.0)
#: Sideslip pair of the "linear section" of the T2 Cl/Cn/CY curves in Pseudo Code #3 [deg].
T2_LINEAR_BETA_DEG = (-4.0, 4.0)


def pseudo_code_2(alpha_band_deg: np.ndarray, beta_deg: np.ndarray, c_ext1: np.ndarray,
                  dc_b747: np.ndarray, dc_t2: np.ndarray, alpha_band: tuple[float, float] = BLEND_BAND_DEG,
                  beta_band: tuple[float, float] = BETA_BAND_DEG) -> np.ndarray:
    """Thesis Pseudo Code #2: C(alpha, beta) = C_ext1(alpha) + sideslip effect, (n_alpha, n_beta).

    ``c_ext1`` (n_alpha): the zero-sideslip curve extended by Pseudo Code #1; ``dc_b747``
    (n_beta, or n_alpha x n_beta): the B-747 sideslip increment (data to |beta| = 15);
    ``dc_t2`` (n_alpha, n_beta): the T2 increment C_T2(alpha, beta) - C_T2(alpha, 0).
    The B-747 increment is used for |beta| < 5, blended to T2 over |beta| 5..15, T2 beyond;
    that beta effect is then blended in alpha with the raw T2 increment over the alpha band.
    """
    fb = blend_weight(np.abs(np.asarray(beta_deg, dtype=float)), beta_band)[None, :]
    fa = blend_weight(alpha_band_deg, alpha_band)[:, None]
    dc_t2 = np.asarray(dc_t2, dtype=float)
    dc_b747 = np.asarray(dc_b747, dtype=float)
    if dc_b747.ndim == 1:
        dc_b747 = dc_b747[None, :]
    beta_effect = fb * dc_b747 + (1.0 - fb) * dc_t2
    return np.asarray(c_ext1, dtype=float)[:, None] + fa * beta_effect + (1.0 - fa) * dc_t2


def pseudo_code_3(alpha_band_deg: np.ndarray, beta_deg: np.ndarray, slope_b747: np.ndarray,
                  c_t2: np.ndarray, alpha_band: tuple[float, float] = BLEND_BAND_DEG,
                  linear_beta: tuple[float, float] = T2_LINEAR_BETA_DEG,
                  min_slope: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Thesis Pseudo Code #3 for Cl, Cn, CY: T2 curves scaled to the B-747 beta slope, blended in alpha.

    ``slope_b747`` (n_alpha): the B-747 derivative per deg of beta; ``c_t2`` (n_alpha, n_beta):
    the T2 coefficient. The T2 slope is the secant between the ``linear_beta`` pair. Where the
    T2 slope is smaller than ``min_slope`` in magnitude the ratio is undefined; the raw T2 curve
    is used there (ratio 1) and the returned mask (n_alpha) marks those alphas.
    Returns (C(alpha, beta), unscaled mask).
    """
    beta_deg = np.asarray(beta_deg, dtype=float)
    c_t2 = np.asarray(c_t2, dtype=float)
    b1, b2 = linear_beta
    col = [int(np.argmin(np.abs(beta_deg - b))) for b in (b1, b2)]
    if not np.allclose(beta_deg[col], (b1, b2)):
        raise ValueError(f"linear-section sideslips {linear_beta} are not on the beta grid")
    slope_t2 = (c_t2[:, col[1]] - c_t2[:, col[0]]) / (b2 - b1)
    unscaled = np.abs(slope_t2) < min_slope
    ratio = np.where(unscaled, 1.0, np.asarray(slope_b747, dtype=float) / np.where(unscaled, 1.0, slope_t2))
    c_ext1 = c_t2 * ratio[:, None]
    fa = blend_weight(alpha_band_deg, alpha_band)[:, None]
    return fa * c_ext1 + (1.0 - fa) * c_t2, unscaled


@dataclass
class StaticExtension:
    """Extended basic static coefficients on the (alpha, beta) grid, stability axes.

    ``coefficients`` has shape (n_alpha, n_beta, 6), order CL CD CY Cl Cm Cn; ``alpha_deg`` is
    the body (FRL) alpha. CL carries no sideslip effect yet (the thesis adds it through a
    second CL_max-scaled lookup, fig 3.6b: not done). ``unscaled`` marks, per lateral
    coefficient, the alphas where Pseudo Code #3 fell back to raw T2 (T2 slope ~ 0).
    """

    alpha_deg: np.ndarray
    beta_deg: np.ndarray
    coefficients: np.ndarray
    unscaled: dict[str, np.ndarray]


def _b747_beta_increment(model: B747Original, template: AeroState, beta_deg: np.ndarray) -> np.ndarray:
    """B-747 basic-group increment for sideslip, (n_beta, 6) (CD and Cm: graphs 3.0-19, 4.0-36)."""
    zero = model.coefficients(replace(template, beta=0.0)).terms["basic"]
    return np.array([model.coefficients(replace(template, beta=float(b) * DEG)).terms["basic"] - zero
                     for b in beta_deg])


def _b747_beta_slopes(model: B747Original, template: AeroState, alpha_deg: np.ndarray) -> np.ndarray:
    """B-747 d(basic)/d(beta) per deg at zero sideslip, central difference +-1 deg, (n_alpha, 6)."""
    out = np.empty((len(alpha_deg), 6))
    for i, a in enumerate(alpha_deg):
        st = replace(template, alpha=float(a) * DEG)
        hi = model.coefficients(replace(st, beta=1.0 * DEG)).terms["basic"]
        lo = model.coefficients(replace(st, beta=-1.0 * DEG)).terms["basic"]
        out[i] = (hi - lo) / 2.0
    return out


def t2_basic_grid(t2_model, template: AeroState, alpha_deg: np.ndarray, beta_deg: np.ndarray) -> np.ndarray:
    """T2 basic term in stability axes on the (alpha, beta) grid, (n_alpha, n_beta, 6)."""
    out = np.empty((len(alpha_deg), len(beta_deg), 6))
    for j, b in enumerate(beta_deg):
        out[:, j] = t2_basic_curves(t2_model, replace(template, beta=float(b) * DEG), alpha_deg)
    return out


def extended_static(model: B747Original, t2_model, template: AeroState,
                    options: ExtensionOptions = ExtensionOptions(),
                    alpha_deg: np.ndarray = ALPHA_GRID_DEG, beta_deg: np.ndarray = BETA_GRID_DEG,
                    linear_beta: tuple[float, float] = T2_LINEAR_BETA_DEG) -> StaticExtension:
    """Basic static effect extended to alpha 85, beta +-45 (thesis 3.4.1, Pseudo Codes #1-#3).

    CL: Pseudo Code #1 at zero sideslip. CD, Cm: Pseudo Code #2 on the #1 curve. CY, Cl, Cn:
    Pseudo Code #3. ``template`` fixes flaps, Mach, altitude (its alpha and beta are ignored).
    """
    alpha_deg, beta_deg = np.asarray(alpha_deg, dtype=float), np.asarray(beta_deg, dtype=float)
    template = replace(template, beta=0.0)
    band_alpha = options.band_alpha(alpha_deg)
    t2 = t2_basic_grid(t2_model, template, alpha_deg, beta_deg)
    j0 = int(np.argmin(np.abs(beta_deg)))
    if beta_deg[j0] != 0.0:
        raise ValueError("the beta grid must contain 0")
    c1 = extend_alpha(alpha_deg, b747_basic_curves(model, template, alpha_deg), t2[:, j0], options)
    out = np.empty_like(t2)
    out[:, :, 0] = c1[:, 0][:, None]
    dc_b747 = _b747_beta_increment(model, template, beta_deg)
    for k in (1, 4):   # CD, Cm
        out[:, :, k] = pseudo_code_2(band_alpha, beta_deg, c1[:, k], dc_b747[:, k],
                                     t2[:, :, k] - t2[:, j0:j0 + 1, k], options.band)
    slopes = _b747_beta_slopes(model, template, alpha_deg)
    unscaled = {}
    for k, name in ((2, "CY"), (3, "Cl"), (5, "Cn")):
        out[:, :, k], unscaled[name] = pseudo_code_3(band_alpha, beta_deg, slopes[:, k], t2[:, :, k],
                                                     options.band, linear_beta)
    return StaticExtension(alpha_deg, beta_deg, out, unscaled)


# ============================================================================ control effects (thesis 3.4.2)

#: Control groups that have both a B-747 term (b747.TERM_GROUPS) and a T2 row (t2.TERM_ROWS).
CONTROL_GROUPS = ("elevator", "stabilizer", "aileron", "spoiler", "rudder")


def _t2_row(t2_model, group: str) -> int:
    from .t2 import TERM_ROWS

    return TERM_ROWS.index(group)


def control_increment_grids(model: B747Original, t2_model, state: AeroState, group: str,
                            alpha_deg: np.ndarray, beta_deg: np.ndarray,
                            options: ExtensionOptions = ExtensionOptions()) -> tuple[np.ndarray, np.ndarray]:
    """B-747 and T2 increments of one control group for the deflections in ``state``, stability
    axes, each (n_alpha, n_beta, 6). Deflections are matched at equal angle (thesis 3.4.2): the
    same AeroState drives both (the T2 surface mapping is :class:`upset_aero.t2.T2SurfaceMap`).
    The B-747 grid is filled only where Pseudo Codes #1/#2 give it weight (band alpha <= band
    top, |beta| < beta band top); elsewhere it is 0 (weight 0)."""
    if group not in CONTROL_GROUPS:
        raise ValueError(f"control group '{group}' unknown; choose one of {CONTROL_GROUPS}")
    row = _t2_row(t2_model, group)
    band_alpha = options.band_alpha(np.asarray(alpha_deg, dtype=float))
    b747 = np.zeros((len(alpha_deg), len(beta_deg), 6))
    t2 = np.empty_like(b747)
    for i, a in enumerate(alpha_deg):
        for j, b in enumerate(beta_deg):
            st = replace(state, alpha=float(a) * DEG, beta=float(b) * DEG)
            rows, _ = t2_model.evaluate(st)
            t2[i, j] = body_to_stability(rows[row], st.alpha)
            if band_alpha[i] <= options.band[1] and (abs(b) < BETA_BAND_DEG[1] or b == 0.0):
                b747[i, j] = model.coefficients(st).terms[group]
    return b747, t2


def extended_control(model: B747Original, t2_model, state: AeroState, group: str,
                     options: ExtensionOptions = ExtensionOptions(),
                     alpha_deg: np.ndarray = ALPHA_GRID_DEG,
                     beta_deg: np.ndarray = BETA_GRID_DEG) -> np.ndarray:
    """One control group's increment extended to alpha 85, beta +-45 (thesis 3.4.2), (n_alpha, n_beta, 6).

    Pseudo Code #1 in alpha at zero sideslip (B-747 below the band, T2 above), then Pseudo
    Code #2 for the sideslip effect: the B-747 increment's own beta dependence (zero for the
    elevator and stabilizer, as the thesis takes it) for |beta| < 5 deg, T2's beyond 15 deg.
    ``state`` holds the deflections (and flaps, Mach, ...); its alpha and beta are ignored.
    """
    alpha_deg, beta_deg = np.asarray(alpha_deg, dtype=float), np.asarray(beta_deg, dtype=float)
    j0 = int(np.argmin(np.abs(beta_deg)))
    if beta_deg[j0] != 0.0:
        raise ValueError("the beta grid must contain 0")
    b747, t2 = control_increment_grids(model, t2_model, state, group, alpha_deg, beta_deg, options)
    band_alpha = options.band_alpha(alpha_deg)
    c1 = alpha_blend(band_alpha, b747[:, j0], t2[:, j0], options.band)
    out = np.empty_like(t2)
    for k in range(6):
        out[:, :, k] = pseudo_code_2(band_alpha, beta_deg, c1[:, k], b747[:, :, k] - b747[:, j0:j0 + 1, k],
                                     t2[:, :, k] - t2[:, j0:j0 + 1, k], options.band)
    return out

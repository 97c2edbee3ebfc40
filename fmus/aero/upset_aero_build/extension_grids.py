"""Pseudo Codes #1-#3 on the thesis grids: the extended static and control tables, for analysis.

The run time blends the B-747 and T2 data point by point (:mod:`upset_aero.variants`); these
functions apply the same :mod:`upset_aero.pseudo_codes` to whole curves and grids (alpha -5:1:85
deg, beta -45:1:45 deg), for tests, analysis and figures:

* :func:`extend_alpha` / :func:`extended_basic`: Pseudo Code #1 along alpha at zero sideslip,
  optionally with the T2 curve first "fitted" to the B-747 at small alpha (thesis: "When NASA T2
  data and B-747 data showed very similar trends at small alpha, NASA T2 data was scaled to fit
  the B-747 data"): C_T2 -> s C_T2 + o, least squares over a fit range;
* :func:`extended_static`: the basic static table on the (alpha, beta) grid: CL by #1 at zero
  sideslip, CD and Cm by #2, CY, Cl, Cn by #3 (then #1);
* :func:`extended_control`: one control group's increment (elevator, stabilizer, aileron,
  spoiler, rudder) for given deflections, #1 in alpha and #2 in sideslip, deflections matched at
  equal angle.

The T2 curve is always taken at the body (FRL) alpha, its own axis; the bands apply to the alpha
of :class:`upset_aero.pseudo_codes.Bands` (body alpha by default).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from upset_aero.b747_build_up import B747Original
from upset_aero.pseudo_codes import (
    ALPHA_BAND_DEG,
    ALPHA_GRID_DEG,
    BETA_GRID_DEG,
    DEFAULT_BANDS,
    LATERAL_RATIO_BAND,
    T2_LINEAR_BETA_DEG,
    Bands,
    blend_weight,
    pseudo_code_1,
    pseudo_code_2,
    pseudo_code_3,
)
from upset_aero.state import AeroState
from upset_aero.t2_build_up import TERM_ROWS
from upset_common.frames import body_to_stability_coefficients
from upset_common.physics import RAD_PER_DEG

#: Control groups that have both a B-747 term (b747_build_up.TERM_GROUPS) and a T2 row (TERM_ROWS).
CONTROL_GROUPS = ("elevator", "stabilizer", "aileron", "spoiler", "rudder")


@dataclass(frozen=True)
class ExtensionOptions:
    """How a curve is extended: the bands (:class:`~upset_aero.pseudo_codes.Bands`) and, per
    coefficient index, the fit range [deg of band alpha] of the "fitted NASA T2 data" (absent: raw T2)."""

    bands: Bands = field(default_factory=Bands)
    fit_ranges: tuple[tuple[int, tuple[float, float]], ...] = ()


def alpha_blend(alpha_band_deg: np.ndarray, c_b747: np.ndarray, c_t2: np.ndarray,
                band: tuple[float, float] = ALPHA_BAND_DEG) -> np.ndarray:
    """Pseudo Code #1 on sampled curves: rows follow ``alpha_band_deg``, any trailing shape."""
    c_b747, c_t2 = np.asarray(c_b747, dtype=float), np.asarray(c_t2, dtype=float)
    if c_b747.shape != c_t2.shape or c_b747.shape[0] != np.size(alpha_band_deg):
        raise ValueError(f"curve shapes {c_b747.shape}, {c_t2.shape} do not match "
                         f"{np.size(alpha_band_deg)} alphas")
    ff = blend_weight(np.asarray(alpha_band_deg, dtype=float), band).reshape((-1,) + (1,) * (c_b747.ndim - 1))
    return pseudo_code_1(ff, c_b747, c_t2)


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


def fitted_t2(alpha_band_deg: np.ndarray, c_b747: np.ndarray, c_t2: np.ndarray,
              options: ExtensionOptions) -> np.ndarray:
    """The T2 curves (n_alpha, 6) with the options' coefficients fitted to the B-747 ones."""
    t2 = np.array(c_t2, dtype=float, copy=True)
    for k, fit_range in options.fit_ranges:
        s, o = fit_t2_to_b747(alpha_band_deg, t2[:, k], np.asarray(c_b747)[:, k], fit_range)
        t2[:, k] = s * t2[:, k] + o
    return t2


def extend_alpha(alpha_body_deg: np.ndarray, c_b747: np.ndarray, c_t2: np.ndarray,
                 options: ExtensionOptions = ExtensionOptions()) -> np.ndarray:
    """Pseudo Code #1 with the options' bands and T2 fits; (n_alpha, n_coefficients) curves at the
    body alphas given."""
    alpha_band = options.bands.band_alpha(np.asarray(alpha_body_deg, dtype=float))
    return alpha_blend(alpha_band, c_b747, fitted_t2(alpha_band, c_b747, c_t2, options), options.bands.alpha)


def _stability(c_body, alpha: float) -> np.ndarray:
    """(CX CY CZ Cl Cm Cn) body -> (CL CD CY Cl Cm Cn) stability axes at alpha [rad]."""
    return np.array(body_to_stability_coefficients([float(v) for v in c_body], np.cos(alpha), np.sin(alpha)))


def b747_basic_curves(model: B747Original, template: AeroState, alpha_body_deg: np.ndarray) -> np.ndarray:
    """B-747 basic static group (stability axes, CL CD CY Cl Cm Cn) along alpha at the template's
    other inputs (sideslip, flaps, Mach ...). Beyond the data the model's policy applies."""
    out = np.empty((len(alpha_body_deg), 6))
    for i, a in enumerate(alpha_body_deg):
        out[i] = model.coefficients(replace(template, alpha=float(a) * RAD_PER_DEG)).terms["basic"]
    return out


def t2_basic_curves(t2_model, template: AeroState, alpha_body_deg: np.ndarray) -> np.ndarray:
    """T2 basic static term (``T2Model.evaluate`` row 0, body axes) in stability axes (eqs 3.15-3.20)."""
    out = np.empty((len(alpha_body_deg), 6))
    for i, a in enumerate(alpha_body_deg):
        alpha = float(a) * RAD_PER_DEG
        rows, _ = t2_model.evaluate(replace(template, alpha=alpha))
        out[i] = _stability(rows[0], alpha)
    return out


def extended_basic(model: B747Original, t2_model, template: AeroState,
                   options: ExtensionOptions = ExtensionOptions(),
                   alpha_body_deg: np.ndarray = ALPHA_GRID_DEG) -> np.ndarray:
    """Basic static group extended to alpha 85 deg by Pseudo Code #1, (n_alpha, 6) stability axes."""
    return extend_alpha(alpha_body_deg, b747_basic_curves(model, template, alpha_body_deg),
                        t2_basic_curves(t2_model, template, alpha_body_deg), options)


def sideslip_blend(alpha_band_deg: np.ndarray, beta_deg: np.ndarray, c_b747: np.ndarray, dc_b747: np.ndarray,
                   c_t2: np.ndarray, dc_t2: np.ndarray, bands: Bands = DEFAULT_BANDS) -> np.ndarray:
    """Pseudo Code #2 on the (alpha, beta) grid, (n_alpha, n_beta): each model's coefficient and
    sideslip increment there (arrays that broadcast to (n_alpha, n_beta))."""
    fb = blend_weight(np.abs(np.asarray(beta_deg, dtype=float)), bands.beta)[None, :]
    ff = blend_weight(np.asarray(alpha_band_deg, dtype=float), bands.alpha)[:, None]
    return pseudo_code_2(ff, fb, c_b747, dc_b747, c_t2, dc_t2)


def t2_linear_slope(beta_deg: np.ndarray, c_t2: np.ndarray,
                    linear_beta: tuple[float, float] = T2_LINEAR_BETA_DEG) -> np.ndarray:
    """Pseudo Code #3's T2 slope per deg: the secant of ``c_t2`` (n_alpha, n_beta) over ``linear_beta``."""
    beta_deg = np.asarray(beta_deg, dtype=float)
    b1, b2 = linear_beta
    col = [int(np.argmin(np.abs(beta_deg - b))) for b in (b1, b2)]
    if not np.allclose(beta_deg[col], (b1, b2)):
        raise ValueError(f"linear-section sideslips {linear_beta} are not on the beta grid")
    c_t2 = np.asarray(c_t2, dtype=float)
    return (c_t2[:, col[1]] - c_t2[:, col[0]]) / (b2 - b1)


def lateral_blend(alpha_band_deg: np.ndarray, slope_b747: np.ndarray, slope_t2: np.ndarray, c_t2: np.ndarray,
                  c_b747: np.ndarray, bands: Bands = DEFAULT_BANDS,
                  ratio_band: tuple[float, float] = LATERAL_RATIO_BAND) -> np.ndarray:
    """Pseudo Code #3 (then #1 in alpha) for CY, Cl or Cn on the (alpha, beta) grid: slopes
    (n_alpha), coefficients (n_alpha, n_beta)."""
    ff = blend_weight(np.asarray(alpha_band_deg, dtype=float), bands.alpha)[:, None]
    scaled = pseudo_code_3(np.asarray(slope_b747, dtype=float)[:, None], np.asarray(slope_t2)[:, None],
                           c_t2, c_b747, ratio_band)
    return pseudo_code_1(ff, scaled, c_t2)


@dataclass
class StaticExtension:
    """Extended basic static coefficients on the (alpha, beta) grid, stability axes.

    ``coefficients`` has shape (n_alpha, n_beta, 6), order CL CD CY Cl Cm Cn; ``alpha_deg`` is
    the body (FRL) alpha. CL carries no sideslip effect (the run time adds it through the
    CL_max-scaled lookup of fig 3.6b). ``b747_lateral`` marks, per lateral coefficient, the alphas
    where Pseudo Code #3 uses the B-747 data (|slope ratio| beyond the ratio band, or T2 slope 0).
    """

    alpha_deg: np.ndarray
    beta_deg: np.ndarray
    coefficients: np.ndarray
    b747_lateral: dict[str, np.ndarray]


def b747_basic_grid(model: B747Original, template: AeroState, alpha_deg: np.ndarray,
                    beta_deg: np.ndarray) -> np.ndarray:
    """B-747 basic group in stability axes on the (alpha, beta) grid, (n_alpha, n_beta, 6)."""
    out = np.empty((len(alpha_deg), len(beta_deg), 6))
    for j, b in enumerate(beta_deg):
        out[:, j] = b747_basic_curves(model, replace(template, beta=float(b) * RAD_PER_DEG), alpha_deg)
    return out


def _b747_beta_slopes(model: B747Original, template: AeroState, alpha_deg: np.ndarray) -> np.ndarray:
    """B-747 d(basic)/d(beta) per deg at zero sideslip, central difference +-1 deg, (n_alpha, 6)."""
    out = np.empty((len(alpha_deg), 6))
    for i, a in enumerate(alpha_deg):
        st = replace(template, alpha=float(a) * RAD_PER_DEG)
        hi = model.coefficients(replace(st, beta=1.0 * RAD_PER_DEG)).terms["basic"]
        lo = model.coefficients(replace(st, beta=-1.0 * RAD_PER_DEG)).terms["basic"]
        out[i] = (hi - lo) / 2.0
    return out


def t2_basic_grid(t2_model, template: AeroState, alpha_deg: np.ndarray, beta_deg: np.ndarray) -> np.ndarray:
    """T2 basic term in stability axes on the (alpha, beta) grid, (n_alpha, n_beta, 6)."""
    out = np.empty((len(alpha_deg), len(beta_deg), 6))
    for j, b in enumerate(beta_deg):
        out[:, j] = t2_basic_curves(t2_model, replace(template, beta=float(b) * RAD_PER_DEG), alpha_deg)
    return out


def _zero_column(beta_deg: np.ndarray) -> int:
    j0 = int(np.argmin(np.abs(beta_deg)))
    if beta_deg[j0] != 0.0:
        raise ValueError("the beta grid must contain 0")
    return j0


def extended_static(model: B747Original, t2_model, template: AeroState,
                    options: ExtensionOptions = ExtensionOptions(),
                    alpha_deg: np.ndarray = ALPHA_GRID_DEG, beta_deg: np.ndarray = BETA_GRID_DEG,
                    linear_beta: tuple[float, float] = T2_LINEAR_BETA_DEG) -> StaticExtension:
    """Basic static effect extended to alpha 85, beta +-45 (thesis 3.4.1, Pseudo Codes #1-#3).

    CL: Pseudo Code #1 at zero sideslip. CD, Cm: Pseudo Code #2 (the T2 curve at zero sideslip
    fitted as the options say). CY, Cl, Cn: Pseudo Code #3. ``template`` fixes flaps, Mach,
    altitude (its alpha and beta are ignored).
    """
    alpha_deg, beta_deg = np.asarray(alpha_deg, dtype=float), np.asarray(beta_deg, dtype=float)
    template = replace(template, beta=0.0)
    bands = options.bands
    band_alpha = bands.band_alpha(alpha_deg)
    j0 = _zero_column(beta_deg)
    t2 = t2_basic_grid(t2_model, template, alpha_deg, beta_deg)
    b747 = b747_basic_grid(model, template, alpha_deg, beta_deg)
    t2_zero = fitted_t2(band_alpha, b747[:, j0], t2[:, j0], options)
    out = np.empty_like(t2)
    out[:, :, 0] = alpha_blend(band_alpha, b747[:, j0, 0], t2_zero[:, 0], bands.alpha)[:, None]
    for k in (1, 4):   # CD, Cm
        dc_t2 = t2[:, :, k] - t2[:, j0:j0 + 1, k]
        dc_b747 = b747[:, :, k] - b747[:, j0:j0 + 1, k]
        c_t2 = t2_zero[:, k:k + 1] + dc_t2
        out[:, :, k] = sideslip_blend(band_alpha, beta_deg, b747[:, :, k], dc_b747, c_t2, dc_t2, bands)
    slopes = _b747_beta_slopes(model, template, alpha_deg)
    b747_lateral = {}
    for k, name in ((2, "CY"), (3, "Cl"), (5, "Cn")):
        slope_t2 = t2_linear_slope(beta_deg, t2[:, :, k], linear_beta)
        out[:, :, k] = lateral_blend(band_alpha, slopes[:, k], slope_t2, t2[:, :, k], b747[:, :, k], bands)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.abs(slopes[:, k] / slope_t2)
        b747_lateral[name] = ~(ratio < LATERAL_RATIO_BAND[1])
    return StaticExtension(alpha_deg, beta_deg, out, b747_lateral)


def control_increment_grids(model: B747Original, t2_model, state: AeroState, group: str,
                            alpha_deg: np.ndarray, beta_deg: np.ndarray,
                            options: ExtensionOptions = ExtensionOptions()) -> tuple[np.ndarray, np.ndarray]:
    """B-747 and T2 increments of one control group for the deflections in ``state``, stability
    axes, each (n_alpha, n_beta, 6). Deflections are matched at equal angle (thesis 3.4.2): the
    same AeroState drives both (the T2 surface mapping is :class:`upset_aero.t2_build_up.T2SurfaceMap`).
    The B-747 grid is filled only where Pseudo Code #1 gives it weight (band alpha <= band top;
    beyond its sideslip data the B-747 model's policy applies); elsewhere it is 0 (weight 0)."""
    if group not in CONTROL_GROUPS:
        raise ValueError(f"control group '{group}' unknown; choose one of {CONTROL_GROUPS}")
    row = TERM_ROWS.index(group)
    bands = options.bands
    band_alpha = bands.band_alpha(np.asarray(alpha_deg, dtype=float))
    b747 = np.zeros((len(alpha_deg), len(beta_deg), 6))
    t2 = np.empty_like(b747)
    for i, a in enumerate(alpha_deg):
        for j, b in enumerate(beta_deg):
            st = replace(state, alpha=float(a) * RAD_PER_DEG, beta=float(b) * RAD_PER_DEG)
            rows, _ = t2_model.evaluate(st)
            t2[i, j] = _stability(rows[row], st.alpha)
            if band_alpha[i] <= bands.alpha[1]:
                b747[i, j] = model.coefficients(st).terms[group]
    return b747, t2


def extended_control(model: B747Original, t2_model, state: AeroState, group: str,
                     options: ExtensionOptions = ExtensionOptions(),
                     alpha_deg: np.ndarray = ALPHA_GRID_DEG,
                     beta_deg: np.ndarray = BETA_GRID_DEG) -> np.ndarray:
    """One control group's increment extended to alpha 85, beta +-45 (thesis 3.4.2), (n_alpha, n_beta, 6).

    Pseudo Code #2 with the B-747 sideslip effect taken as zero, as the run time (thesis 3.4.2):
    below the alpha band the B-747 increment for |beta| < 5 deg, with the T2 sideslip effect
    added beyond; above the band the T2 increment. ``state`` holds the deflections (and flaps,
    Mach, ...); its alpha and beta are ignored.
    """
    alpha_deg, beta_deg = np.asarray(alpha_deg, dtype=float), np.asarray(beta_deg, dtype=float)
    j0 = _zero_column(beta_deg)
    b747, t2 = control_increment_grids(model, t2_model, state, group, alpha_deg, beta_deg, options)
    band_alpha = options.bands.band_alpha(alpha_deg)
    dc_t2 = t2 - t2[:, j0:j0 + 1]
    bands = options.bands
    blended = [sideslip_blend(band_alpha, beta_deg, b747[..., k], 0.0, t2[..., k], dc_t2[..., k], bands)
               for k in range(6)]
    return np.stack(blended, axis=-1)

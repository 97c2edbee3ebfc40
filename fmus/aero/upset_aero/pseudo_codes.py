"""Thesis Pseudo Codes #1-#3 (section 3.4.1): how the B-747 and NASA T2 data are blended.

Every function takes floats or numpy arrays that broadcast (the offline grids,
``upset_aero_build.extension_grids``): the same arithmetic either way. The run time
(:mod:`.variants`, :mod:`.dynamic`) calls their float forms ``*_scalar``, the same operations in
the same order, C functions of doubles when compiled (``pseudo_codes.pxd``; called at C level from
the compiled modules that cimport it).

* :func:`blend_weight`: the weight FF (alpha) or fb (sideslip) of the B-747 data, 1 below a
  band, 0 above, linear inside.
* :func:`pseudo_code_1`: alpha blend ``FF C_B747 + (1 - FF) C_T2``.
* :func:`pseudo_code_2`: sideslip effect, B-747 increment for |beta| < 5 deg, T2 beyond 15 deg,
  the result blended in alpha.
* :func:`pseudo_code_3`: the T2 CY, Cl, Cn curves scaled to the B-747 sideslip slope
  (``ScaleNASA-T2``), moving to the B-747 data where the slope ratio is too large to use.

:class:`Bands` holds the two bands and which angle of attack the alpha band applies to. The
thesis' bands are in the simulation's angle of attack (body / FRL alpha, the alpha every figure
of thesis 3.5 is plotted against): that is the one default. The D6-30643 tables are indexed by
wing alpha = body + 2 deg, so their data end at body 23 deg and the B-747 part is held there for
the top 2 deg of the band; ``on_wing_alpha=True`` applies the alpha band to the wing alpha
instead (body 13-23 deg).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .b747_build_up import ALPHA_OFFSET_DEG

#: Thesis grids [deg]: alpha -5:1:85 (body / FRL), beta -45:1:45.
ALPHA_GRID_DEG = np.arange(-5.0, 86.0, 1.0)
BETA_GRID_DEG = np.arange(-45.0, 46.0, 1.0)
#: Pseudo Code #1 transition band [deg of alpha]: B-747 below, T2 above.
ALPHA_BAND_DEG = (15.0, 25.0)
#: Pseudo Code #2 transition band [deg of |beta|]: B-747 below, T2 above.
BETA_BAND_DEG = (5.0, 15.0)
#: Sideslip pair of the "linear section" of the T2 CY, Cl, Cn curves in Pseudo Code #3 [deg].
T2_LINEAR_BETA_DEG = (-4.0, 4.0)
#: |B-747 slope / T2 slope| over which Pseudo Code #3 moves from the scaled T2 curve to the B-747
#: data (the ratio of two slopes grows without bound where the T2 slope is near zero).
LATERAL_RATIO_BAND = (2.0, 4.0)


@dataclass(frozen=True)
class Bands:
    """The blend bands of Pseudo Codes #1 and #2 [deg] and the alpha they apply to (module doc)."""

    alpha: tuple[float, float] = ALPHA_BAND_DEG
    beta: tuple[float, float] = BETA_BAND_DEG
    on_wing_alpha: bool = False
    alpha_offset_deg: float = ALPHA_OFFSET_DEG

    def __post_init__(self) -> None:
        for name, (lo, hi) in (("alpha", self.alpha), ("beta", self.beta)):
            if not hi > lo:
                raise ValueError(f"blend band {name} = {(lo, hi)}: upper edge must exceed the lower")

    def band_alpha(self, alpha_body_deg):
        """The alpha [deg] the alpha band is applied to, for the body alpha [deg] (float or array)."""
        return alpha_body_deg + (self.alpha_offset_deg if self.on_wing_alpha else 0.0)


#: The bands of the thesis reading (class doc).
DEFAULT_BANDS = Bands()


def blend_weight(x, band: tuple[float, float]):
    """FF of Pseudo Code #1 (``x`` alpha) or fb of #2 (``x`` |beta|), deg: the weight of the B-747
    data, 1 for x <= band[0], 0 for x >= band[1], ``(band[1] - x) / (band[1] - band[0])`` between.
    A float for a float ``x``, an array for an array."""
    lo, hi = band
    if isinstance(x, float | int):
        return blend_weight_scalar(x, lo, hi)
    if not hi > lo:
        raise ValueError(f"blend band {band}: upper edge must exceed the lower")
    return np.clip((hi - np.asarray(x, dtype=float)) / (hi - lo), 0.0, 1.0)


def blend_weight_scalar(x: float, lo: float, hi: float) -> float:
    """:func:`blend_weight` of a float ``x`` in the band ``(lo, hi)`` [deg]."""
    if x <= lo:
        return 1.0
    if x >= hi:
        return 0.0
    return (hi - x) / (hi - lo)


def pseudo_code_1(ff, c_b747, c_t2):
    """Pseudo Code #1: ``FF C_B747 + (1 - FF) C_T2`` (C_B747 below the band, C_T2 above)."""
    return ff * c_b747 + (1.0 - ff) * c_t2


def pseudo_code_1_scalar(ff: float, c_b747: float, c_t2: float) -> float:
    """:func:`pseudo_code_1` of floats."""
    return ff * c_b747 + (1.0 - ff) * c_t2


def pseudo_code_2(ff, fb, c_b747, dc_b747, c_t2, dc_t2):
    """Pseudo Code #2: the coefficient at (alpha, beta) with the sideslip effect blended.

    ``c_b747``, ``c_t2``: each model's coefficient at (alpha, beta); ``dc_b747``, ``dc_t2``: their
    sideslip increments C(alpha, beta) - C(alpha, 0). Below the alpha band the B-747 value at zero
    sideslip carries the B-747 increment for |beta| < 5 deg, blended to the T2 increment over
    5..15 deg (weight ``fb``); that is blended in alpha with the T2 value:

        C = FF [C_B747(alpha, 0) + fb dC_B747 + (1 - fb) dC_T2] + (1 - FF) C_T2(alpha, beta)

    (a T2 curve fitted to the B-747 at zero sideslip enters as ``c_t2`` = fitted curve + dC_T2).
    """
    return ff * (c_b747 + (1.0 - fb) * (dc_t2 - dc_b747)) + (1.0 - ff) * c_t2


def pseudo_code_2_scalar(ff: float, fb: float, c_b747: float, dc_b747: float, c_t2: float,
                         dc_t2: float) -> float:
    """:func:`pseudo_code_2` of floats."""
    return ff * (c_b747 + (1.0 - fb) * (dc_t2 - dc_b747)) + (1.0 - ff) * c_t2


def pseudo_code_3(slope_b747, slope_t2, c_t2, c_b747, ratio_band: tuple[float, float] = LATERAL_RATIO_BAND):
    """Pseudo Code #3 (``ScaleNASA-T2``): a T2 lateral curve CY, Cl or Cn scaled to the B-747 slope.

    ``slope_b747``, ``slope_t2``: the sideslip derivatives per deg (T2: the secant over
    :data:`T2_LINEAR_BETA_DEG`); ``c_t2``: the T2 coefficient at (alpha, beta); ``c_b747``: the
    B-747 coefficient there. The result is ``c_t2 slope_b747 / slope_t2`` while the ratio's
    magnitude is below ``ratio_band[0]``, moving linearly to ``c_b747`` as it crosses the band,
    and ``c_b747`` beyond (also where the T2 slope is 0). Pseudo Code #1 then blends the result
    in alpha with the raw T2 curve.
    """
    if isinstance(slope_t2, float | int):
        return pseudo_code_3_scalar(slope_b747, slope_t2, c_t2, c_b747, ratio_band[0], ratio_band[1])
    slope_t2 = np.asarray(slope_t2, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(slope_t2 != 0.0, slope_b747 / np.where(slope_t2 != 0.0, slope_t2, 1.0), np.inf)
        lam = blend_weight(np.abs(ratio), ratio_band)
        scaled = lam * c_t2 * ratio + (1.0 - lam) * c_b747
    return np.where(lam == 0.0, c_b747, scaled)


def pseudo_code_3_scalar(slope_b747: float, slope_t2: float, c_t2: float, c_b747: float, lo: float,
                         hi: float) -> float:
    """:func:`pseudo_code_3` of floats, the ratio band ``(lo, hi)``."""
    ratio = slope_b747 / slope_t2 if slope_t2 != 0.0 else math.inf
    lam = blend_weight_scalar(abs(ratio), lo, hi)               # 1: scaled T2, 0: B-747 data
    return c_b747 if lam == 0.0 else lam * c_t2 * ratio + (1.0 - lam) * c_b747

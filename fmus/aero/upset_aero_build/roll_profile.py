"""The "roll" variant of the enhanced model (thesis 3.5.3, fig 3.24): the profile this project chose.

The thesis' roll model scales the NASA T2 Cl,basic, Cn,basic and dCl(alpha, p) data so that
Cl_beta, Cn_beta and Cl_p follow the NASA EUR model's profiles, which are more unstable after
the stall (Cl_basic(alpha = 30, beta) scaled by Cl_beta,EUR(30)/Cl_beta,T2(30)), and adds an
aerodynamic asymmetry Cl(alpha) at zero sideslip (sign and on/off by AeroAsym). The EUR
numbers are proprietary (the thesis' fig 3.24 has no y scale), so this project picks:

* **Stability profile** (:func:`scale_profile`): multiplier on the T2 data at each alpha,
  ``k(alpha) = 1 + A(alpha) tanh(D(alpha) / D_ref)``, where ``D`` is the T2 derivative signed
  so that positive means unstable (``+Cl_beta``, ``-Cn_beta``, ``+Cl_p``) and ``D_ref`` is
  :data:`TANH_FRACTION` of its magnitude at alpha 0 (so k is close to 1 + A or 1 - A except
  where D changes sign, and smooth there). ``A`` ramps linearly from 0 at
  alpha :data:`RAMP_DEG` [0] to :data:`A_MAX` at [1] and stays there. So where T2 is unstable
  the derivative grows (up to 1 + A_MAX times), where it is stable it shrinks (down to 1 - A_MAX
  times): the scaled derivative ``k D`` is never more stable than T2's, and both are equal below
  alpha 12 deg - the thesis' "good match at small alpha, more unstable as alpha increases",
  most of all for Cl_p (``A_MAX_CLP``).
* **Asymmetry** (:func:`asymmetry`): ``Cl = AeroAsym x ASYM_CL x w(alpha)``, a trapezoid
  through :data:`ASYM_SHAPE` (zero below the stall, full from 18 to 35 deg, tapering to 30 %).
  Magnitude: the GTM_DesignSim stall asymmetry is 0.01 over a 2-deg band (gtm/INVENTORY.md 5.1);
  the thesis takes the scale of Ref. [26]'s transport-aircraft data (not public): 0.006 here,
  about a sixth of the B-747 low-alpha full-aileron rolling moment, a parameter.
"""

from __future__ import annotations

import numpy as np

#: alpha [deg] where the instability ramp starts and reaches its full value.
RAMP_DEG = (12.0, 20.0)
#: Full-ramp amplitude for Cl_beta and Cn_beta, and for Cl_p (EUR "more aggressively unstable").
A_MAX = 0.6
A_MAX_CLP = 0.9
#: tanh knee as a fraction of |derivative| at alpha 0.
TANH_FRACTION = 0.1
#: Asymmetry amplitude (Cl at AeroAsym = +1) and its alpha shape (alpha deg, weight).
ASYM_CL = 0.006
ASYM_SHAPE = ((12.0, 0.0), (18.0, 1.0), (35.0, 1.0), (50.0, 0.3), (85.0, 0.3))


def ramp(alpha_deg: np.ndarray, amplitude: float) -> np.ndarray:
    lo, hi = RAMP_DEG
    return amplitude * np.clip((np.asarray(alpha_deg, float) - lo) / (hi - lo), 0.0, 1.0)


def multiplier(alpha_deg: np.ndarray, unstable_derivative: np.ndarray, amplitude: float) -> np.ndarray:
    """k(alpha) for one derivative signed positive-unstable (module doc)."""
    d = np.asarray(unstable_derivative, float)
    d_ref = TANH_FRACTION * abs(float(np.interp(0.0, np.asarray(alpha_deg, float), d)))
    return 1.0 + ramp(alpha_deg, amplitude) * np.tanh(d / d_ref)


def scale_profile(alpha_deg: np.ndarray, cl_beta: np.ndarray, cn_beta: np.ndarray,
                  cl_p: np.ndarray) -> np.ndarray:
    """Multipliers (n_alpha, 3) on the T2 Cl,basic, Cn,basic and dCl(alpha, p) data."""
    return np.column_stack([multiplier(alpha_deg, cl_beta, A_MAX),
                            multiplier(alpha_deg, -np.asarray(cn_beta, float), A_MAX),
                            multiplier(alpha_deg, cl_p, A_MAX_CLP)])


def asymmetry(alpha_deg: np.ndarray) -> np.ndarray:
    """Cl at zero sideslip for AeroAsym = +1 (module doc)."""
    xs, ys = zip(*ASYM_SHAPE, strict=True)
    return ASYM_CL * np.interp(np.asarray(alpha_deg, float), xs, ys)

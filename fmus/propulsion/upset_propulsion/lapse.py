# cython: cpow=True
# (compiled, a ** b of two C doubles is the C library's pow, as Python's float power is)
"""Maximum-thrust lapse of a JT9D-class high-bypass turbofan with altitude and Mach number.

Two published models, each where it holds for this engine, blended over Mach:

* **Take-off and approach Mach (M <= 0.4): Mattingly**, Heiser & Pratt, *Aircraft Engine Design*,
  2nd ed. (AIAA 2002), sec. 2.3.2, eq. 2.53 ("high bypass ratio turbofan"):

      theta0 = theta (1 + (gamma-1)/2 M^2),   delta0 = delta (1 + (gamma-1)/2 M^2)^(gamma/(gamma-1))
      lapse  = delta0 (1 - 0.49 sqrt(M))                                 theta0 <= TR
      lapse  = delta0 (1 - 0.49 sqrt(M) - 3 (theta0 - TR) / (1.5 + M))   theta0 >  TR

  with theta = T/T_SL, delta = p/p_SL and TR the throttle ratio: 0.80 of static thrust at M 0.23,
  the steep low-speed lapse of a fan of bypass ratio 5-6.
* **Cruise Mach (M >= 0.7): the JT9D-3 engine deck** of JSBSim (github JSBSim-Team/jsbsim,
  ``engine/JT9D-3.xml`` @0b688c80, Aero-Matic v0.8; b747_facts.json ``engines.JSBSim_JT9D-3_deck``),
  as the fit sigma^n (1 + a1 M + a2 M^2 + (1 - sigma)(b1 M + b2 M^2)) of its maximum-thrust table
  (:data:`~.constants.LAPSE_FIT`, within 2.5 % of the table over Mach 0-0.95, 0-50,000 ft density
  altitude): 0.28 at 40,000 ft and M 0.8, where Mattingly's formula gives 0.159, less than the
  CR-2144 cruise drag there. The deck is generic (Aero-Matic's one turbofan table); its Mach factor
  at low speed (0.93 at M 0.2, sea level) is too flat for this bypass ratio, hence Mattingly there.

Between M 0.4 and 0.7 the weight of the deck rises as a smoothstep (:data:`~.constants.
LAPSE_BLEND_MACH`, picked: the take-off / approach and the climb-cruise regimes). Scalar float math.
The unit receives density and speed of sound (docs/icd.md), so temperature and pressure follow
from the perfect-gas law: T = a^2 / (gamma R), p = rho R T.
"""

from __future__ import annotations

import math

from .constants import GAMMA_AIR, LAPSE_BLEND_MACH, LAPSE_FIT, P_SL, R_AIR, RHO_SL, T_SL


def temperature_pressure_ratios(rho: float, speed_of_sound: float) -> tuple[float, float]:
    """Static (theta, delta) = (T/T_SL, p/p_SL) from density [kg/m3] and speed of sound [m/s]."""
    temperature = speed_of_sound * speed_of_sound / (GAMMA_AIR * R_AIR)
    pressure = rho * R_AIR * temperature
    return temperature / T_SL, pressure / P_SL


def mattingly_lapse(mach: float, theta: float, delta: float, throttle_ratio: float) -> float:
    """Maximum-thrust ratio T_max / T_SLS of Mattingly eq. 2.53, clipped at 0."""
    mach = max(mach, 0.0)
    ram = 1.0 + 0.5 * (GAMMA_AIR - 1.0) * mach * mach
    theta0 = theta * ram
    delta0 = delta * ram ** (GAMMA_AIR / (GAMMA_AIR - 1.0))
    factor = 1.0 - 0.49 * math.sqrt(mach)
    if theta0 > throttle_ratio:
        factor -= 3.0 * (theta0 - throttle_ratio) / (1.5 + mach)
    return max(delta0 * factor, 0.0)


def deck_lapse(mach: float, rho: float) -> float:
    """Maximum-thrust ratio T_max / T_SLS of the JT9D deck fit at Mach ``mach``, density ``rho``."""
    n, a1, a2, b1, b2 = LAPSE_FIT
    sigma = rho / RHO_SL
    if sigma <= 0.0:
        return 0.0
    mach = mach if mach > 0.0 else 0.0
    factor = 1.0 + mach * (a1 + a2 * mach + (1.0 - sigma) * (b1 + b2 * mach))
    return sigma ** n * factor if factor > 0.0 else 0.0


def deck_weight(mach: float) -> float:
    """Weight of the deck in the blend: 0 up to the first blend Mach, 1 from the second (smoothstep)."""
    low, high = LAPSE_BLEND_MACH
    if mach <= low:
        return 0.0
    if mach >= high:
        return 1.0
    x = (mach - low) / (high - low)
    return x * x * (3.0 - 2.0 * x)


def thrust_lapse(mach: float, rho: float, speed_of_sound: float, throttle_ratio: float) -> float:
    """Maximum-thrust ratio T_max / T_SLS: Mattingly at low Mach, the JT9D deck at cruise Mach."""
    weight = deck_weight(mach)
    if weight >= 1.0:
        return deck_lapse(mach, rho)
    theta, delta = temperature_pressure_ratios(rho, speed_of_sound)
    low = mattingly_lapse(mach, theta, delta, throttle_ratio)
    return low if weight <= 0.0 else low + weight * (deck_lapse(mach, rho) - low)

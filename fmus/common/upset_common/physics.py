"""Physical constants and exact unit conversions every unit shares (one source of truth).

Each FMU bundles its own copy of this package (``upset_<unit>_common``); the units' constants
modules take these values from here under their own names.
"""

from __future__ import annotations

import math

#: Standard acceleration of gravity [m/s2] (ISO 80000-3, ISA).
STANDARD_GRAVITY = 9.80665
#: Specific gas constant of dry air [J/(kg K)] (ISA, ICAO Doc 7488).
AIR_GAS_CONSTANT = 287.05287
#: ISA sea-level density [kg/m3]: the reference of the equivalent airspeed.
ISA_SEA_LEVEL_DENSITY = 1.225
#: Metres per international foot (exact).
FOOT = 0.3048
#: Metres per second per knot (exact).
KNOT = 1852.0 / 3600.0
#: Radians per degree: an angle in deg times RAD_PER_DEG is in rad.
RAD_PER_DEG = math.pi / 180.0
#: Degrees per radian: an angle in rad times DEG_PER_RAD is in deg.
DEG_PER_RAD = 180.0 / math.pi
#: Radians per degree (the same as RAD_PER_DEG: one degree in rad).
DEG = RAD_PER_DEG

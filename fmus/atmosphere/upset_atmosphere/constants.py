"""Every numeric constant of the atmosphere unit, with its source (one source of truth)."""

from __future__ import annotations

from upset_common.physics import AIR_GAS_CONSTANT, FOOT, ISA_SEA_LEVEL_DENSITY
from upset_common.physics import KNOT as KT  # noqa: F401 (m/s per knot, exact)
from upset_common.physics import STANDARD_GRAVITY as G0  # noqa: F401 (m/s2, standard gravity)

# ---------------------------------------------------------------- ISA (US Standard Atmosphere 1976 /
# ICAO Doc 7488, identical below 32 km; MOTION_ENV_QLC.md section 2.1)
R_AIR = AIR_GAS_CONSTANT      # J/(kg K), specific gas constant of dry air
GAMMA_AIR = 1.4               # ratio of specific heats
T0 = 288.15                   # K, sea-level temperature
P0 = 101325.0                 # Pa, sea-level pressure
RHO0 = ISA_SEA_LEVEL_DENSITY  # kg/m3, sea-level density
EARTH_RADIUS = 6356766.0      # m, r0 of the geopotential conversion H = r0 z / (r0 + z)
#: (base geopotential height m, base temperature K, lapse rate K/m) of the layers used (to 20 km).
ISA_LAYERS = ((0.0, 288.15, -0.0065), (11000.0, 216.65, 0.0), (20000.0, 216.65, 0.001))
#: Geopotential range served by the model (m); outside it the unit errors or clamps and flags.
ISA_H_MIN = -500.0
ISA_H_MAX = 20000.0

# ---------------------------------------------------------------- units
FT = FOOT                    # m per ft (exact)

# ---------------------------------------------------------------- turbulence (MIL-F-8785C section 3.7,
# via MOTION_ENV_QLC.md section 2.2; probability-of-exceedance table as in JSBSim FGWinds.cpp)
#: Wind speed at 20 ft for the low-altitude model, by intensity 1 light / 2 moderate / 3 severe (kt).
W20_KT = {1: 15.0, 2: 30.0, 3: 45.0}
#: Heights (ft) bounding the low-altitude (<= 1000 ft) and medium/high-altitude (>= 2000 ft) models.
LOW_ALTITUDE_LIMIT_FT = 1000.0
HIGH_ALTITUDE_LIMIT_FT = 2000.0
#: Lowest height (ft) used in the low-altitude formulas (MIL-F-8785C: h >= 10 ft).
MIN_TURBULENCE_HEIGHT_FT = 10.0
#: Scale length above 2000 ft (ft): Dryden 1750, von Karman 2500 (MIL-F-8785C convention).
HIGH_ALTITUDE_SCALE_FT = {1: 1750.0, 2: 2500.0}
#: Altitudes (ft) of the probability-of-exceedance table columns.
POE_ALTITUDES_FT = (500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0,
                    55000.0, 65000.0, 75000.0, 80000.0)
#: sigma (ft/s) rows: light = POE index 3 (1e-2), moderate = 4 (1e-3), severe = 6 (1e-5).
POE_SIGMA_FTPS = {
    1: (6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0),
    2: (8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0),
    3: (15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1),
}
#: von Karman rational approximation coefficients (MOTION_ENV_QLC.md 2.2; MATLAB/8785C form).
VK_U_NUM = (1.0, 0.25)                       # 1 + 0.25 T s
VK_U_DEN = (1.0, 1.357, 0.1987)              # 1 + 1.357 T s + 0.1987 T^2 s^2
VK_VW_NUM = (1.0, 2.7478, 0.3398)
VK_VW_DEN = (1.0, 2.9958, 1.9754, 0.1539)
VK_A = 1.339                                  # von Karman spectrum constant
#: Wing span of the B-747-100 (m): b747_facts.json geometry/b_ft = 195.68 ft (CR-2144).
B747_WINGSPAN = 195.68 * FT
#: Floor on the true airspeed used by the frozen-field turbulence filters (m/s).
MIN_TURBULENCE_AIRSPEED = 1.0

# ---------------------------------------------------------------- microburst (Robinson triple ring;
# values chosen here, see docs/atmosphere.md "Microburst": the originals are not public [NF])
#: Ring radii as fractions of the microburst radius D/2.
RING_RADIUS_FRACTIONS = (0.4, 0.7, 1.0)
#: Share of the total circulation carried by each ring (sum 1).
RING_STRENGTH_FRACTIONS = (0.6, 0.25, 0.15)
#: Vortex core radius as a fraction of the microburst radius D/2.
CORE_RADIUS_FRACTION = 0.2
#: Lookup-table extent: radial to this many diameters, axial +- this many diameters (plus the
#: image offset), and the number of grid points along each axis.
TABLE_RADIAL_EXTENT = 2.5
TABLE_AXIAL_EXTENT = 1.25
TABLE_POINTS_RADIAL = 501
TABLE_POINTS_AXIAL = 501

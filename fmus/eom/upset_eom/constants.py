"""Unit constants and default parameters of the eom unit (one source of truth).

Defaults are a representative Boeing 747-100 approach loading taken from
``b747/b747_facts.json`` key ``mass_inertia.approach_landing_TableIX3_FC1_FC2``
(NASA CR-2144 Table IX-3, flight conditions 1-2): W = 564,032 lb,
Ix = 14.2e6, Iy = 32.3e6, Iz = 45.4e6, Ixz = 0.87005e6 slug.ft^2, body axes,
Ixz positive per the CR-2144 convention (inertia tensor off-diagonal = -Ixz).
"""

from __future__ import annotations

from upset_common.physics import FOOT, STANDARD_GRAVITY
from upset_eom.inertia import MassProperties

#: Standard acceleration of gravity [m/s^2] (flat earth, constant).
GRAVITY = STANDARD_GRAVITY

#: Exact conversion factors (international foot and avoirdupois pound).
FT_TO_M = FOOT
IN_TO_M = 0.0254
LB_TO_KG = 0.45359237
SLUG_TO_KG = 14.593902937206364  # 1 slug = 1 lbf.s^2/ft = LB_TO_KG * GRAVITY / FT_TO_M kg
SLUG_FT2_TO_KG_M2 = SLUG_TO_KG * FT_TO_M * FT_TO_M

# b747_facts.json: mass_inertia.approach_landing_TableIX3_FC1_FC2 (CR-2144 Table IX-3, FC1/FC2)
_APPROACH_W_LB = 564032.0
_APPROACH_IX_SLUGFT2 = 14.2e6
_APPROACH_IY_SLUGFT2 = 32.3e6
_APPROACH_IZ_SLUGFT2 = 45.4e6
_APPROACH_IXZ_SLUGFT2 = 870050.0

DEFAULT_MASS_PROPERTIES = MassProperties(
    mass=_APPROACH_W_LB * LB_TO_KG,
    Ixx=_APPROACH_IX_SLUGFT2 * SLUG_FT2_TO_KG_M2,
    Iyy=_APPROACH_IY_SLUGFT2 * SLUG_FT2_TO_KG_M2,
    Izz=_APPROACH_IZ_SLUGFT2 * SLUG_FT2_TO_KG_M2,
    Ixz=_APPROACH_IXZ_SLUGFT2 * SLUG_FT2_TO_KG_M2,
)

# Pilot station (flight-deck eye point) relative to the CG, body axes [m].
# x: the JSBSim 747-400 model shipped in b747/raw/jsbsim_747-400/747-400.xml puts the
#    EYEPOINT at structural x = 218 in and the CG at x = 1342 in (structural x points aft),
#    so the eye is (1342 - 218) in = 28.55 m ahead of the CG; the -100 and -400 share the
#    forward fuselage and flight deck.
# y: on the flight-deck centreline (the captain's eye is 21 in = 0.53 m left, y = -0.53).
# z: 3.0 m above the CG (body z down, hence negative). [mem] estimate, not a source
#    number: the flight deck sits on the upper deck, roughly 3-4 m above the main-deck
#    floor/wing-root level where the CG is; the JSBSim file's own CG height is marked
#    "GUESSTIMATE" and is not used. A parameter (pilot_z), so a study can change it.
_JSBSIM_EYEPOINT_X_IN = 218.0
_JSBSIM_CG_X_IN = 1342.0
DEFAULT_PILOT_POSITION: tuple[float, float, float] = (
    (_JSBSIM_CG_X_IN - _JSBSIM_EYEPOINT_X_IN) * IN_TO_M,
    0.0,
    -3.0,
)

#: Default number of RK4 substeps per communication step.
DEFAULT_SUBSTEPS = 2

#: Airspeed below which alpha, beta and their rates are reported as zero [m/s].
MIN_AIRSPEED_FOR_ANGLES = 1e-6

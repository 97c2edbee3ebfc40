"""Constants of the flight-control unit: surface limits, actuator rates, gearings.

Signs (docs/icd.md): elevator, stabilizer, ailerons positive trailing edge down
(negative elevator/stabilizer = nose up); rudder positive trailing edge left
(nose-left yaw); spoilers positive up; flaps positive down. Angles in rad at the
interface; the constants below are in degrees where the sources give degrees.

Sources: thesis Table 3.1 (limits; b747_facts.json control_surfaces.thesis_limits_deg,
each value matched by the Gijsrooy 747-400 FCS); the JSBSim 747-400 FCS
(raw/jsbsim_747-400/747-400.xml, Gijsrooy/747-400 @4cb77847, GPL-2.0, citing D6-30643)
for rates and gearings, read at build time by :mod:`upset_controls.bundle` where they
are tables.
"""

from __future__ import annotations

from upset_common.physics import DEG  # noqa: F401 (re-exported: the unit's angle conversion)
from upset_common.physics import ISA_SEA_LEVEL_DENSITY as RHO_SL  # noqa: F401 (equivalent airspeed)
from upset_common.physics import KNOT as KT_TO_MS  # noqa: F401

# ---------------------------------------------------------------- position limits, thesis Table 3.1 [deg]
ELEVATOR_LIMITS_DEG = (-23.0, 17.0)
STABILIZER_LIMITS_DEG = (-12.0, 3.0)
INBOARD_AILERON_LIMITS_DEG = (-20.0, 20.0)
OUTBOARD_AILERON_LIMITS_DEG = (-25.0, 15.0)
RUDDER_LIMITS_DEG = (-25.0, 25.0)
INBOARD_SPOILER_LIMITS_DEG = (0.0, 20.0)
OUTBOARD_SPOILER_LIMITS_DEG = (0.0, 45.0)
FLAP_LIMITS_DEG = (0.0, 30.0)

#: Spoiler panels 1..12 from the left wing tip (docs/icd.md). Panels 5-8 are the
#: inboard (20 deg) panels, 6 and 7 the ground spoilers that only the speed-brake
#: handle moves (b747_facts control_surfaces.Gijsrooy_747-400_limits_deg.spoiler_panels_max_deg).
N_SPOILERS = 12
INBOARD_SPOILER_PANELS = (5, 6, 7, 8)
LEFT_WING_PANELS = tuple(range(1, 7))
RIGHT_WING_PANELS = tuple(range(7, 13))

# ---------------------------------------------------------------- actuator rates [deg/s]
#: Elevator: 37 deg/s both ways with all hydraulic systems (747-400.xml switch
#: fcs/elevator-rate-up/-down default 0.646 rad/s).
ELEVATOR_RATE_DEG_S = 37.0
#: Rudder: 50 deg/s (747-400.xml "Rudder Actuator" rate_limit 0.8727 rad/s).
RUDDER_RATE_DEG_S = 50.0
#: Ailerons: 747-400.xml takes them from a hydraulic-system file that is not in the
#: data; 40 deg/s is chosen, between the file's elevator (37) and rudder (50) rates and
#: in the 40-60 deg/s range of transport hydraulic aileron actuators.
AILERON_RATE_DEG_S = 40.0
#: Stabilizer trim rate, D6-30643 graph 8.3-2 as tabulated in 747-400.xml
#: (fcs/stabilizer/rate-deg_sec): 0.5 deg/s up to 180 kt CAS, 0.2 deg/s from 250 kt,
#: linear in between (b747_facts control_surfaces.Gijsrooy_747-400_limits_deg.stab_rate_deg_s).
STAB_RATE_LOW_SPEED_DEG_S = 0.5
STAB_RATE_HIGH_SPEED_DEG_S = 0.2
STAB_RATE_BREAK_LOW_KT = 180.0
STAB_RATE_BREAK_HIGH_KT = 250.0

# ---------------------------------------------------------------- gearings
#: Column to elevator: full aft (+1) -23 deg, full forward (-1) +17 deg, linear each
#: way (747-400.xml fcs/elevator[0]/int-pos-rad table; the file's +-1 deg neutral
#: offset between inboard and outboard elevators averages out in one `elevator`).
#: Wheel to ailerons (747-400.xml aerosurface_scale fcs/aileron[0..3]/int-pos-rad,
#: linear in the wheel): inboard +-20 deg; outboard 25 deg trailing edge up / 15 deg
#: down, scaled by the lockout gain (outboard ailerons only with flaps extended,
#: thesis 3.4.2). The D6-30643 wheel-to-aileron graph itself is not in the data.
#: Pedal to rudder: linear, full pedal = 25 deg.
#: Outboard-aileron lockout: the gain ramps from 0 (flaps up) to 1 at this flap angle.
OUTBOARD_AILERON_UNLOCK_FLAP_DEG = 1.0

# ---------------------------------------------------------------- landing gear
#: Gear transit time [s] (747-400.xml kinematic gear/unit[n]/pos: 0 -> 1 in 25 s).
GEAR_TRANSIT_TIME_S = 25.0

# ---------------------------------------------------------------- failure injection
#: Names accepted by the `jam_surface` parameter ("" = no jam).
JAM_SURFACES = ("", "elevator", "stabilizer", "rudder", "aileron", "aileron_left_inboard",
                "aileron_left_outboard", "aileron_right_inboard", "aileron_right_outboard")
#: Default rudder hardover: to +25 deg (trailing edge left, nose left, as at Pittsburgh
#: 1994, thesis scenario 4) at the rudder actuator rate.
RUDDER_HARDOVER_TARGET_DEG = 25.0
RUDDER_HARDOVER_RATE_DEG_S = RUDDER_RATE_DEG_S

#: Bit mask of the `failure_active` output.
FAILURE_JAM = 1
FAILURE_RUDDER_HARDOVER = 2
FAILURE_STAB_RUNAWAY = 4

#: Name of the derived-table file the bundle writes and the FMU reads from its resources.
TABLES_FILE_NAME = "upset_controls_fcs_tables.json"

# Cython declarations augmenting recognition.py when upset build compiles it (pure-Python mode: the
# .py runs unchanged without them). The recognition of plain floats and the equivalent airspeed are
# C functions of doubles, called at C level by the compiled pilot core (pilot.pxd cimports them);
# math.sqrt is the C library's (the one Python's math calls).

cimport cython
from libc cimport math

cdef double _RHO_SL
cdef int _NONE, _STALL, _WINDSHEAR, _NOSE_HIGH, _NOSE_LOW_HIGH_BANK, _YAW_ROLL_DIVERGENCE


@cython.locals(near_ground=bint, sinking=bint, slow=bint, sinking_off_path=bint, fast=bint, yawing=bint)
cpdef int classify(double alpha, double beta, double V_tas, double r, double phi, double theta,
                   double altitude, double vel_down, double reference_airspeed, double approach_sink_rate,
                   double stick_shaker_alpha, double windshear_max_altitude, double windshear_sink_rate,
                   double windshear_airspeed_loss, double windshear_sink_deviation,
                   double windshear_airspeed_gain, double sideslip, double yaw_rate, double bank,
                   double pitch_down, double pitch_up) noexcept

cpdef double equivalent_airspeed(double V_tas, double rho) except? -1.0

# Cython declarations augmenting laws.py when upset build compiles it (pure-Python mode: the .py runs
# unchanged without them). The control laws of plain floats are C functions of doubles, called at C
# level by the compiled pilot core (pilot.pxd cimports them); PiLoop is an extension type with C
# fields. math.atan2, sin and cos are the C library's functions (the ones Python's math calls).

cimport cython
from libc cimport math

cdef double _GRAVITY

cpdef double clamp(double x, double low, double high) noexcept
cpdef double wrap_angle(double angle) noexcept


cdef class PiLoop:
    cdef public double kp, ki, low, high, integral

    cpdef void hold(self, double output) noexcept

    @cython.locals(raw=double, saturated_high=bint, saturated_low=bint)
    cpdef double update(self, double error, double dt) noexcept


@cython.locals(q_cmd=double)
cpdef double pitch_rate(double theta_target, double theta, double alpha, double nz, double alpha_limit,
                        double nz_max, double nz_min, double pitch_to_rate, double alpha_to_rate,
                        double nz_to_rate, double q_max, double V_tas) except? -1.0

@cython.locals(g_over_v=double)
cpdef double bounded_rate(double q_cmd, double alpha, double nz, double alpha_limit, double nz_max,
                          double nz_min, double alpha_to_rate, double nz_to_rate, double V_tas) except? -1.0

cpdef double roll_rate(double phi, double bank_to_rate, double p_max, double phi_target) noexcept

cpdef double throttle_for_speed(double reference_airspeed, double V_tas, double base_throttle,
                                double speed_to_throttle) noexcept

@cython.locals(q_cmd=double)
cpdef double flight_path_rate(double gamma_target, double gamma, double alpha, double nz, double alpha_limit,
                              double nz_max, double nz_min, double gamma_to_rate, double alpha_to_rate,
                              double nz_to_rate, double q_max, double V_tas) except? -1.0

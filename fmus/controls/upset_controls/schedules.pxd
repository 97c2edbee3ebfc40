# Cython declarations augmenting schedules.py when upset build compiles it (pure-Python mode: the
# .py runs unchanged without them): the gearings and the spoiler schedule's lookups and
# interpolation are C functions of C doubles, called at C level by the compiled controls core
# (fcs.pxd cimports them).

cimport cython

cdef double DEG
cdef tuple ELEVATOR_LIMITS_DEG, INBOARD_AILERON_LIMITS_DEG, OUTBOARD_AILERON_LIMITS_DEG, RUDDER_LIMITS_DEG

cpdef double piecewise_gain(double command, double at_plus_one, double at_minus_one) noexcept

cpdef double elevator_command(double column) except? -1.0

@cython.locals(up_in=double, down_in=double, up_out=double, down_out=double, right_in=double,
               right_out=double, left_in=double, left_out=double)
cpdef (double, double, double, double) aileron_command_values(double wheel, double outboard_gain) except *

cpdef double rudder_command(double pedal) except? -1.0

cpdef double outboard_aileron_gain(double flaps, double unlock_flap) except? -1.0

@cython.locals(low_index=Py_ssize_t, high_index=Py_ssize_t, middle=Py_ssize_t, pivot=double, i=Py_ssize_t,
               low=double, high=double)
cpdef (Py_ssize_t, double) _segment(double[::1] breaks, Py_ssize_t first, Py_ssize_t count, double value)

@cython.locals(row=tuple, next_row=tuple, a=double, b=double, c=double, e=double, low=double,
               high=double)
cpdef double _table_at(tuple d, bint by_wheel, Py_ssize_t i, double fi, Py_ssize_t j, double fj)


cdef class SpoilerSchedule:
    cdef public Py_ssize_t panels
    cdef public double[::1] breaks, deg
    cdef public int[::1] handle_first, handle_count, wheel_first, wheel_count, deg_first, deg_width

    @cython.locals(breaks=double[::1], deg=double[::1], handle_at=Py_ssize_t, wheel_at=Py_ssize_t,
                   i=Py_ssize_t, fi=double, j=Py_ssize_t, fj=double, k=Py_ssize_t, first=Py_ssize_t,
                   width=Py_ssize_t, row=Py_ssize_t, a=double, b=double, c=double, e=double, low=double,
                   high=double, value=double)
    cpdef void commands_into(self, double handle_deg, double wheel_deg, double[::1] values) except *

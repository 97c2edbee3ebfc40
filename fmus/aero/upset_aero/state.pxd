# Cython declarations augmenting state.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them): the body-to-stability rows on float64 buffers as a typed C function,
# called at C level by the compiled modules whose .pxd cimports it.

cimport cython
# math.cos, math.sin and the rest are the C library's functions (the ones Python's math calls)
from libc cimport math


@cython.locals(cx=double, cz=double, cl=double, cn=double)
cpdef void to_stability_rows(double[::1] src, Py_ssize_t s, double[::1] dst, Py_ssize_t d, Py_ssize_t n,
                             double ca, double sa) noexcept


cdef bint _COMPILED


cdef class StateValues:
    cdef public object source
    cdef public double alpha, beta, V_tas, p, q, r, alpha_dot, beta_dot, rho, mach, altitude, nz
    cdef public double elevator, stabilizer, aileron_left_inboard, aileron_left_outboard
    cdef public double aileron_right_inboard, aileron_right_outboard, rudder, flaps, gear
    cdef public object spoilers
    cpdef StateValues fill(self, object state)
    cpdef StateValues fill_inputs(self, dict attributes, tuple spoilers)
    @cython.locals(sp=object)
    cpdef validate(self)


cpdef object values_of(object state, StateValues scratch)

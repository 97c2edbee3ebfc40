# Cython declarations augmenting model.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them): AeroModel as an extension type with C fields (the geometry as
# doubles, the result buffer a typed view) and the forces and moments as a typed C function.

cimport cython
# math.cos, math.sin and the rest are the C library's functions (the ones Python's math calls)
from libc cimport math

from .state cimport StateValues, values_of

cdef Py_ssize_t _COEF, _BODY, _FORCES, _MOMENTS
cdef bint _COMPILED


cdef class AeroModel:
    cdef public object variant, geometry, result, variant_model
    cdef public double cg_frac_mac
    cdef double[::1] _values
    cdef double _area, _span, _chord
    cdef StateValues _state_values
    @cython.locals(st=StateValues)
    cpdef object evaluate(self, object state)
    @cython.locals(values="double[::1]", i=Py_ssize_t, out=list)
    cpdef list output_list(self, Py_ssize_t n)
    cpdef Py_ssize_t _checked_count(self, Py_ssize_t n) except -1
    @cython.locals(values="double[::1]", i=Py_ssize_t, x=double)
    cpdef Py_ssize_t first_not_finite(self, Py_ssize_t n) except? -2


@cython.locals(ca=double, sa=double, c=Py_ssize_t, lift=double, drag=double, cy=double, cl=double,
               cm=double, cn=double, cx=double, cz=double, cl_b=double, cn_b=double, b=Py_ssize_t,
               qs=double, f=Py_ssize_t, m=Py_ssize_t)
cdef void _forces_into(double[::1] v, double alpha, double rho, double v_tas, double area, double span,
                       double chord) noexcept

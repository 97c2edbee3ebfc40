# Cython declarations augmenting variants.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them): the row loops over float64 buffers as typed C functions, the pseudo
# codes called at C level (pseudo_codes.pxd).

cimport cython

from . cimport pseudo_codes

cdef Py_ssize_t _COEF, _BD, _BASIC, _DYNAMIC, _CONTROLS, _ELEVATOR, _FLAPS, _OTHER, _CG


@cython.locals(k=Py_ssize_t, cx=double, cz=double, cl=double, cn=double)
cpdef void to_stability_rows(double[::1] src, Py_ssize_t s, double[::1] dst, Py_ssize_t d, Py_ssize_t n,
                             double ca, double sa) noexcept
@cython.locals(j=Py_ssize_t, t=Py_ssize_t, acc=double)
cdef void _t2_groups(double[::1] rows, double[::1] out) noexcept
@cython.locals(row=Py_ssize_t, b_row=Py_ssize_t, o=Py_ssize_t, t=Py_ssize_t, j=Py_ssize_t, scale=double,
               x=double)
cdef void _controls(double[::1] out, double[::1] t2s, double[::1] zero, object bterm, tuple control_rows,
                    double ff, double fb)
@cython.locals(j=Py_ssize_t, e=Py_ssize_t)
cdef void _sum_rows(double[::1] out, double dcg, double chord, double span) noexcept

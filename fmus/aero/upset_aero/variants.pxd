# Cython declarations augmenting variants.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them): the row loops over float64 buffers as typed C functions, the pseudo
# codes called at C level (pseudo_codes.pxd).

cimport cython

from . cimport pseudo_codes

cdef Py_ssize_t _COEF, _BD, _BASIC, _DYNAMIC, _CONTROLS, _ELEVATOR, _FLAPS, _OTHER, _CG
cdef Py_ssize_t _B_BASIC, _B_AEROELASTIC, _B_NZ, _B_GROUND_EFFECT
cdef Py_ssize_t _S_dCDbeta, _S_dCmsideslip, _S_KBge, _S_CLalpha_0, _S_CLalpha_2, _S_dCybsideslip
cdef Py_ssize_t _S_dCybaeroelastic, _S_FyB, _S_Clb_1, _S_Clb_3, _S_Clb_5, _S_Fbeta, _S_Cnb_alpha
cdef Py_ssize_t _S_Cnb_aeroelastic, _S_Fnbeta


@cython.locals(k=Py_ssize_t, cx=double, cz=double, cl=double, cn=double)
cpdef void to_stability_rows(double[::1] src, Py_ssize_t s, double[::1] dst, Py_ssize_t d, Py_ssize_t n,
                             double ca, double sa) noexcept
@cython.locals(j=Py_ssize_t, t=Py_ssize_t, acc=double)
cdef void _t2_groups(double[::1] rows, double[::1] out) noexcept
@cython.locals(row=Py_ssize_t, b_row=Py_ssize_t, o=Py_ssize_t, t=Py_ssize_t, j=Py_ssize_t, scale=double,
               x=double)
cdef void _controls(double[::1] out, double[::1] t2s, double[::1] zero, double[::1] bterm,
                    tuple control_rows, double ff, double fb)
@cython.locals(j=Py_ssize_t, e=Py_ssize_t)
cdef void _sum_rows(double[::1] out, double dcg, double chord, double span) noexcept
cdef tuple _b747_lift_drag_pitch(double[::1] bterm)
cdef tuple _b747_sideslip_drag_pitch(double[::1] v)
@cython.locals(j=Py_ssize_t, b_row=Py_ssize_t, o=Py_ssize_t)
cdef void _b747_rows(double[::1] out, double[::1] bterm, tuple control_rows)
@cython.locals(j=Py_ssize_t)
cdef void _other_row(double[::1] out, double[::1] bterm, double ff) noexcept
@cython.locals(b_cy=double, b_cl=double, b_cn=double, b=Py_ssize_t)
cdef tuple _scaled_lateral(double raw_cy, double raw_cl, double raw_cn, double slope_cy, double slope_cl,
                           double slope_cn, double[::1] v, double gear, double[::1] bterm, double lo,
                           double hi)
@cython.locals(kb=double, dn=double, up=double, cy=double, cl=double, cn=double)
cdef tuple _b747_beta_slopes(double[::1] v, double gear)

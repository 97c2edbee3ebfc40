# Cython declarations augmenting variants.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them): EnhancedB747 as an extension type with C fields (its buffers typed
# views, its lookups' kept forms, the T2 build-up, the dynamic term and the shared pre-lookups called
# at C level), the row loops over float64 buffers as typed C functions, the pseudo codes called at C
# level (pseudo_codes.pxd).

cimport cython
# math.cos, math.sin and the rest are the C library's functions (the ones Python's math calls)
from libc cimport math

from . cimport pseudo_codes
from .b747_build_up cimport B747Original
from .dynamic cimport EnhancedDynamic
from .state cimport StateValues, to_stability_rows, values_of
from .t2_build_up cimport T2Model
from .tables cimport KeptLookup, PreLookups, locate_group

cdef Py_ssize_t _COEF, _BD, _BASIC, _DYNAMIC, _CONTROLS, _ELEVATOR, _FLAPS, _OTHER, _CG
cdef Py_ssize_t _B_BASIC, _B_AEROELASTIC, _B_NZ, _B_GROUND_EFFECT
cdef Py_ssize_t _S_dCDbeta, _S_dCmsideslip, _S_KBge, _S_CLalpha_0, _S_CLalpha_2, _S_dCybsideslip
cdef Py_ssize_t _S_dCybaeroelastic, _S_FyB, _S_Clb_1, _S_Clb_3, _S_Clb_5, _S_Fbeta, _S_Cnb_alpha
cdef Py_ssize_t _S_Cnb_aeroelastic, _S_Fnbeta
cdef int _RATE, _B747_KEPT


cdef class EnhancedB747:
    cdef public object variant, options, db, _fit_flaps, _fit_up, _stall_down, _stall_up, _switch
    cdef public object _clb_pre, _clb_post, _alpha_1d, _t2_beta0, last_weights, _own_out
    cdef public bint roll, b747_regime_shortcut
    cdef public int aero_asym
    cdef public double cg_frac_mac, _alpha_lo, _alpha_hi, _beta_lo, _beta_hi, _alpha_offset
    cdef public double _ratio_lo, _ratio_hi
    cdef public T2Model t2
    cdef public B747Original b747
    cdef public PreLookups _pl
    cdef public EnhancedDynamic dynamic
    cdef public StateValues _state_values
    cdef public dict control_scale
    cdef public tuple _control_rows, _t2_rows_used
    cdef public list _alpha_pls, _flaps_pls, _mach_pls, _beta_pls, _x_pre_pls, _x_post_pls
    cdef public KeptLookup _k_fit_flaps, _k_fit_up, _k_stall_down, _k_stall_up, _k_switch, _k_clb_pre
    cdef public KeptLookup _k_clb_post, _k_alpha_1d, _k_t2_beta0
    cdef double[::1] _t2s
    cdef double[::1] _t2_zero_body
    cdef double[::1] _t2_zero
    cdef double[::1] _out
    cdef double[::1] _b747_terms, _b747_values, _zero_terms

    @cython.locals(a_deg=double, b_deg=double, ff=double, fb=double, ca=double, sa=double, flags=int,
                   b_flags=int, t2=T2Model, t2s="double[::1]", use_b747=bint,
                   out="double[::1]", zero="double[::1]", z_body="double[::1]", t2_body="double[::1]",
                   j=Py_ssize_t, k_clp=double, p_hat_osc=double, q_hat_osc=double, st=StateValues,
                   bterm="double[::1]", v="double[::1]")
    cpdef int _evaluate_flat(self, object state)
    @cython.locals(dn=double, up=double, fit_dn=double, fit_cm=double, fit_cl=double, switch=KeptLookup,
                   fits=KeptLookup, fit_up=KeptLookup, stall_dn=KeptLookup, stall_up=KeptLookup,
                   alpha_1d=KeptLookup, b0=KeptLookup, lk=KeptLookup, a1="double[::1]", alpha_stall=double, cl_max=double, slope_t2_cy=double, slope_t2_cl=double,
                   slope_t2_cn=double, k_clb=double, k_cnb=double, asym=double, t2_b0_cd=double,
                   b_cl=double, b_cd=double, b_cm=double, d_cd_b747=double, d_cm_b747=double, cl0=double,
                   x=double, d_cl_t2=double, o=Py_ssize_t, d_cd_t2=double, d_cm_t2=double, raw_cy=double,
                   raw_cl=double, raw_cn=double, t2_cy=double, t2_cl=double, t2_cn=double, cy=double,
                   cl=double, cn=double)
    cdef void _basic(self, double[::1] out, double ff, double fb, double a_deg, double ca, double sa,
                     double[::1] t2s, double[::1] bterm, double[::1] v, double gear)
    @cython.locals(b_flags=int, flags=int, t2_b=list, a1d=KeptLookup, slope_t2_cy=double, slope_t2_cl=double,
                   slope_t2_cn=double, asym=double, t2s="double[::1]", body="double[::1]",
                   out="double[::1]", j=Py_ssize_t, o=Py_ssize_t, bterm="double[::1]", v="double[::1]")
    cpdef int _b747_regime(self, StateValues st, double a_deg, double ca, double sa)
    cdef void _with_cg_term(self, double[::1] out)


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

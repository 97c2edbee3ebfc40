# Cython declarations augmenting dynamic.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them): EnhancedDynamic as an extension type with C fields (its lookups' kept
# forms typed, the shared pre-lookups called at C level), the B-747 value-buffer slots as C integers
# and the damping terms read from the buffer as a typed memoryview.

cimport cython
# math.cos, math.sin and the rest are the C library's functions (the ones Python's math calls)
from libc cimport math

from . cimport pseudo_codes
from .state cimport StateValues, to_stability_rows
from .tables cimport KeptLookup, PreLookup, PreLookups, locate_group

cdef Py_ssize_t _S_dCLalphadot, _S_dCLqdot_0, _S_dCLqdot_1, _S_Cyp_0, _S_Cyp_1, _S_Cyp_2, _S_Cyp_3
cdef Py_ssize_t _S_Cyr_0, _S_Cyr_1, _S_Clp_0, _S_Clp_1, _S_Clr, _S_dClraeroelastic, _S_dCmrateaoa_0
cdef Py_ssize_t _S_dCmrateaoa_1, _S_Cmq, _S_Cnb_rate_0, _S_Cnb_rate_1, _S_Cnp_0, _S_Cnp_1, _S_Cnp_2
cdef Py_ssize_t _S_Cnp_3, _S_Cnp_4, _S_Cnp_5, _S_Cnr_0, _S_Cnr_1, _S_Cnr_2


cdef double _TAS_MIN, _TAS_MAX

@cython.locals(ca=double, sa=double, cb=double, sb=double, omega=double, case=int, p_osc=double,
               r_osc=double, cacb=double, omega_a=double, r_a=double, sacb=double, omega_b=double,
               p_b=double, q_osc=double)
cpdef (double, double, double, double, int) kalviste_parts(double p, double q, double r, double alpha,
                                                           double beta) noexcept
@cython.locals(half_b=double)
cpdef (double, double, double, double) nondimensional_parts(double omega, double p_osc, double q_osc,
                                                            double r_osc, double V, double span,
                                                            double chord) noexcept


cdef class EnhancedDynamic:
    cdef public bint roll, pitch_fo_hold
    cdef public PreLookups _pl
    cdef public dict shape, b747_q
    cdef public tuple _shape_rate_pls
    cdef public list _q_ref
    cdef public object _t2_q, _t2_q_raw, _t2_p
    cdef public double _clq_cg, _q_lift_ref, _q_pitch_ref
    cdef public KeptLookup _shape_q, _shape_p, _shape_r, _t2_q_kept, _t2_q_raw_kept, _t2_p_kept
    cdef public KeptLookup _clq_kept, _cmq_kept
    cdef double[::1] _body, _t2_row, _b747_row
    cdef public list _rho_alt_pls, _q_hat_osc_pls, _alpha_q_pls, _p_hat_osc_pls, _q_hat_s_pls, _p_hat_s_pls
    cdef public list _r_hat_s_pls

    @cython.locals(pl=PreLookup)
    cpdef bint rate_beyond_shapes(self)
    @cython.locals(clq_b=double, cmq_b=double, t2="double[::1]", b747="double[::1]", j=Py_ssize_t)
    cpdef void term_into(self, double[::1] out, Py_ssize_t o, double ff, StateValues st, double a_deg,
                         double ca, double sa, double[::1] v, double[::1] t2_flat, Py_ssize_t t2_at, double p_hat_osc,
                         double q_hat_osc, double k_clp) except *
    cpdef tuple b747_pitch_derivatives(self, StateValues state)
    @cython.locals(q_raw="double[::1]", q_used="double[::1]", k_lift=double, k_pitch=double,
                   body="double[::1]", fo_p="double[::1]", j=Py_ssize_t)
    cpdef void t2_term_into(self, double[::1] out, double[::1] t2_flat, Py_ssize_t t2_at, double a_deg,
                            double ca, double sa, double clq_b, double cmq_b, double p_hat_osc,
                            double q_hat_osc, double k_clp) except *
    @cython.locals(v_tas=double, ci2v=double, bi2v=double, q_hat=double, p_s=double, r_s=double,
                   p_hat=double, r_hat=double, lk=KeptLookup, s_q="double[::1]",
                   s_p="double[::1]", s_r="double[::1]")
    cpdef void b747_term_into(self, double[::1] out, Py_ssize_t o, double[::1] v, StateValues st,
                              double ca, double sa) except *


cdef tuple _b747_pitch_of_values(double[::1] v)

@cython.locals(clq=double, cyp=double, cyr=double, clp=double, clr=double, cnp=double, cnr=double)
cdef void _b747_damping_into(double[::1] out, Py_ssize_t o, double[::1] v, double ci2v, double bi2v,
                             double alpha_dot, double beta_dot, double[::1] s_q, double[::1] s_p,
                             double[::1] s_r) noexcept

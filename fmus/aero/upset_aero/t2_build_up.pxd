# Cython declarations augmenting t2_build_up.py when upset build compiles it (pure-Python mode: the
# .py runs unchanged without them): T2Model as an extension type with C fields (its pre-lookups typed,
# the key offsets C integers, the slab data typed views), the slab-row collection in typed methods and
# the term sums over the slab rows as a typed C loop.

cimport cython

from .dynamic cimport kalviste_parts, nondimensional_parts
from .state cimport StateValues, values_of
from .tables cimport PreLookup

cdef Py_ssize_t _ELEVATOR, _STABILIZER, _AILERON_LEFT, _AILERON_RIGHT, _SPOILER_LI, _SPOILER_LO
cdef Py_ssize_t _SPOILER_RI, _SPOILER_RO, _RUDDER_UPPER, _RUDDER_LOWER, _FLAPS_AT, _GEAR
cdef double _DEG, _FLAP_LO, _FLAP_HI


cdef class T2Model:
    cdef public StateValues _state_values
    cdef public object options, mapping, flap_derivatives, _surfaces, _b, _basic_lookup
    cdef public double _wi, _wo, _span, _chord, _omega, _p_osc, _q_osc, _r_osc, p_hat_osc, q_hat_osc
    cdef public int _case
    cdef public tuple _panels
    cdef double[::1] _surface_buf
    cdef public object t_basic, t_ele, t_ail, t_rud, t_spo, t_gear, t_p, t_q, t_r, t_w
    cdef public object t_main, t_mirror, t_dyn, flat, _dyn_alpha_range
    cdef public PreLookup pl_alpha, pl_beta, pl_beta_mirror, pl_stab, pl_elev, pl_elev_zero, pl_ail
    cdef public PreLookup pl_rud, pl_spo, pl_gear, pl_phat, pl_qhat, pl_rhat, pl_what, pl_beta_w
    cdef public PreLookup pl_alpha_dyn
    cdef public int flags
    cdef public Py_ssize_t _n_keys
    cdef public tuple _k_ele_seg
    cdef public Py_ssize_t _elev_zero, _n_main, _n_mirror, _n_dyn, _n_rows, _stride_main_alpha
    cdef public Py_ssize_t _stride_mirror_alpha, _stride_elev, _stride_beta_w
    cdef public Py_ssize_t _k_basic, _k_ele0, _k_ele_all, _k_ail, _kx_ail, _k_spo_in, _k_spo_out
    cdef public Py_ssize_t _kx_spo_in, _kx_spo_out, _k_rud_ul, _kx_rud_ul, _k_rud_u, _kx_rud_u
    cdef public Py_ssize_t _k_rud_l, _kx_rud_l, _k_gear, _k_dyn_p, _k_dyn_q, _k_dyn_r, _k_dyn_w
    cdef double[::1] _flat
    cdef double[::1] _main_data
    cdef double[::1] _mirror_data
    cdef double[::1] _dyn_data
    cdef double[::1] _flap_derivatives
    cdef int[::1] _key_buf
    cdef double[::1] _wt_buf

    @cython.locals(li=tuple, lo=tuple, ri=tuple, ro=tuple, st=StateValues)
    cpdef int evaluate_flat(self, object state) except? -1
    cpdef int build_up(self, double alpha, double beta, double V, double p, double q, double r,
                       object s) except? -1
    @cython.locals(a_deg=double, b_deg=double, flags=int, keys="int[::1]", wts="double[::1]", n=Py_ssize_t,
                   pl_stab=PreLookup, pl_ail=PreLookup, pl_spo=PreLookup, pw=PreLookup, pbw=PreLookup,
                   out_of_range=bint, si=Py_ssize_t, sf=double, j=Py_ssize_t, k=Py_ssize_t, e=Py_ssize_t,
                   d=double, w_hat=double, p_hat=double, q_hat=double, r_hat=double, dyn_out=bint,
                   nbw=Py_ssize_t, wf=double, bf=double, lo=double, hi=double, flat="double[::1]",
                   fd="double[::1]", f0=double, f1=double, f2=double, f3=double, omega=double,
                   p_osc=double, q_osc=double, r_osc=double, case=int)
    cdef int _build_up(self, double alpha, double beta, double V, double p, double q, double r,
                       double[::1] s) except? -1
    cdef bint _add_rudder(self, double d, Py_ssize_t k, Py_ssize_t kx) except? -1
    @cython.locals(i=Py_ssize_t, f=double, n=Py_ssize_t, keys="int[::1]", wts="double[::1]")
    cdef bint _add_pair(self, PreLookup pl, double d, Py_ssize_t k)
    @cython.locals(pl_elev=PreLookup, ne=Py_ssize_t, ei=Py_ssize_t, ef=double, row0=Py_ssize_t,
                   row1=Py_ssize_t, e_zero=Py_ssize_t, g0=double, g1=double, n=Py_ssize_t, keys="int[::1]",
                   wts="double[::1]")
    cdef bint _add_elevator(self, Py_ssize_t k, double d, Py_ssize_t si, double sf)
    @cython.locals(pa=PreLookup, pb=PreLookup, flags=int)
    cpdef int _locate_alpha_beta(self, double alpha_deg, double beta_deg)
    @cython.locals(j=Py_ssize_t, flat="double[::1]")
    cpdef void zero_sideslip_flat(self, double[::1] out)
    @cython.locals(pa=PreLookup, pb=PreLookup, pbm=PreLookup, pu=PreLookup, ma=Py_ssize_t, xa=Py_ssize_t,
                   n_main=Py_ssize_t, n_mirror=Py_ssize_t, n_dyn=Py_ssize_t, main_cell=Py_ssize_t,
                   mirror_cell=Py_ssize_t)
    cdef void _sum(self, bint dynamic, double[::1] out)


@cython.locals(elevator=double, rudder=double, flaps=double, j=Py_ssize_t, spo=object)
cpdef void map_into(double[::1] buf, StateValues state, double wi, double wo, tuple left_inboard,
                    tuple left_outboard, tuple right_inboard, tuple right_outboard) except *
@cython.locals(j=Py_ssize_t)
cpdef void surfaces_into(double[::1] buf, object s) except *
@cython.locals(total=double, i=Py_ssize_t)
cdef double _mean_panels(object spoilers, tuple panels) except? -1.0


@cython.locals(i=Py_ssize_t, k=Py_ssize_t, j=Py_ssize_t, key=Py_ssize_t, term=Py_ssize_t, row=Py_ssize_t,
               o=Py_ssize_t, c=Py_ssize_t, w=double, ga=double, gu=double, w00=double, w01=double,
               w10=double, w11=double, x00=double, x01=double, x10=double, x11=double)
cdef void _sum_terms(double[::1] out, int[::1] keys, double[::1] wts, Py_ssize_t n_keys, Py_ssize_t n,
                     Py_ssize_t n_main,
                     Py_ssize_t end_mirror, bint dynamic,
                     double[::1] main, Py_ssize_t main_cell, Py_ssize_t main_alpha, Py_ssize_t main_beta,
                     double fa, double fb,
                     double[::1] mirror, Py_ssize_t mirror_cell, Py_ssize_t mirror_alpha,
                     Py_ssize_t mirror_beta, double fbm,
                     double[::1] dyn, Py_ssize_t dyn_cell, Py_ssize_t dyn_alpha, double fu)

# Cython declarations augmenting b747_build_up.py when upset build compiles it (pure-Python mode: the
# .py runs unchanged without them). The slot numbers and constants become C ints and doubles, and the
# evaluation reads the TablePlan's buffers as typed memoryviews, so the equations are C arithmetic.

cimport cython
# math.cos, math.sin and the rest are the C library's functions (the ones Python's math calls)
from libc cimport math

from .state cimport StateValues, values_of
from .tables cimport TablePlan

cdef int S_CLalpha_0, S_CLalpha_1, S_CLalpha_2, S_CLalpha_3, S_dCLae_1, S_dCLae_3, S_dCLalphaae_1
cdef int S_dCLalphaae_3, S_dCLalphadot, S_dCLqdot_0, S_dCLqdot_1, S_dCLnz_1, S_dCLnz_3, S_k_stab
cdef int S_dCL_stabilizer, S_CLde_inboard, S_CLde_outboard, S_Cmde_inboard, S_Cmde_outboard, S_dCLge
cdef int S_dCLgear_0, S_dCLgear_1, S_dCLspoilers_12, S_KBge, S_KAge, S_FspoilersGE, S_kCD, S_CD0, S_CDmach
cdef int S_dCDbeta, S_dCD_stabilizer, S_dCDgear_0, S_dCDgear_1, S_dCDge, S_dCDrudder, S_dCDsp_0, S_dCDsp_1
cdef int S_FD, S_FyB, S_dCybsideslip, S_dCybaeroelastic, S_Cyp_0, S_Cyp_1, S_Cyp_2, S_Cyp_3, S_Cyr_0
cdef int S_Cyr_1, S_CyRu, S_CyRl, S_CyRuaeroelastic, S_CyRlaeroelastic, S_Fbeta, S_Clb_1, S_Clb_3, S_Clb_4
cdef int S_Clb_5, S_Clp_0, S_Clp_1, S_Clr, S_dClraeroelastic, S_ClspM, S_dClsp1, S_dClsp2
cdef int S_Clinboardeffect, S_dClinboardaeroelastic, S_dCl_rera_inboard_aeroelastic, S_dClRu, S_dClRl
cdef int S_dClRu_aeroelastic, S_dClRl_aeroelastic, S_Cmalpha, S_dCmsideslip, S_dCm_aeroelasticity_1
cdef int S_dCm_aeroelasticity_3, S_dCm_alphaae_1, S_dCm_alphaae_3, S_dCmrateaoa_0, S_dCmrateaoa_1, S_Cmq
cdef int S_dCmdnz_1, S_dCmdnz_3, S_dCm_stabilizer_0, S_dCm_stabilizer_1, S_dCmgear_0, S_dCmgear_1, S_dCmge
cdef int S_Fnbeta, S_Cnb_alpha, S_Cnb_aeroelastic, S_Cnb_rate_0, S_Cnb_rate_1, S_Cnp_0, S_Cnp_1, S_Cnp_2
cdef int S_Cnp_3, S_Cnp_4, S_Cnp_5, S_Cnr_0, S_Cnr_1, S_Cnr_2, S_CnspM, S_FCnspoilersGE, S_dCnsp1, S_dCnsp2
cdef int S_CnRu, S_CnRl, S_CnRuaeroelastic, S_CnRlaeroelastic, S_dCLspoilers_0, S_dCLspoilers_1
cdef int S_dCLspoilers_2, S_dCLspoilers_3, S_dCLspoilers_4, S_dCLspoilers_5, S_dCLspoilers_6
cdef int S_dCLspoilers_7, S_dCLspoilers_8, S_dCLspoilers_9, S_dCLspoilers_10, S_dCLspoilers_11, S_dCnsp_0
cdef int S_dCnsp_1, S_dCnsp_2, S_dCnsp_3, S_dCnsp_4, S_dCnsp_7, S_dCnsp_8, S_dCnsp_9, S_dCnsp_10
cdef int S_dCnsp_11, S_dCLsp45_0, S_dCLsp45_1, S_dCLsp45_2, S_dCLsp_aeroelastic_0, S_dCLsp_aeroelastic_1
cdef int S_dCLsp_aeroelastic_2, S_KdAI_left, S_KdAI_right, S_dCloutboardailerons_1_left
cdef int S_dCloutboardailerons_0_right, V_alpha_wing_deg, V_beta_deg, V_flaps_deg, V_mach
cdef int V_density_altitude_ft, V_ve_kts, V_cg_percent_mac, V_h_gear_ft, V_rudder_deg, V_CL_star
cdef int V_aileron_left_inboard_deg, V_aileron_right_inboard_deg, V_aileron_left_outboard_deg
cdef int V_aileron_right_outboard_deg, V_spoiler_1_deg, V_spoiler_2_deg, V_spoiler_3_deg, V_spoiler_4_deg
cdef int V_spoiler_5_deg, V_spoiler_6_deg, V_spoiler_7_deg, V_spoiler_8_deg, V_spoiler_9_deg
cdef int V_spoiler_10_deg, V_spoiler_11_deg, V_spoiler_12_deg
cdef int _BASIC, _AEROELASTIC, _CG, _DYNAMIC, _NZ, _STABILIZER, _ELEVATOR, _AILERON, _SPOILER, _RUDDER
cdef int _GEAR, _GROUND_EFFECT, _N_TERMS, EARLY, LATE, _ALPHA_LOW, _ALPHA_HIGH, _BETA, _MACH, _ALTITUDE
cdef int _FLAPS, _CONTROL
cdef double _DEG, _FT, _KNOT, _RHO_SL, _CBAR, _SPAN, _CG_REF, _GEAR_BELOW_CG_FT, _RUDDER_FULL_DEG
cdef double _GROUP_SHARE, _SPOILER_CD_FULL, _ALPHA_MIN, _ALPHA_MAX, _BETA_MAX, _MACH_MAX, _H_MIN, _H_MAX
cdef double _FLAPS_MIN, _FLAPS_MAX, _ELEVATOR_MIN, _ELEVATOR_MAX, _STABILIZER_MIN, _STABILIZER_MAX
cdef double _RUDDER_MIN, _RUDDER_MAX, _INBOARD_MIN, _INBOARD_MAX, _OUTBOARD_MIN, _OUTBOARD_MAX
cdef double[::1] _SPOILER_MAX
cdef double[::1] _ZERO_TERMS
cdef double[::1] _CN_DA_FLAPS
cdef double[::1] _CN_DA

@cython.locals(rho_11km=double, h=double)
cpdef double density_altitude_ft(double rho)

@cython.locals(n=int, j=int, slope=double)
cdef double _interp(double x, double[::1] xs, double[::1] ys)

@cython.final
cdef class _Buffers:
    cdef public double[::1] terms
    cdef public double[::1] spoilers_deg


cdef class B747Original:
    cdef public object policy, metadata, source_tables, graphs, side_values, variables
    cdef public bint _extrapolate
    cdef public double rudder_drag_scale, cg_frac_mac, alpha_offset_deg
    cdef public list _groups, _group_keys
    cdef public dict _values
    cdef public TablePlan _plan
    cdef public _Buffers _buffers
    cdef public StateValues _state_values
    cpdef int evaluate_buffers(self, object state) except? -1

@cython.locals(r=int, t="double[::1]")
cdef list _term_rows(_Buffers b)

@cython.locals(c=int, r=int, acc=double, t="double[::1]")
cdef list _total(_Buffers b)

@cython.locals(c=int, t="double[::1]")
cdef list _breakdown_rows(_Buffers b)

@cython.locals(c=int, r=int, acc=double, t="double[::1]")
cdef void _breakdown_into(_Buffers b, double[::1] out, double[::1] total)

@cython.locals(t="double[::1]", sp="double[::1]", alpha=double, v_tas=double, rho=double, mach=double, gear=double, spoilers=tuple,
               alpha_w=double, beta_deg=double, flaps_deg=double, rho_alt=double, left_in=double,
               right_in=double, left_out=double, right_out=double, x="double[::1]", v="double[::1]",
               any_spoiler=bint, i=int, s=double, alpha_m=double, beta_m=double, ci2v=double, bi2v=double,
               ca=double, sa=double, p_s=double, r_s=double, q=double, nz=double, alpha_dot=double,
               stab_deg=double, elev_deg=double, dn=double, up=double, k_rudder=double, ge_kb=double,
               ge_ka=double, f_cl_sp_ge=double, dcg=double, cl_star=double, k_flap=double, f_cy_ge=double,
               cy_beta_per_deg=double, cy_rudder=double, f_beta_ge=double, cl_beta_per_deg=double,
               f_cn_ge=double, arm_lat=double, cl_total=double)
cdef int _evaluate(TablePlan plan, _Buffers b, StateValues st, double alpha_offset_deg,
                   double cg_frac_mac, double rudder_drag_scale, bint extrapolate) except? -1

@cython.locals(tip=double, mid=double, single=double, ground=double, t0=int)
cdef double _spoiler_lift(double[::1] v) noexcept

@cython.locals(ground=double, fd_kb=double, total=double, cd=double, frac=double, i=int, m=double)
cdef double _spoiler_drag(double[::1] v, double[::1] sp_deg, bint any_spoiler, double alpha_w) noexcept

@cython.locals(single=double, group=double, total=double, i=int, side=double)
cdef double _spoiler_roll(double[::1] v, double[::1] sp_deg, bint any_spoiler) noexcept

@cython.locals(single=double, group=double, total=double, k=int, side=double)
cdef double _spoiler_yaw(double[::1] v) noexcept

@cython.locals(inboard=double, outboard=double)
cdef double _aileron_roll(double[::1] v) noexcept

cdef bint _outside(double x_deg, double lo, double hi) noexcept

@cython.locals(f=int, i=int)
cdef int _flags(StateValues st, double alpha_w, double beta_deg, double rho_alt, double[::1] sp_deg) except? -1

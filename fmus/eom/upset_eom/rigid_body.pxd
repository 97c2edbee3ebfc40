# Cython declarations augmenting rigid_body.py when upset build compiles it (pure-Python mode: the
# .py runs unchanged without them). RigidBodyEom becomes an extension type whose state, held inputs
# and inertia constants are C doubles; the RK4 step and the output set are C float math (the C
# library's sqrt, atan2, asin: the functions Python's math module calls).

cimport cython
from libc cimport math  # math.sqrt, atan2, asin, isfinite of the .py: the C library's


cdef class RigidBodyEom:
    cdef public object mass_properties
    cdef public object inertia_constants
    cdef public dict values
    cdef public object outputs
    cdef public double gravity
    cdef public double time
    cdef public int substeps
    cdef double _c1, _c2, _c3, _c4, _c5, _c6, _c7, _c8, _c9, _c10, _c11
    cdef double _inv_mass
    cdef double _rx, _ry, _rz
    cdef double _fx, _fy, _fz, _L, _M, _N
    cdef double _wn, _we, _wd
    cdef double _n, _e, _d, _ug, _vg, _wg, _q0, _q1, _q2, _q3, _p, _q, _r

    @cython.locals(g=double, m0=double, m1=double, m2=double, m3=double, m4=double, m5=double,
                   m6=double, m7=double, m8=double)
    cdef (double, double, double, double, double, double, double, double, double, double, double, double, double) _rates(self, double u, double v, double w, double q0, double q1, double q2, double q3, double p, double q, double r, double ax, double ay, double az, double L, double M, double N)

    cpdef step_from(self, double time, double dt, dict inputs)

    @cython.locals(inv_m=double, ax=double, ay=double, az=double, h=double, half=double, sixth=double,
                   n=double, e=double, d=double, ug=double, vg=double, wg=double,
                   q0=double, q1=double, q2=double, q3=double, p=double, q=double, r=double,
                   inv_norm=double, _substep=int,
                   a0=double, a1=double, a2=double, a3=double, a4=double, a5=double, a6=double,
                   a7=double, a8=double, a9=double, a10=double, a11=double, a12=double,
                   b0=double, b1=double, b2=double, b3=double, b4=double, b5=double, b6=double,
                   b7=double, b8=double, b9=double, b10=double, b11=double, b12=double,
                   c0=double, c1=double, c2=double, c3=double, c4=double, c5=double, c6=double,
                   c7=double, c8=double, c9=double, c10=double, c11=double, c12=double,
                   d0=double, d1=double, d2=double, d3=double, d4=double, d5=double, d6=double,
                   d7=double, d8=double, d9=double, d10=double, d11=double, d12=double)
    cpdef advance(self, double dt, double fx, double fy, double fz, double L, double M, double N,
                  double wn, double we, double wd)

    @cython.locals(ug=double, vg=double, wg=double, q0=double, q1=double, q2=double, q3=double,
                   p=double, q=double, r=double, inv_m=double, ax=double, ay=double, az=double,
                   vn=double, ve=double, vd=double, udot_g=double, vdot_g=double, wdot_g=double,
                   _q0_dot=double, _q1_dot=double, _q2_dot=double, _q3_dot=double,
                   p_dot=double, q_dot=double, r_dot=double, wn=double, we=double, wd=double,
                   wx=double, wy=double, wz=double, u=double, v=double, w=double,
                   udot=double, vdot=double, wdot=double, uw2=double, V=double, alpha=double,
                   beta=double, V_dot=double, alpha_dot=double, uw=double, beta_dot=double,
                   phi=double, theta=double, psi=double, g=double, rx=double, ry=double, rz=double,
                   wxr_x=double, wxr_y=double, wxr_z=double, o=dict)
    cdef _update_outputs(self)

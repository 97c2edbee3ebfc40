# Cython declarations augmenting washout.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them). MotionDriveAlgorithm becomes an extension type: the step's state,
# gains and pose are C doubles, its filters typed DiscreteChain objects, and the step calls them,
# the inverse kinematics and the soft limiter as C functions.

cimport cython
# math.sin etc. are the C library's functions (the same ones Python's math calls)
from libc cimport math

from upset_mda.filters cimport DiscreteChain
from upset_mda.hexapod cimport Hexapod
from upset_mda.limiter cimport soft_limit


cdef class MotionDriveAlgorithm:
    cdef public object params
    cdef public Hexapod hexapod
    cdef public object filters
    cdef public double _fg0, _fg1, _fg2, _wg0, _wg1, _wg2, _fl0, _fl1, _fl2, _wl0, _wl1, _wl2
    cdef public double _knee, _tilt_rate, _tilt_max, _tilt_gain, _brake, _ox, _oy, _oz
    cdef public bint _body_frame, _anti_windup
    cdef public double _h
    cdef public list _chains, _trans, _rot, _tilt_lp, _bf_force, _bf_rate
    cdef public dict _matrix_cache
    cdef public DiscreteChain _tx, _ty, _tz, _rx, _ry, _rz, _lpx, _lpy, _bfx, _bfy, _bfz, _bpx, _bpy, _bpz
    cdef public int _rot_k
    cdef public double tilt_roll, tilt_pitch, roll_hp, pitch_hp, limit_scale, time
    cdef public int limiting_active
    cdef public list legs, _prev_legs
    cdef public double _x, _y, _z, _phi, _theta, _psi
    cdef public double _hx, _hy, _hz, _hphi, _htheta, _hpsi
    cdef public double _r0, _r1, _r2, _r3, _r4, _r5, _r6, _r7, _r8
    cdef public double _headx, _heady, _headz, _h1x, _h1y, _h1z, _h2x, _h2y, _h2z
    cdef public double _pphi, _ptheta, _ppsi
    cdef public double _ffx, _ffy, _ffz, _fwp, _fwq, _fwr
    cdef public double _fsx, _fsy, _fsz, _wsp, _wsq, _wsr, _roll_target, _pitch_target

    @cython.locals(sf=double, cf=double, st=double, ct=double, sp=double, cp=double)
    cdef void _set_rotation(self, double phi, double theta, double psi)
    @cython.locals(ox=double, oy=double, oz=double)
    cdef void _head_position(self)
    @cython.locals(g=double)
    cdef _scale_inputs(self, double fx, double fy, double fz, double p, double q, double r)
    @cython.locals(g=double, smax=double, pitch=double)
    cdef _aim_tilt(self, double lpx, double lpy)
    @cython.locals(e_lim=double, brake2=double, prev_legs=list, i=Py_ssize_t, e=double, ae=double, v=double)
    cpdef bint _feasible(self, list legs, double h, bint use_braking)
    @cython.locals(g=double, fsx=double, fsy=double, wp=double, wq=double, wr=double, dx=double, dy=double,
                   dz=double, ax=double, ay=double, az=double, sx=double, sy=double, sz=double,
                   sphi=double, sthe=double, sf=double, cf=double, ct=double, tt=double, phid=double,
                   thed=double, psid=double, k=int, b_phi=double, b_the=double, b_psi=double, gain=double,
                   lpx=double, lpy=double, dmax=double, tilt_pitch=double, tilt_roll=double, legs=list)
    cpdef step(self, double h, double fx, double fy, double fz, double p, double q, double r,
               double phi_a=*, double theta_a=*, double psi_a=*)
    cdef void _commit(self, double x, double y, double z, double phi, double theta, double psi,
                      double tilt_roll, double tilt_pitch, double scale, int active, list legs)
    @cython.locals(phi=double, theta=double, psi=double, g=double, inv_h2=double, ax=double, ay=double,
                   az=double, phi_dot=double, theta_dot=double, psi_dot=double, sf=double, cf=double,
                   st=double, ct=double)
    cdef void _felt(self, double h)
    @cython.locals(legs=list)
    cpdef tuple outputs(self)
    @cython.locals(names=tuple, values=tuple, i=Py_ssize_t)
    cpdef write_outputs(self, dict target)


cdef double _clip(double x, double limit)
cdef double _highpass(DiscreteChain chain, double u)

# Cython declarations augmenting engines.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them). PropulsionModel becomes an extension type; the spool lag and the
# forces and moments of a step are C float math (the C library's exp, cos, sin: the functions
# Python's math module calls).

cimport cython
from libc cimport math  # math.exp, cos, sin of the .py: the C library's


cdef class PropulsionModel:
    cdef public object parameters
    cdef public object _positions
    cdef public tuple _position_floats
    cdef public double _full_throttle_sls
    cdef public list spool

    @cython.locals(idle=double)
    cpdef list _commands(self, object throttles, double time)

    @cython.locals(command=list, up=double, down=double, spool=list)
    cpdef step(self, double time, double dt, object throttles)

    cpdef step_from(self, double time, double dt, dict values)

    @cython.locals(thrust=list, forces=tuple)
    cpdef write_outputs(self, dict values)

    @cython.locals(lapse=double, available=double, ex=double, ey=double, ez=double,
                   fx=double, fy=double, fz=double, mx=double, my=double, mz=double, i=Py_ssize_t,
                   x=double, y=double, z=double, t=double, gx=double, gy=double, gz=double)
    cpdef tuple output_values(self, double V_tas, double rho, double speed_of_sound)


@cython.locals(tau=double)
cpdef double lag_update(double state, double command, double dt, double tau_up, double tau_down)

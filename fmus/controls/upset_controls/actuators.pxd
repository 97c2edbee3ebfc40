# Cython declarations augmenting actuators.py when upset build compiles it (pure-Python mode: the
# .py runs unchanged without them): the actuator kinematics are C functions of C doubles, called at
# C level by the compiled controls core (fcs.pxd cimports them).

cimport cython


@cython.locals(step=double, delta=double)
cpdef double rate_limited(double position, double command, double rate, double dt) noexcept

cpdef double clip(double value, (double, double) limits) noexcept

@cython.locals(remaining=double, upward=bint, k=Py_ssize_t, target=double, needed=double)
cpdef double flap_traverse(double position, double command, double dt, double[::1] positions,
                           double[::1] rates) except? -1.0

@cython.locals(low=Py_ssize_t, high=Py_ssize_t, middle=Py_ssize_t)
cdef Py_ssize_t _bisect(double[::1] values, double value, bint right) except? -1

# Cython declarations augmenting actuators.py when upset build compiles it (pure-Python mode: the
# .py runs unchanged without them): the actuator kinematics are C functions of C doubles, called at
# C level by the compiled controls core (fcs.pxd cimports them).

cimport cython


@cython.locals(step=double, delta=double)
cpdef double rate_limited(double position, double command, double rate, double dt) noexcept

cpdef double clip(double value, (double, double) limits) noexcept

@cython.locals(remaining=double, upward=bint, k=Py_ssize_t, target=double, needed=double)
cpdef double flap_traverse(double position, double command, double dt, positions, rates) except? -1.0

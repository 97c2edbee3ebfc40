# Cython declarations augmenting limiter.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them): the soft limiter as a C function of C doubles.

cimport cython


@cython.locals(ax=double, x1=double, span=double, u=double, y=double)
cpdef double soft_limit(double x, double limit, double knee)

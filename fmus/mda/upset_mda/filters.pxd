# Cython declarations augmenting filters.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them). DiscreteChain becomes an extension type whose matrices and state are
# C doubles, so the washout step advances its filters without Python objects.

cimport cython

cdef class DiscreteChain:
    cdef public object continuous
    cdef public double h
    cdef public object phi
    cdef public object gamma
    cdef public tuple d
    cdef public int order
    cdef public double _p00, _p01, _p02, _p10, _p11, _p12, _p20, _p21, _p22
    cdef public double _g0, _g1, _g2
    cdef public double _d0, _d1, _d2
    cdef public double _z0, _z1, _z2
    cdef public double _y0, _y1, _y2
    @cython.locals(z0=double, z1=double, z2=double, order=int)
    cpdef advance(self, double u)
    cpdef double output(self, int k)
    cpdef double step_output(self, double u, int k)
    @cython.locals(acc=double)
    cpdef double highpass(self, double u)

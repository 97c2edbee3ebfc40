# Cython declarations augmenting hexapod.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them). Hexapod becomes an extension type; its inverse kinematics a typed
# loop over the joint coordinates in a C array.

cimport cython
# math.sin etc. are the C library's functions (the same ones Python's math calls)
from libc cimport math


cdef class Hexapod:
    cdef public object geometry
    cdef public object base
    cdef public object upper
    cdef public tuple _legs
    cdef double _joints[24]
    cdef public double h0
    cdef public double l_mid
    cdef public double e_lim
    @cython.locals(sf=double, cf=double, st=double, ct=double, sp=double, cp=double, r00=double,
                   r10=double, r20=double, r01=double, r11=double, r21=double, tz=double, l_mid=double,
                   joints="double *", out=list, i=Py_ssize_t, j=Py_ssize_t, px=double, py=double, bx=double,
                   by=double, dx=double, dy=double, dz=double)
    cpdef list extensions(self, double x, double y, double z, double phi, double theta, double psi)

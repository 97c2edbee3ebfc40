# Cython declarations augmenting isa.py when upset build compiles it (pure-Python mode: the .py runs
# unchanged without them): the ISA of one height as C functions of C doubles.

cimport cython
# math.exp and math.sqrt are the C library's functions (the same ones Python's math calls)
from libc cimport math


cpdef double geopotential_height(double geometric_height)
cpdef bint in_range(double geopotential)
@cython.locals(index=Py_ssize_t, i=Py_ssize_t, h_base=double, t_base=double, lapse=double, pressure=double,
               temperature=double, density=double)
cpdef tuple isa_values(double h, double temperature_offset)
@cython.locals(temperature=double)
cdef double _pressure_in_layer(double h, double h_base, double t_base, double lapse, double p_base)

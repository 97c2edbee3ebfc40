# Cython declarations augmenting script.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them). TimeTable becomes an extension type whose lookup is C float math,
# called at C level by the compiled pilot core (pilot.pxd cimports it).

cimport cython


cdef class TimeTable:
    cdef readonly tuple times
    cdef readonly tuple values
    cdef readonly double first_time, last_time, first_value, last_value

    @cython.locals(times=tuple, i=Py_ssize_t, later=double, earlier=double, low=double, high=double,
                   f=double)
    cpdef double at(self, double t)

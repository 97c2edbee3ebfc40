# Cython declarations augmenting tables.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them). PreLookup becomes an extension type with C fields.

cdef class PreLookup:
    cdef public object axis
    cdef public Py_ssize_t n
    cdef public list _bp
    cdef public Py_ssize_t _last
    cdef public double _first
    cdef public double _end
    cdef public Py_ssize_t index
    cdef public double fraction
    cdef public bint below
    cdef public bint above
    cdef public double value
    cpdef locate(self, double x)

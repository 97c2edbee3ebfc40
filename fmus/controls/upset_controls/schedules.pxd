# Cython declarations augmenting schedules.py when upset build compiles it (pure-Python mode: the
# .py runs unchanged without them): the spoiler schedule's lookups and interpolation are C calls
# with C locals.

cimport cython


@cython.locals(i=Py_ssize_t, first=double, last=double, low=double, high=double)
cpdef (Py_ssize_t, double) _interp_index(tuple breaks, double value)

@cython.locals(row=tuple, next_row=tuple, a=double, b=double, c=double, e=double, low=double,
               high=double)
cpdef double _table_at(tuple d, bint by_wheel, Py_ssize_t i, double fi, Py_ssize_t j, double fj)

@cython.locals(at_handle=list, at_wheel=list, values=list, deg=tuple, by_wheel=bint, h=Py_ssize_t,
               w=Py_ssize_t, i=Py_ssize_t, fi=double, j=Py_ssize_t, fj=double)
cpdef tuple _spoiler_values(list handles, list wheels, list plan, double handle_deg, double wheel_deg)

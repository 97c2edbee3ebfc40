# Cython declarations augmenting tables.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them). PreLookup, PreLookups, KeptLookup and TablePlan become extension types
# with C fields; KeptLookup's interpolation is a typed loop over its flat corner array, and TablePlan's run
# locates its axes and sums its tables' corners over C int/double arrays only.

cimport cython


cdef class PreLookup:
    cdef public object axis
    cdef public Py_ssize_t n
    cdef public list _bp
    cdef public double[::1] _bpv
    cdef public Py_ssize_t _last
    cdef public double _first
    cdef public double _end
    cdef public Py_ssize_t index
    cdef public double fraction
    cdef public bint below
    cdef public bint above
    cdef public double value
    @cython.locals(i=Py_ssize_t, lo=double, bp="double[::1]", lo_i=Py_ssize_t, hi_i=Py_ssize_t,
                   mid=Py_ssize_t)
    cpdef locate(self, double x)


cdef class PreLookups:
    cdef public dict _by_key
    cdef public dict _by_name
    @cython.locals(pl=PreLookup)
    cpdef void set(self, str name, double value)
    cpdef list group(self, str name)


@cython.locals(pl=PreLookup)
cpdef void locate_group(list group, double value)


cdef class KeptLookup:
    cdef public object table
    cdef public tuple pls
    cdef public PreLookup p0
    cdef public PreLookup p1
    cdef public PreLookup p2
    cdef public Py_ssize_t ndim
    cdef public Py_ssize_t n_out
    cdef public Py_ssize_t n_corners
    cdef public Py_ssize_t stride0
    cdef public Py_ssize_t stride1
    cdef public bint ext0
    cdef public bint ext1
    cdef public bint ext2
    cdef public double x0
    cdef public double x1
    cdef public double x2
    cdef public double[::1] corners
    cdef public list columns
    cdef public double[::1] weights
    cdef public list out
    cdef public double[::1] vals
    cdef public bint listed
    cdef public bint used
    cdef public tuple located_n
    cpdef list get(self)
    cpdef void update(self) except *
    @cython.locals(p0=PreLookup, x0=double, a=double, w="double[::1]")
    cdef void _get1(self) except *
    @cython.locals(p0=PreLookup, p1=PreLookup, x0=double, x1=double, a=double, b=double, ga=double,
                   gb=double, w="double[::1]")
    cdef void _get2(self) except *
    @cython.locals(p0=PreLookup, p1=PreLookup, p2=PreLookup, x0=double, x1=double, x2=double, a=double,
                   b=double, c=double, ga=double, gb=double, gc=double, gg=double, gf=double, fg=double,
                   ff=double, w="double[::1]")
    cdef void _get3(self) except *
    @cython.locals(n_out=Py_ssize_t, n_corners=Py_ssize_t, w="double[::1]", corners="double[::1]",
                   base=Py_ssize_t, j=Py_ssize_t, i=Py_ssize_t, k=Py_ssize_t, acc=double, vals="double[::1]")
    cdef void _combine(self, Py_ssize_t cell) except *


@cython.final
cdef class TablePlan:
    cdef public tuple variable_names
    cdef public Py_ssize_t n_values
    cdef public double[::1] variables
    cdef public double[::1] values
    cdef public list axis_names
    cdef public dict _axis_key
    cdef public list _bp
    cdef public list _ax
    cdef public list _groups
    cdef public list _corners
    cdef public int n_phases
    cdef public bint finished
    cdef public double[::1] bp
    cdef public int[::1] ax_start
    cdef public int[::1] ax_last
    cdef public int[::1] ax_var
    cdef public double[::1] ax_value
    cdef public int[::1] ax_index
    cdef public double[::1] ax_fraction
    cdef public int[::1] ax_outside
    cdef public int[::1] g_ndim
    cdef public int[::1] g_axis
    cdef public int[::1] g_ext
    cdef public int[::1] g_stride
    cdef public int[::1] g_corner0
    cdef public int[::1] g_nout
    cdef public int[::1] g_slot0
    cdef public int[::1] g_slots
    cdef public double[::1] g_last
    cdef public int[::1] g_count
    cdef public int[::1] _filled
    cdef public double[::1] corners
    cdef public double[::1] weights
    cdef public int[::1] ph_axis0
    cdef public int[::1] ph_group0
    cdef public int[::1] ph_axes
    cdef public int[::1] ph_groups
    cdef public list columns
    cdef public list _uncompiled_axes
    cdef public list _uncompiled_groups
    @cython.locals(k=int)
    cpdef run(self, int phase)
    @cython.locals(count="int[::1]", filled="int[::1]", values="double[::1]", g=int, j=int, slot0=int,
                   group_names=list)
    cpdef fill_dict(self, dict target, list names)
    @cython.locals(x=double, start=int, last=int, i=int, lo=int, hi=int, mid=int, lo_value=double)
    cdef void _locate(self, int a)
    @cython.locals(f=double)
    cdef double _held_fraction(self, int a, int extrapolate) noexcept
    @cython.locals(m3=int, ndim=int, a0=int, a1=int, a2=int, x0=double, x1=double, x2=double, a=double,
                   b=double, c=double, ga=double, gb=double, gc=double, gg=double, gf=double, fg=double,
                   ff=double, cell=int, last="double[::1]", w="double[::1]")
    cdef void _lookup(self, int g)
    @cython.locals(n_out=int, slot0=int, base=int, j=int, i=int, k=int, acc=double, slots="int[::1]",
                   values="double[::1]", w="double[::1]")
    cdef void _combine(self, int g, int cell, int n_corners)

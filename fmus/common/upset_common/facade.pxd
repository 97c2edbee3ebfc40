# Cython declarations augmenting facade.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them). The prepared get and set plans and the per-facade fast path become
# extension types with typed fields, and their loops over the values run in C: one dict access per
# value, a C comparison per checked bound, no intermediate tuple or list.

cimport cython

cdef bint _COMPILED
cdef int _OUTPUT, _INPUT, _PARAMETER

cdef extern from *:
    """
    /* The version of a dict, changed by CPython with every modification (PEP 509; a field of
       PyDictObject before 3.12). Elsewhere the fast path takes no output snapshot. */
    #if PY_VERSION_HEX < 0x030C0000
    #define UPSET_DICT_VERSIONED 1
    #define upset_dict_version(d) (((PyDictObject *)(d))->ma_version_tag)
    #else
    #define UPSET_DICT_VERSIONED 0
    #define upset_dict_version(d) 0
    #endif
    """
    const bint _DICT_VERSIONED "UPSET_DICT_VERSIONED"
    unsigned long long _dict_version "upset_dict_version" (dict d)


cdef class _GetPlan:
    cdef public tuple names
    cdef public Py_ssize_t n
    cdef public object pick
    cdef public tuple held_at
    cdef public bint all_held
    @cython.locals(i=Py_ssize_t, out=list)
    cpdef list values(self, dict attributes, list held=*)
    @cython.locals(i=Py_ssize_t, out=list, position=Py_ssize_t)
    cpdef list held_values(self, dict attributes, list held)
    @cython.locals(i=Py_ssize_t)
    cpdef values_into(self, dict attributes, double[:] out, list held=*)
    @cython.locals(i=Py_ssize_t)
    cpdef copy_into(self, list values, double[:] out)
    @cython.locals(i=Py_ssize_t, out=list)
    cpdef list integers(self, dict attributes)
    @cython.locals(i=Py_ssize_t, out=list, item=object, value=double)
    cpdef list checked_values(self, dict attributes)
    @cython.locals(i=Py_ssize_t, value=double)
    cpdef Py_ssize_t first_not_finite(self, dict attributes) except? -2


cdef class _SetPlan:
    cdef public tuple names
    cdef public bytes kinds
    cdef public tuple lows
    cdef public tuple highs
    cdef public Py_ssize_t n
    cdef public Py_ssize_t parameters
    cdef public tuple checked
    cdef public tuple ranged
    @cython.locals(i=Py_ssize_t, item=object, value=double, low=double, high=double, position=Py_ssize_t)
    cpdef Py_ssize_t apply(self, dict attributes, list values) except? -2
    @cython.locals(i=Py_ssize_t, old=double, new=double)
    cpdef bint unchanged(self, dict attributes, list values) except -1


cdef class _FastPath:
    cdef public object slave
    cdef public dict attributes
    cdef public dict set_plans
    cdef public list last_set_vrs
    cdef public _SetPlan last_set
    cdef public dict real_getters
    cdef public list last_get_vrs
    cdef public _GetPlan last_get
    cdef public dict int_getters
    cdef public list last_int_vrs
    cdef public _GetPlan last_int
    cdef public _GetPlan output_check
    cdef public bint inputs_unchecked
    cdef public list snapshot
    cdef public unsigned long long snapshot_version
    cdef public unsigned long long checked_version
    cdef public list published
    cdef public list held
    cdef public dict held_index
    cdef public Py_ssize_t held_dict_len
    @cython.locals(published=list, check=_GetPlan)
    cpdef list take_published(self)
    @cython.locals(published=list, attributes=dict)
    cpdef refresh(self)
    @cython.locals(plan=_GetPlan, attributes=dict)
    cpdef _GetPlan real_plan(self, vrs)
    @cython.locals(snapshot=list)
    cpdef list fresh_snapshot(self, _GetPlan plan)

# Cython declarations augmenting turbulence.py when upset build compiles it (pure-Python mode: the
# .py runs unchanged without them). Turbulence becomes an extension type whose per-step path (advance,
# output) runs its fixed-order product loops on C doubles in typed memoryviews of its buffers;
# a cache miss stays Python and numpy. The module's header turns off negative-index wrapping (its buffer
# indices are never negative; bounds stay checked, so a Python object's negative index still works).

cimport cython


cdef class Turbulence:
    cdef public object settings
    cdef public object rng
    cdef object _cache, _systems, _noise_buffer
    cdef bint _active, _unit_current, _selected
    cdef double _onset_time, _wingspan, _roll_constant, _scale, _lateral, _last_height
    cdef double _length_u, _length_v, _length_w
    cdef Py_ssize_t _n, _noise_row, _noise_rows
    cdef long _key_u, _key_v, _key_w, _sel_d, _sel_u, _sel_v, _sel_w
    cdef double[::1] _x, _next, _unit, _factors, _noise, _phi, _S, _C
    cdef long[::1] _phi_j, _phi_r, _S_j, _S_r, _C_j, _C_r

    @cython.locals(values=(double, double, double, double, double, double), L_u=double, L_v=double, L_w=double, sigma_u=double, sigma_v=double,
                   sigma_w=double, k=double, lateral=double, factors=double[::1])
    cdef _set_height(self, double height)
    @cython.locals(start=double, span=double, k_d=long)
    cpdef advance(self, double time, double dt, double airspeed, double height)
    @cython.locals(n=Py_ssize_t, i=Py_ssize_t, k=Py_ssize_t, acc=double, noise_acc=double, phi=double[::1],
                   phi_j=long[::1], phi_r=long[::1], S=double[::1], S_j=long[::1], S_r=long[::1],
                   x=double[::1], noise=double[::1], result=double[::1])
    cdef _step_state(self, Py_ssize_t noise_offset)
    @cython.locals(i=Py_ssize_t, k=Py_ssize_t, acc=double, C=double[::1], C_j=long[::1], C_r=long[::1],
                   x=double[::1], unit=double[::1])
    cdef _update_unit(self)
    @cython.locals(f=double[::1], unit=double[::1])
    cpdef (double, double, double, double, double, double) output(self, double height, double airspeed)


cpdef long _grid_index(double value)
cpdef double _roll_gust_sigma(double sigma_w, double L_w, double wingspan, double constant)
@cython.locals(base=double, L_uv=double, sigma_uv=double)
cpdef (double, double, double, double, double, double) _low_altitude(double h_ft, double sigma_w)
@cython.locals(length=double)
cpdef (double, double, double, double, double, double) _high_altitude(int model, double sigma)
cpdef double poe_sigma(double h_ft, int intensity)
@cython.locals(last=Py_ssize_t, j=Py_ssize_t, upper=double, slope=double)
cpdef double _interp(double x, tuple xp, tuple fp)
@cython.locals(model=int, h_ft=double, f=double)
cpdef (double, double, double, double, double, double) turbulence_parameter_values(double height, object settings)
cpdef double _sigma_low(double sigma, int intensity)
cpdef double _sigma_high(double h_ft, double sigma, int intensity)
@cython.locals(L_u=double, L_v=double, L_w=double, k_u=long)
cpdef (long, long, long) _length_key((double, double, double, double, double, double) values)

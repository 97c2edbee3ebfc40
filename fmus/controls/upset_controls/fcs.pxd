# Cython declarations augmenting fcs.py when upset build compiles it (pure-Python mode: the .py runs
# unchanged without them). ControlsModel becomes an extension type; its step takes the inputs as C
# doubles and moves each surface with C float math.

cimport cython


cdef class ControlsModel:
    cdef public object tables
    cdef public object parameters
    cdef public dict position
    cdef public object _jam_targets
    cdef public int failure_active
    cdef public dict _rates
    cdef public tuple _flap_positions
    cdef public tuple _flap_rates
    cdef public list _command_rates
    cdef public list _command_lows
    cdef public list _command_highs
    cdef public double _flap_low
    cdef public double _flap_high

    @cython.locals(eas_kt=double, slope=double)
    cpdef double _trim_rate(self, double V_tas, double rho)

    cdef dict _update_failures(self, double time)

    cpdef step_from(self, double time, double dt, dict inputs)

    @cython.locals(pos=dict, jammed=dict, flaps=double, gear_command=double, gain=double,
                   left_in=double, left_out=double, right_in=double, right_out=double, spoilers=tuple,
                   rates=list, lows=list, highs=list, k=Py_ssize_t, last=Py_ssize_t)
    cpdef advance(self, double time, double dt, double column, double wheel, double pedal,
                  double stab_trim_cmd, double speedbrake_handle, double flap_lever, double gear_lever,
                  double V_tas, double rho)

    @cython.locals(stab=double)
    cdef _step_stabilizer(self, double dt, double stab_trim_cmd, double rate, dict jammed)


cdef bint _active(double start_time, double time)

@cython.locals(position=double, travel=double, delta=double)
cdef void _actuate(dict pos, str name, double command, double rate, double low, double high, double dt) except *

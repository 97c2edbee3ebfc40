# Cython declarations augmenting fcs.py when upset build compiles it (pure-Python mode: the .py runs
# unchanged without them). ControlsModel becomes an extension type: the parameters its step reads,
# the spoiler schedule's last lookup and the failure state are C fields; its step takes the inputs as
# C doubles, calls the gearings, the spoiler schedule and the actuators as C functions
# (schedules.pxd, actuators.pxd) and moves each surface with C float math.

cimport cython

from upset_controls.actuators cimport clip, flap_traverse, rate_limited
from upset_controls.schedules cimport SpoilerSchedule, aileron_command_values, elevator_command
from upset_controls.schedules cimport outboard_aileron_gain, rudder_command

cdef int FAILURE_JAM, FAILURE_RUDDER_HARDOVER, FAILURE_STAB_RUNAWAY
cdef Py_ssize_t N_SPOILERS
cdef double RHO_SL, KT_TO_MS, STAB_RATE_BREAK_LOW_KT, STAB_RATE_BREAK_HIGH_KT
cdef dict _NO_JAM


cdef class ControlsModel:
    cdef public object tables
    cdef public object parameters
    cdef public dict position
    cdef public object _jam_targets
    cdef public int failure_active
    cdef public dict _rates
    cdef double[::1] _flap_positions, _flap_rates
    cdef double[::1] _command_rates, _command_lows, _command_highs
    cdef public double _flap_low, _flap_high, _stab_low, _stab_high
    # the parameters the step reads
    cdef public double _gear_rate, _stab_trim_rate, _stab_trim_rate_high_speed, _outboard_aileron_unlock_flap
    cdef public bint _jam_configured
    cdef public double _jam_time, _rudder_hardover_time, _stab_runaway_time, _stab_runaway_end_time
    cdef public double _stab_runaway_rate, _stab_runaway_stop
    # the spoiler schedule
    cdef public SpoilerSchedule _spoiler_schedule
    cdef public double _handle_full_deg, _wheel_full_deg
    cdef public bint _spoilers_known
    cdef public double _last_handle, _last_wheel
    cdef double[::1] _spoiler_command

    @cython.locals(root_density_ratio=double, eas_kt=double, slope=double)
    cpdef double _trim_rate(self, double V_tas, double rho) except? -1.0

    cdef void _update_spoiler_commands(self, double speedbrake_handle, double wheel) except *

    cdef dict _update_failures(self, double time)

    cpdef step_from(self, double time, double dt, dict inputs)

    @cython.locals(pos=dict, jammed=dict, flaps=double, gear_command=double, gain=double,
                   left_in=double, left_out=double, right_in=double, right_out=double, spoilers=double[::1],
                   rates=double[::1], lows=double[::1], highs=double[::1], k=Py_ssize_t, last=Py_ssize_t)
    cpdef advance(self, double time, double dt, double column, double wheel, double pedal,
                  double stab_trim_cmd, double speedbrake_handle, double flap_lever, double gear_lever,
                  double V_tas, double rho)

    @cython.locals(stab=double)
    cdef _step_stabilizer(self, double dt, double stab_trim_cmd, double rate, dict jammed)


cdef bint _active(double start_time, double time) noexcept

@cython.locals(position=double, travel=double, delta=double)
cdef void _actuate(dict pos, str name, double command, double rate, double low, double high, double dt) except *

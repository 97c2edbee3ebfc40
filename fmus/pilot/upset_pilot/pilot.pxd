# Cython declarations augmenting pilot.py when upset build compiles it (pure-Python mode: the .py runs
# unchanged without them). Controls and PilotCore become extension types: the controls, the held
# instrument reading, the settings the step reads and the pilot's state are C doubles, ints and
# bints, the phases C ints, and the step calls the control laws, the recognition and the script's
# time tables as C functions (laws.pxd, recognition.pxd, script.pxd). math.cos, sin and isnan are
# the C library's functions (the ones Python's math calls).

cimport cython
from libc cimport math

from upset_pilot.laws cimport PiLoop, bounded_rate, clamp, flight_path_rate, pitch_rate, roll_rate
from upset_pilot.laws cimport throttle_for_speed
from upset_pilot.recognition cimport classify, equivalent_airspeed
from upset_pilot.script cimport TimeTable

cdef int _SCRIPT, _MONITOR, _REACTING, _STALL_UNLOAD, _NOSE_HIGH_UNLOAD, _ROLL_TO_LEVEL
cdef int _WINDSHEAR_ESCAPE, _PULL_OUT, _STABILISED
cdef int _NO_UPSET, _STALL, _WINDSHEAR, _YAW_ROLL_DIVERGENCE
cdef double _GRAVITY, _NO_AIRSPEED, _NOT_YET


cdef class Controls:
    cdef public double column, wheel, pedal, stab_trim_cmd, speedbrake_handle, flap_lever, gear_lever
    cdef public double throttle_1, throttle_2, throttle_3, throttle_4

    cpdef void set_throttles(self, double value) noexcept


cdef class PilotCore:
    cdef public object settings
    cdef public object script
    cdef public PiLoop column_loop, wheel_loop
    cdef public Controls controls
    cdef public int phase, upset
    cdef public double phase_start, recognised_at, wheel_saturated_since, relief_trim
    cdef public double alpha_previous, alpha_rate, wing_leveler_integral, wing_leveler_saturated_since
    cdef public double autopilot_disconnected_at, airspeed_previous, airspeed_rate, energy_rate
    cdef public bint asymmetric_thrust_on, stick_shaker, approach_engaged, wing_leveler_engaged
    cdef public bint speedbrakes_out
    # the held reading
    cdef double _alpha, _beta, _V_tas, _p, _q, _r, _phi, _theta, _gamma, _nz, _altitude, _vel_down
    cdef double _rho, _stabilizer
    # the settings
    cdef double _script_end_time, _script_abort_bank, _reaction_delay, _reference_airspeed
    cdef bint _recovery_enabled
    cdef double _nz_max, _nz_min, _unload_nz, _alpha_margin, _climb_pitch, _windshear_pitch
    cdef double _stab_recovery_target, _thrust_reduction_time, _asymmetric_thrust_delay
    cdef double _speedbrake_airspeed, _speedbrake_retract_nz, _speedbrake_hysteresis
    cdef double _climb_throttle, _trim_relief_column, _alpha_lead_time, _alpha_rate_filter_time
    cdef double _airspeed_rate_filter_time, _level_bank, _level_roll_rate, _windshear_exit_climb_rate
    cdef double _pullout_pitch_tolerance, _stall_recovery_min_time, _windshear_escape_min_time
    cdef double _rolling_unload_bank, _rolling_pull_bank, _full_wheel, _overspeed_margin
    cdef double _approach_flight_path, _wing_leveler_bank_gain, _wing_leveler_roll_rate_gain
    cdef double _wing_leveler_integral_gain, _wing_leveler_authority, _wing_leveler_disconnect_delay
    cdef double _wing_leveler_disconnect_time, _trim_column, _trim_wheel, _trim_pedal, _trim_throttle
    cdef double _init_flap_lever, _init_gear_lever
    cdef double _stick_shaker_alpha, _pitch_up, _pitch_down, _bank, _windshear_sink_rate
    cdef double _windshear_max_altitude, _windshear_airspeed_loss, _windshear_sink_deviation
    cdef double _windshear_airspeed_gain, _yaw_rate, _sideslip
    cdef double _pitch_to_rate, _alpha_to_rate, _nz_to_rate, _gamma_to_rate, _max_approach_rate
    cdef double _bank_to_rate, _sideslip_to_pedal, _speed_to_throttle
    cdef double _alpha_limit, _windshear_alpha_limit, _pitch_rate_limit, _pullout_rate_limit
    cdef double _roll_rate_limit, _approach_sink_rate
    # the script's tables
    cdef TimeTable _column_table, _wheel_table, _pedal_table, _stab_trim_table, _speedbrake_table
    cdef TimeTable _flap_table, _gear_table, _throttle_1_table, _throttle_2_table, _throttle_3_table
    cdef TimeTable _throttle_4_table, _pitch_target_table, _bank_target_table

    @cython.locals(c=Controls)
    cpdef step_from(self, double t, double dt, dict values)
    cdef void _advance(self, double t, double dt) except *
    cdef void _fly_autopilot(self, double t, double dt) except *
    @cython.locals(wheel=double, out_of_authority=bint)
    cdef void _fly_wing_leveler(self, double t, double dt) except *
    cdef void _disconnect_autopilot(self, double t) noexcept
    @cython.locals(c=Controls, q_cmd=double)
    cdef void _fly_approach(self, double dt) except *
    cdef double _wings_level_roll_rate(self) noexcept
    @cython.locals(raw=double)
    cpdef void _update_alpha_rate(self, double alpha, double dt) except *
    @cython.locals(V_tas=double, raw=double, lag=double)
    cdef void _update_energy_rate(self, double dt) except *
    cdef void _enter(self, int phase, double t) noexcept
    @cython.locals(upset=int, phase=int)
    cdef void _advance_phase(self, double t) except *
    @cython.locals(phase=int, out_of_shear=bint, climbing=bint)
    cpdef bint _phase_complete(self, double t) noexcept
    @cython.locals(unloaded=bint)
    cdef bint _stall_recovered(self, double t) noexcept
    @cython.locals(c=Controls, phase=int, alpha_limit=double, alpha_led=double, q_cmd=double,
                   near_ground=bint, idle=bint, nz_target=double, nose_low=bint, go_around=bint, base=double)
    cdef void _fly_phase(self, double t, double dt) except *
    cdef double _pitch_rate_to(self, double theta_target, double alpha, double alpha_limit,
                               double q_max) except? -1.0
    @cython.locals(phase=int, nose_low=bint, diving=bint, still_pulling=bint, V_eas=double)
    cdef bint _dive_drag(self) except? -1
    @cython.locals(bank=double, losing_roll=bint)
    cpdef double _rolling_nz_target(self) except? -1.0
    @cython.locals(phase=int, off_trim=double, band=double)
    cpdef double _trim_command(self, double stabilizer) noexcept
    @cython.locals(overspeed=bint)
    cdef void _overspeed_throttle(self) noexcept
    @cython.locals(c=Controls, base=double, left=double, right=double)
    cdef void _asymmetric_thrust(self, double t) noexcept
    @cython.locals(c=Controls, q_cmd=double, p_cmd=double)
    cdef void _play_script(self, double t, double dt) except *


cdef double _scripted(TimeTable table, double t, double default) except? -1.0

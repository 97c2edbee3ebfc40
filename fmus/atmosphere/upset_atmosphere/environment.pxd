# Cython declarations augmenting environment.py when upset build compiles it (pure-Python mode: the
# .py runs unchanged without them). AtmosphereModel becomes an extension type with C fields; its
# evaluation works on C doubles and calls the ISA as C functions.

cimport cython
# math.sin and math.cos are the C library's functions (the same ones Python's math calls)
from libc cimport math

from upset_atmosphere.isa cimport geopotential_height, isa_values
from upset_atmosphere.turbulence cimport Turbulence


cdef class AtmosphereModel:
    cdef public object settings
    cdef public Turbulence turbulence
    cdef public object microburst
    cdef public double _field_elevation, _temperature_offset, _uniform_north, _uniform_east
    cdef public bint _clamp, _mean_wind_axes, _turbulence_active, _microburst_enabled, _wind_uniform
    cpdef step(self, double time, double dt, double airspeed, double pos_down)
    @cython.locals(out_of_range=int, altitude=double, h_geo=double, temperature=double, pressure=double,
                   density=double, speed_of_sound=double, height=double, sn=double, se=double, sd=double,
                   ug=double, vg=double, wg=double, pg=double, qg=double, rg=double, azimuth=double,
                   ca=double, sa=double, tn=double, te=double, td=double, pn=double, pe=double, pd=double,
                   mn=double, me=double, md=double, wn=double, we=double, wd=double, sf=double, cf=double,
                   st=double, ct=double, sp=double, cp=double, l0=double, l1=double, l2=double, l3=double,
                   l4=double, l5=double, l6=double, l7=double, l8=double, values=tuple, names=tuple,
                   i=Py_ssize_t)
    cpdef evaluate_into(self, dict target, double pos_north, double pos_east, double pos_down, double phi,
                        double theta, double psi, double airspeed)

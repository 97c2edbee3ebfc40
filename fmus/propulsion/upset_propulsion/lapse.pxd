# Cython declarations augmenting lapse.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them): the lapse is C float math (the C library's sqrt and pow).

cimport cython
from libc cimport math  # math.sqrt of the .py: the C library's


@cython.locals(temperature=double, pressure=double)
cpdef tuple temperature_pressure_ratios(double rho, double speed_of_sound)

@cython.locals(ram=double, theta0=double, delta0=double, factor=double)
cpdef double mattingly_lapse(double mach, double theta, double delta, double throttle_ratio)

@cython.locals(n=double, a1=double, a2=double, b1=double, b2=double, sigma=double, factor=double)
cpdef double deck_lapse(double mach, double rho)

@cython.locals(low=double, high=double, x=double)
cpdef double deck_weight(double mach)

@cython.locals(weight=double, theta=double, delta=double, low=double)
cpdef double thrust_lapse(double mach, double rho, double speed_of_sound, double throttle_ratio)

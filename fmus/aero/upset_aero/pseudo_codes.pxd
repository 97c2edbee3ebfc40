# Cython declarations augmenting pseudo_codes.py when upset build compiles it (pure-Python mode: the
# .py runs unchanged without them): the float forms of the pseudo codes as C functions of doubles,
# called at C level by the compiled modules whose .pxd cimports this module.

cimport cython


cpdef double blend_weight_scalar(double x, double lo, double hi) noexcept
cpdef double pseudo_code_1_scalar(double ff, double c_b747, double c_t2) noexcept
cpdef double pseudo_code_2_scalar(double ff, double fb, double c_b747, double dc_b747, double c_t2,
                                  double dc_t2) noexcept
@cython.locals(ratio=double, lam=double)
cpdef double pseudo_code_3_scalar(double slope_b747, double slope_t2, double c_t2, double c_b747,
                                  double lo, double hi) noexcept

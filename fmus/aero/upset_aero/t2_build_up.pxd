# Cython declarations augmenting t2_build_up.py when upset build compiles it (pure-Python mode: the
# .py runs unchanged without them): the term sums over the slab rows as a typed C loop.

cimport cython


@cython.locals(i=Py_ssize_t, k=Py_ssize_t, j=Py_ssize_t, key=Py_ssize_t, term=Py_ssize_t, row=Py_ssize_t,
               o=Py_ssize_t, c=Py_ssize_t, w=double, ga=double, gu=double, w00=double, w01=double,
               w10=double, w11=double, x00=double, x01=double, x10=double, x11=double)
cdef void _sum_terms(double[::1] out, list keys, list wts, Py_ssize_t n, Py_ssize_t n_main,
                     Py_ssize_t end_mirror, bint dynamic,
                     double[::1] main, Py_ssize_t main_cell, Py_ssize_t main_alpha, Py_ssize_t main_beta,
                     double fa, double fb,
                     double[::1] mirror, Py_ssize_t mirror_cell, Py_ssize_t mirror_alpha,
                     Py_ssize_t mirror_beta, double fbm,
                     double[::1] dyn, Py_ssize_t dyn_cell, Py_ssize_t dyn_alpha, double fu)

# Cython declarations augmenting dynamic.py when upset build compiles it (pure-Python mode: the .py
# runs unchanged without them): the B-747 value-buffer slots as C integers and the damping terms read
# from the buffer as a typed memoryview.

cimport cython

cdef Py_ssize_t _S_dCLalphadot, _S_dCLqdot_0, _S_dCLqdot_1, _S_Cyp_0, _S_Cyp_1, _S_Cyp_2, _S_Cyp_3
cdef Py_ssize_t _S_Cyr_0, _S_Cyr_1, _S_Clp_0, _S_Clp_1, _S_Clr, _S_dClraeroelastic, _S_dCmrateaoa_0
cdef Py_ssize_t _S_dCmrateaoa_1, _S_Cmq, _S_Cnb_rate_0, _S_Cnb_rate_1, _S_Cnp_0, _S_Cnp_1, _S_Cnp_2
cdef Py_ssize_t _S_Cnp_3, _S_Cnp_4, _S_Cnp_5, _S_Cnr_0, _S_Cnr_1, _S_Cnr_2

cdef tuple _b747_pitch_of_values(double[::1] v)

@cython.locals(clq=double, cyp=double, cyr=double, clp=double, clr=double, cnp=double, cnr=double)
cdef list _b747_damping(double[::1] v, double ci2v, double bi2v, double alpha_dot, double beta_dot,
                        object s_q, object s_p, object s_r)

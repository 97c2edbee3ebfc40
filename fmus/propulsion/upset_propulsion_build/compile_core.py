"""The propulsion core's hot modules, compiled by ``upset build`` with Cython (pure-Python mode).

The compiled modules give the same outputs as their source (tests/propulsion/test_propulsion_compiled.py);
the ``.py`` files stay beside the extension modules as the fallback (``upset_common.compiled``).
"""

#: the spool lag, the forces and moments at the CG (engines.pxd) and the thrust lapse (lapse.pxd)
HOT_MODULES = ("engines", "lapse")

"""The atmosphere core's hot modules, compiled by ``upset build`` with Cython (pure-Python mode).

The modules stay plain Python files: uncompiled they run as they are; compiled, an extension module
lies beside each ``.py`` and Python imports it first, with bit-identical outputs
(tests/atmosphere/test_atmosphere_compiled.py replays both). The augmenting ``environment.pxd``,
``isa.pxd`` and ``turbulence.pxd`` make the evaluation at a position and the turbulence's step C code.
"""

#: the evaluation at a position (ISA, steady wind, microburst table) and the turbulence's per-step path
#: (its fixed-order product loops; a cache miss's matrix exponential stays numpy/scipy)
HOT_MODULES = ("environment", "isa", "wind", "microburst", "turbulence")

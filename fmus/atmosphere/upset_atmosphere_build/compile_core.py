"""The atmosphere core's hot modules, compiled by ``upset build`` with Cython (pure-Python mode).

The modules stay plain Python files: uncompiled they run as they are; compiled, an extension module
lies beside each ``.py`` and Python imports it first, with bit-identical outputs
(tests/atmosphere/test_atmosphere_compiled.py replays both). The augmenting ``environment.pxd`` and
``isa.pxd`` make the evaluation at a position C code.
"""

#: the evaluation at a position (ISA, steady wind, microburst table). The turbulence stays Python: its
#: step is numpy's (matrix products, the seeded generator, a cache miss's matrix exponential), so
#: compiled it runs hardly faster, and compiled its u, v and roll-gust outputs differ in the last bit
HOT_MODULES = ("environment", "isa", "wind", "microburst")

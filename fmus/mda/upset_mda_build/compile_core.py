"""The mda core's hot modules, compiled by ``upset build`` with Cython (pure-Python mode).

The modules stay plain Python files: uncompiled they run as they are; compiled, an extension module
lies beside each ``.py`` and Python imports it first, with bit-identical outputs
(tests/mda/test_mda_compiled.py replays both). The augmenting ``.pxd`` files beside the sources
give the step's classes C fields and its helpers C signatures.
"""

#: the washout step (filters, tilt, limiter), the ZOH filter chains, the inverse kinematics, the
#: soft limiter
HOT_MODULES = ("washout", "filters", "hexapod", "limiter")

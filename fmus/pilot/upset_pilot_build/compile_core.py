"""The pilot core's hot modules, compiled by ``upset build`` with Cython (pure-Python mode).

The modules stay plain Python files: uncompiled they run as they are; compiled, an extension module
lies beside each ``.py`` and Python imports it first, with bit-identical outputs
(tests/pilot/test_pilot_compiled.py replays both). The ``.pxd`` beside each module (read only by
Cython) makes ``Controls``, ``PilotCore``, ``PiLoop`` and ``TimeTable`` extension types and the
control laws, the recognition and the time-table lookup C functions of doubles.
"""

#: the pilot's step (phases, recognition, control laws, script tables)
HOT_MODULES = ("pilot", "recognition", "laws", "script")

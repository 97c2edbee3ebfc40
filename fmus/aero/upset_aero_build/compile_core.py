"""The aero core's hot modules, compiled by ``upset build`` with Cython (pure-Python mode).

The modules stay plain Python files: uncompiled they run as they are; compiled, an extension
module ``<module>.<platform tag>.so`` lies beside each ``.py`` and Python imports it first, with
the same outputs (tests/aero/test_aero_replay.py replays both). Cython reads the type hints of the
sources (``x: float`` arguments and locals become C doubles, so a hint must say what the code really
receives) and the augmenting ``.pxd`` files beside the sources: ``tables.pxd`` (the C fields and
typed loops of ``PreLookup``, ``KeptLookup`` and ``TablePlan``) and ``b747_build_up.pxd`` (the
B-747 build-up's slot numbers and constants as C ints and doubles, its evaluation typed on the
plan's buffers). ``tables.py`` and ``b747_build_up.py`` switch off bounds and wraparound checks in
their header line, so they index with non-negative indices only.

``upset build`` compiles them in its staged copy of the package (after the import rewrite), so the
extension modules carry the bundled names; it needs the ``compile`` extra (``cython``) and a C
compiler, and the extension modules are specific to the platform and Python version they are
built for.
"""

#: The modules of the aero core's hot path (bench/aero_eval.py, stall path), in order of their share.
HOT_MODULES = ("tables", "b747_build_up", "variants", "t2_build_up", "pseudo_codes", "dynamic", "state",
               "model")

"""Offline part of the aero unit (not bundled into Aero.fmu): importers, derived tables, figures.

:mod:`.bundle` is the prebuild hook ``master/build.py`` calls: it runs the importers of the
source data (:mod:`.import_t2`, :mod:`.import_b747`) and the offline build of the enhanced tables
(:mod:`.enhanced_tables`, with the roll profile of :mod:`.roll_profile`) into ``build/data/aero``.
:mod:`.extension_grids` evaluates Pseudo Codes #1-#3 on the thesis grids for analysis;
:mod:`.figures` draws the database figures.
"""

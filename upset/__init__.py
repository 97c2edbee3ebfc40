"""The upset application on top of the co-simulation master: the B-747 upset scenarios.

Scenario files, the trim through the FMUs, one scenario run, the flight metrics, scenario campaigns,
the ``upset`` command line (:mod:`upset.cli`) and the Python API (:mod:`upset.api`). It stands on
:mod:`master` (FMI, SSP, runs, logs, the campaign engine) and :mod:`analysis` (summaries, figures,
reports); neither of them imports it.
"""

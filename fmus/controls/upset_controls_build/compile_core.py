"""The controls core's hot modules, compiled by ``upset build`` with Cython (pure-Python mode).

The step (``fcs``) calls the gearings and the spoiler schedule (``schedules``) and the actuator
kinematics (``actuators``) as C functions: ``fcs.pxd`` cimports the other two modules' ``.pxd``.
The compiled modules give the same outputs as their source, bit for bit
(tests/controls/test_controls_compiled.py, tests/common/test_common_compiled.py); the ``.py``
files stay beside the extension modules as the fallback (``upset_common.compiled``).
"""

#: the surfaces' step, the gearings and spoiler schedule, the actuator kinematics
HOT_MODULES = ("fcs", "schedules", "actuators")

"""Helpers shared by the project's FMUs: the facade base, axis rotations and the exit release.

The build bundles this package into every FMU under a name made from its files
(``upset_common_<digest>``, ``upset.build.common_package_name``), so the FMUs of one build share
one copy in a process and any other version keeps its own. It compiles the ``facade`` and
``frames`` modules where it can (``upset.build``), with the ``.py`` beside them as the fallback
(:mod:`.compiled`).

Every submodule is imported here, with the package: an FMU that shares the copy another FMU
imported must not need that FMU's folder later, which a host may already have removed
(``fmpy.simulate_fmu`` extracts each FMU into a temporary folder and deletes it after the run).
"""

from .compiled import install_fallback

install_fallback(__name__)

from . import exit_release, facade, frames, physics, settings, signals  # noqa: E402, F401  (see above)

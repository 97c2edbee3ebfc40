"""Constants of the motion drive unit (one source of truth)."""

from __future__ import annotations

from upset_common.physics import DEG  # noqa: F401 (re-exported)

#: Standard gravity [m/s2] (ISO 80000-3; same value as the ICD's rest specific force).
from upset_common.physics import STANDARD_GRAVITY as G

#: Specific force at rest in body axes [m/s2] (docs/icd.md: f = a - g, at rest (0, 0, -g)).
F_REST = (0.0, 0.0, -G)
#: Bisection iterations of the pose-scaling limiter (2**-14 = 6e-5 resolution on lambda).
LIMITER_BISECTIONS = 14
#: Newton iterations and tolerance of the forward kinematics.
FK_MAX_ITERATIONS = 30
FK_TOLERANCE = 1e-12
#: Step the filters are first discretised at [s]; re-discretised (cached) for any other step.
DEFAULT_STEP = 0.01

"""Which MDA parameter set (and scale override) a run used, from its log metadata.

Kept apart from the figures (no matplotlib) so that the run-time scene writer can read it too.
"""

from __future__ import annotations

import json
from collections.abc import Mapping

DEFAULT_PARAMETER_SET = "cw2_like"


def mda_settings(metadata: Mapping[str, str] | None) -> tuple[str, float | None]:
    """(parameter set, scale override or None) of the ``mda`` component from the run metadata."""
    parameters: dict = {}
    if metadata and metadata.get("parameters"):
        try:
            parameters = json.loads(metadata["parameters"]).get("mda", {}) or {}
        except (ValueError, AttributeError):
            parameters = {}
    name = str(parameters.get("parameter_file") or parameters.get("parameter_set") or DEFAULT_PARAMETER_SET)
    scale = parameters.get("scale")
    scale = float(scale) if scale not in (None, "") and float(scale) > 0.0 else None
    return name, scale

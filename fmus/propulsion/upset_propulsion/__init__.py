"""Propulsion core: four JT9D turbofans of the Boeing 747-100 (plain Python, no FMI)."""

from upset_common.compiled import install_fallback

install_fallback(__name__)  # compiled modules (upset build) fall back to their .py

from .engines import PropulsionModel, PropulsionOutputs, PropulsionParameters  # noqa: E402

__all__ = ["PropulsionModel", "PropulsionOutputs", "PropulsionParameters"]

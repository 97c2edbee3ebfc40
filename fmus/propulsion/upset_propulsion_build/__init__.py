"""Build-time modules of the propulsion unit (not bundled into the FMU)."""

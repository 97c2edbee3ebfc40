"""The human pilot's controls: the positions a person sets in the cockpit, taken as they are.

While ``manual_control`` is on, the pilot unit's outputs are the human's inputs instead of the
scripted or recovering pilot's; recognition and the stick shaker go on as before. The ranges are
the ICD's (docs/icd.md, "Pilot controls are normalised"): column, wheel, pedal and stabilizer trim
command in [-1, 1], speed brake handle, gear lever and throttle in [0, 1], flap lever in rad.
"""

from __future__ import annotations

import math

from upset_pilot.pilot import Controls

#: name (after the ``manual_`` prefix of the facade's inputs) -> (low, high, unit)
HUMAN_INPUTS: dict[str, tuple[float, float, str]] = {
    "column": (-1.0, 1.0, "1"), "wheel": (-1.0, 1.0, "1"), "pedal": (-1.0, 1.0, "1"),
    "stab_trim_cmd": (-1.0, 1.0, "1"), "speedbrake_handle": (0.0, 1.0, "1"),
    "flap_lever": (0.0, math.radians(30.0), "rad"), "gear_lever": (0.0, 1.0, "1"),
    "throttle": (0.0, 1.0, "1"),
}
#: a ``manual_control`` at or above this hands the controls to the human
MANUAL_ON = 0.5


def human_controls(values: dict[str, float]) -> Controls:
    """The control positions of a human's inputs (keys of :data:`HUMAN_INPUTS`; one throttle lever
    moves all four engines' throttles)."""
    throttle = values["throttle"]
    return Controls(column=values["column"], wheel=values["wheel"], pedal=values["pedal"],
                    stab_trim_cmd=values["stab_trim_cmd"], speedbrake_handle=values["speedbrake_handle"],
                    flap_lever=values["flap_lever"], gear_lever=values["gear_lever"],
                    throttle=[throttle] * 4)

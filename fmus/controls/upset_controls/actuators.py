"""Actuator kinematics: rate-limited surfaces and the flap traverse (SI: rad, rad/s, s)."""

from __future__ import annotations

from collections.abc import Sequence


def rate_limited(position: float, command: float, rate: float, dt: float) -> float:
    """Move toward the command by at most rate * dt (a step command moves at exactly the rate)."""
    step = rate * dt
    delta = command - position
    if abs(delta) <= step:
        return command
    return position + (step if delta > 0.0 else -step)


def clip(value: float, limits: tuple[float, float]) -> float:
    """Clamp to the position limits (low, high)."""
    return min(max(value, limits[0]), limits[1])


def flap_traverse(position: float, command: float, dt: float,
                  positions: Sequence[float], rates: Sequence[float]) -> float:
    """Flap position after dt moving toward the command at the rate of each traverse segment.

    ``rates[k]`` [rad/s] applies between ``positions[k]`` and ``positions[k + 1]`` in
    either direction (JSBSim <kinematic> traverse, 747-400.xml fcs/flaps/pos-deg).
    The command is clamped to the traverse range. ``positions`` increases. Both are buffers of
    doubles (``array("d")`` or numpy arrays; compiled, they are C arrays).
    """
    command = min(max(command, positions[0]), positions[len(positions) - 1])
    remaining = dt
    while remaining > 0.0 and position != command:
        upward = command > position
        if upward:
            k = _bisect(positions, position, True) - 1
            k = min(max(k, 0), len(rates) - 1)
            target = min(command, positions[k + 1])
        else:
            k = _bisect(positions, position, False) - 1
            k = min(max(k, 0), len(rates) - 1)
            target = max(command, positions[k])
        needed = abs(target - position) / rates[k]
        if needed <= remaining:
            position = target
            remaining -= needed
        else:
            position += (1.0 if upward else -1.0) * rates[k] * remaining
            remaining = 0.0
    return position


def _bisect(values: Sequence[float], value: float, right: bool) -> int:
    """``bisect.bisect_right`` (``right``) or ``bisect.bisect_left`` of the increasing ``values``,
    written out so that compiled it runs on C doubles."""
    low = 0
    high = len(values)
    while low < high:
        middle = (low + high) // 2
        if right:
            if value < values[middle]:
                high = middle
            else:
                low = middle + 1
        elif values[middle] < value:
            low = middle + 1
        else:
            high = middle
    return low

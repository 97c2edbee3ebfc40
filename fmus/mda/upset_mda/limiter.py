# cython: annotation_typing=False
"""Input soft limiter (MOTION_ENV_QLC 1.2: smooth C1 saturation instead of a hard clip)."""

from __future__ import annotations


def soft_limit(x: float, limit: float, knee: float) -> float:
    """C1 saturation of ``x`` to +-``limit``.

    Identity up to x1 = knee * limit, then the quadratic y = x1 + u - u^2 / (2 L), u = |x| - x1,
    L = 2 (limit - x1), which reaches ``limit`` with zero slope at |x| = x1 + L = 2 limit - x1;
    constant beyond.  Value and slope are continuous everywhere, the map is odd and monotone.
    """
    ax = x if x >= 0.0 else -x
    x1 = knee * limit
    if ax <= x1:
        return x
    span = 2.0 * (limit - x1)
    u = ax - x1
    y = limit if u >= span else x1 + u - u * u / (2.0 * span)
    return y if x >= 0.0 else -y

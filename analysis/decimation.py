"""Min/max-preserving decimation of long time series for display (the logs keep every sample)."""

from __future__ import annotations

import numpy as np

#: Points per trace an interactive plot is given at most (a 100 Hz run of 60 s has 6,000 samples).
MAX_DISPLAY_POINTS = 2000


def minmax_indices(values: np.ndarray, max_points: int = MAX_DISPLAY_POINTS) -> np.ndarray:
    """Sorted sample indices that keep, in each of about ``max_points / 2`` equal buckets, the
    smallest and the largest value (NaN ignored), plus the first and the last sample; all indices
    when there are no more than ``max_points`` samples."""
    values = np.asarray(values, dtype=float)
    n = values.size
    if n <= max_points:
        return np.arange(n)
    if max_points < 4:
        raise ValueError(f"max_points must be at least 4, got {max_points}")
    buckets = (max_points - 2) // 2
    edges = np.linspace(0, n, buckets + 1).astype(int)
    filled = np.where(np.isnan(values), np.nan, values)
    keep = [0, n - 1]
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        segment = filled[lo:hi]
        if segment.size == 0 or np.all(np.isnan(segment)):
            keep.append(lo)
            continue
        keep += [lo + int(np.nanargmin(segment)), lo + int(np.nanargmax(segment))]
    return np.unique(np.asarray(keep, dtype=int))


def decimate(time: np.ndarray, values: np.ndarray,
             max_points: int = MAX_DISPLAY_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """(time, values) reduced to at most ``max_points`` samples by :func:`minmax_indices`."""
    index = minmax_indices(values, max_points)
    return np.asarray(time)[index], np.asarray(values)[index]

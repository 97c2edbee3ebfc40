"""Min/max-preserving decimation for display (analysis.decimation)."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.decimation import MAX_DISPLAY_POINTS, decimate, minmax_indices


def test_a_100_hz_hour_keeps_its_extremes_in_at_most_2000_points():
    t = np.arange(360_000) * 0.01
    rng = np.random.default_rng(3)
    values = np.sin(0.1 * t) + 0.01 * rng.standard_normal(t.size)
    values[123_457] = 9.0       # a one-sample spike must survive
    values[200_001] = -7.5
    time, shown = decimate(t, values)
    assert shown.size <= MAX_DISPLAY_POINTS
    assert np.all(np.diff(time) > 0)
    assert shown.max() == 9.0 and shown.min() == -7.5
    assert time[0] == t[0] and time[-1] == t[-1]
    # every kept sample is a real sample at its own time
    np.testing.assert_array_equal(shown, values[np.round(time / 0.01).astype(int)])


def test_short_series_are_left_whole_and_nan_is_ignored():
    values = np.array([1.0, np.nan, 3.0])
    np.testing.assert_array_equal(minmax_indices(values, 10), [0, 1, 2])
    long = np.full(10_000, np.nan)
    long[5000] = 2.0
    index = minmax_indices(long, 100)
    assert 5000 in index and index.size <= 100


def test_too_few_points_is_refused():
    with pytest.raises(ValueError, match="max_points"):
        minmax_indices(np.zeros(100), 3)

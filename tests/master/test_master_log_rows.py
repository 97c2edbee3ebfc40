"""A unit's log row is the same MCAP message whatever form it comes in: a float64 array (packed with
the record header in one call), a strided view, another dtype or a list (staged in the channel's
buffer) give byte-identical files, which ``read_log`` reads back exactly."""

from __future__ import annotations

import numpy as np
import pytest

from master.logging import RunLogger, read_log

NAMES = ["angle", "speed", "count"]


def write_log(path, rows, times) -> bytes:
    with RunLogger(path, {"case": "rows"}) as log:
        channel = log.add_channel("plant", NAMES, ["rad", "m/s", "1"])
        other = log.add_channel("other", NAMES[:1], ["rad"])
        for time, row in zip(times, rows, strict=True):
            log.write(channel, time, row)
            log.write(other, time, row[:1])
    return path.read_bytes()


@pytest.mark.parametrize("form", ["strided view", "float32", "big-endian", "list"])
def test_every_form_of_a_row_gives_the_same_file(tmp_path, form):
    rng = np.random.default_rng(7)
    table = rng.normal(size=(50, 3)) * [1.0, 1e3, 1e-3]
    if form == "float32":     # values a float32 holds exactly
        table = table.astype(np.float32).astype(np.float64)
    times = [k * 0.01 for k in range(len(table))]
    reference = write_log(tmp_path / "array.mcap", [np.ascontiguousarray(r) for r in table], times)
    wide = np.zeros((len(table), 6))
    wide[:, ::2] = table
    other = {"strided view": [row[::2] for row in wide],
             "float32": [r.astype(np.float32) for r in table],
             "big-endian": [r.astype(">f8") for r in table],
             "list": [r.tolist() for r in table]}[form]
    assert write_log(tmp_path / "other.mcap", other, times) == reference
    frame = read_log(tmp_path / "array.mcap")["plant"]
    np.testing.assert_array_equal(frame[NAMES].to_numpy(), table)
    np.testing.assert_array_equal(frame["time"].to_numpy(), times)

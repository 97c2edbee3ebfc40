"""A unit's log row is the same MCAP message whatever form it comes in: a float64 array (packed with
the record header in one call), a strided view, another dtype or a list (staged in the channel's
buffer) give byte-identical files, which ``read_log`` reads back exactly."""

from __future__ import annotations

import numpy as np
import pytest

from master.logging import LogError, RunLogger, read_log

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


def write_bound_log(path, table, times, chunk_size: int, encoding: str) -> bytes:
    """The log of write_log, written through bind_rows/write_bound with two refilled row buffers."""
    plant_row, other_row = np.zeros(3), np.zeros(1)
    with RunLogger(path, {"case": "rows"}, chunk_size=chunk_size, encoding=encoding) as log:
        bound = log.bind_rows([(log.add_channel("plant", NAMES, ["rad", "m/s", "1"]), plant_row),
                               (log.add_channel("other", NAMES[:1], ["rad"]), other_row)])
        for time, row in zip(times, table, strict=True):
            plant_row[:] = row
            other_row[:] = row[:1]
            log.write_bound(bound, time)
    return path.read_bytes()


@pytest.mark.parametrize("encoding", ["ros1", "json"])
@pytest.mark.parametrize("chunk_size", [200, 1000, 256 * 1024])
def test_bound_rows_give_the_file_of_one_write_per_row(tmp_path, chunk_size, encoding):
    # a chunk size of 200 bytes closes a chunk between the two rows of one step, as write does
    table = np.random.default_rng(3).normal(size=(60, 3))
    times = [k * 0.01 for k in range(len(table))]
    with RunLogger(tmp_path / "rows.mcap", {"case": "rows"}, chunk_size=chunk_size, encoding=encoding) as log:
        plant = log.add_channel("plant", NAMES, ["rad", "m/s", "1"])
        other = log.add_channel("other", NAMES[:1], ["rad"])
        for time, row in zip(times, table, strict=True):
            log.write(plant, time, np.ascontiguousarray(row))
            log.write(other, time, row[:1].copy())
    reference = (tmp_path / "rows.mcap").read_bytes()
    assert write_bound_log(tmp_path / "bound.mcap", table, times, chunk_size, encoding) == reference


@pytest.mark.parametrize("chunk_size", [300, 2000, 256 * 1024])
def test_bound_steps_between_single_writes_give_the_file_of_one_write_per_row(tmp_path, chunk_size):
    """Single writes to a bound channel and to a third channel between the bound steps, within one
    chunk and across chunk ends: the message indexes keep the order the messages were written."""
    table = np.random.default_rng(5).normal(size=(80, 3))
    times = [k * 0.01 for k in range(len(table))]

    def extra_writes(log, plant, events, k, time):
        if k % 3 == 0:
            log.write(events, time, np.array([float(k)]))
        if k % 7 == 0:
            log.write(plant, time + 0.005, np.ascontiguousarray(table[k] * 2.0))

    with RunLogger(tmp_path / "rows.mcap", {"case": "mixed"}, chunk_size=chunk_size) as log:
        plant = log.add_channel("plant", NAMES, ["rad", "m/s", "1"])
        other = log.add_channel("other", NAMES[:1], ["rad"])
        events = log.add_channel("events", ["k"], ["1"])
        for k, (time, row) in enumerate(zip(times, table, strict=True)):
            log.write(plant, time, np.ascontiguousarray(row))
            log.write(other, time, row[:1].copy())
            extra_writes(log, plant, events, k, time)
    reference = (tmp_path / "rows.mcap").read_bytes()
    plant_row, other_row = np.zeros(3), np.zeros(1)
    with RunLogger(tmp_path / "bound.mcap", {"case": "mixed"}, chunk_size=chunk_size) as log:
        plant = log.add_channel("plant", NAMES, ["rad", "m/s", "1"])
        other = log.add_channel("other", NAMES[:1], ["rad"])
        events = log.add_channel("events", ["k"], ["1"])
        bound = log.bind_rows([(plant, plant_row), (other, other_row)])
        for k, (time, row) in enumerate(zip(times, table, strict=True)):
            plant_row[:] = row
            other_row[:] = row[:1]
            log.write_bound(bound, time)
            extra_writes(log, plant, events, k, time)
    assert (tmp_path / "bound.mcap").read_bytes() == reference
    frame = read_log(tmp_path / "bound.mcap")["plant"]
    assert len(frame) == len(table) + len(range(0, len(table), 7))


@pytest.mark.parametrize("rows, message", [
    (lambda ch: [(ch + 5, np.zeros(3))], "unknown log channel"),
    (lambda ch: [(ch, np.zeros(2))], "'plant': 2 values for 3 names"),
    (lambda ch: [(ch, np.zeros(6)[::2])], "'plant': a bound row must be a contiguous float64 array"),
    (lambda ch: [(ch, np.zeros(3, dtype=np.float32))], "'plant': a bound row must be"),
])
def test_binding_a_wrong_row_names_the_unit_or_channel(tmp_path, rows, message):
    with RunLogger(tmp_path / "bad.mcap", {}) as log:
        channel = log.add_channel("plant", NAMES, ["rad", "m/s", "1"])
        with pytest.raises(LogError, match=message):
            log.bind_rows(rows(channel))


def test_write_bound_refuses_a_negative_time_and_a_closed_log(tmp_path):
    log = RunLogger(tmp_path / "closed.mcap", {})
    bound = log.bind_rows([(log.add_channel("plant", NAMES, ["rad", "m/s", "1"]), np.zeros(3))])
    with pytest.raises(LogError, match="log time must be >= 0"):
        log.write_bound(bound, -0.1)
    log.write_bound(bound, 0.0)
    log.close()
    with pytest.raises(LogError, match="is closed"):
        log.write_bound(bound, 0.01)
    assert len(read_log(tmp_path / "closed.mcap")["plant"]) == 1

"""MCAP run log: round trip, metadata, failure and hard-kill safety, determinism, standard readers."""

from __future__ import annotations

import io
import json
import os
import signal
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from mcap.reader import make_reader

from master.logging import (
    LogError,
    RunLogger,
    export_csv,
    export_parquet,
    read_log,
    read_metadata,
)

PROJECT_ROOT = Path(__file__).resolve().parents[2]
EOM_NAMES = ["alpha", "V_tas", "der(x)", "q"]
EOM_UNITS = ["rad", "m/s", "", "rad/s"]


def _eom_values(step: int) -> np.ndarray:
    return np.array([0.01 * step, 80.0 + step, -1.0 / (step + 1), np.sin(step)])


def _write_run(path: Path, steps: int = 50, **kwargs) -> None:
    with RunLogger(path, {"system": "systems/default.ssd", "seed": 7, "parameters": {"a": 1}},
                   **kwargs) as log:
        eom = log.add_channel("eom", EOM_NAMES, EOM_UNITS)
        aero = log.add_channel("aero", ["CL"], ["1"])
        for k in range(steps):
            log.write(eom, k * 0.01, _eom_values(k))
            log.write(aero, k * 0.01, np.array([0.5 + k]))


def test_round_trip_gives_float64_frames_per_unit(tmp_path):
    path = tmp_path / "run.mcap"
    _write_run(path)
    frames = read_log(path)
    assert set(frames) == {"eom", "aero"}
    eom = frames["eom"]
    assert list(eom.columns) == ["time", *EOM_NAMES]
    assert all(dtype == np.float64 for dtype in eom.dtypes)
    assert len(eom) == 50
    np.testing.assert_array_equal(eom["time"].to_numpy(), np.arange(50) * 0.01)
    expected = np.vstack([_eom_values(k) for k in range(50)])
    np.testing.assert_array_equal(eom[EOM_NAMES].to_numpy(), expected)
    np.testing.assert_array_equal(frames["aero"]["CL"].to_numpy(), 0.5 + np.arange(50))


def test_metadata_record_has_run_data_versions_and_summary(tmp_path):
    path = tmp_path / "run.mcap"
    _write_run(path)
    meta = read_metadata(path)
    assert meta["system"] == "systems/default.ssd"
    assert meta["seed"] == "7"
    assert json.loads(meta["parameters"]) == {"a": 1}
    for package in ("python", "fmpy", "pythonfmu", "numpy"):
        assert meta[f"version.{package}"]
    assert meta["version.python"] == ".".join(map(str, sys.version_info[:3]))
    assert meta["status"] == "completed"
    assert "error" not in meta
    assert meta["messages"] == "100"


def test_standard_mcap_reader_sees_channels_schemas_and_sim_time(tmp_path):
    path = tmp_path / "run.mcap"
    _write_run(path, steps=20)
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics.message_count == 40
        topics = {c.topic: c for c in summary.channels.values()}
        assert set(topics) == {"eom", "aero"}
        assert topics["eom"].message_encoding == "ros1"
        schema = summary.schemas[topics["eom"].schema_id]
        assert schema.encoding == "ros1msg"
        assert json.loads(topics["eom"].metadata["names"]) == EOM_NAMES
        assert json.loads(topics["eom"].metadata["units"]) == EOM_UNITS
        messages = [(c.topic, m) for _, c, m in reader.iter_messages()]
    eom = [m for topic, m in messages if topic == "eom"]
    assert [m.log_time for m in eom] == [round(k * 0.01 * 1e9) for k in range(20)]
    assert all(m.publish_time == m.log_time for m in eom)
    # ROS 1 packing of float64 fields = little-endian doubles, no header: decode independently
    decoded = struct.unpack("<5d", eom[3].data)
    assert decoded == (0.03, *_eom_values(3))


def test_ros1msg_schema_lists_time_and_every_variable_with_units(tmp_path):
    path = tmp_path / "run.mcap"
    _write_run(path, steps=1)
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    schema = next(s for s in summary.schemas.values() if s.name.endswith("eom")).data.decode()
    fields = [line.split("#")[0].split() for line in schema.splitlines() if not line.startswith("#")]
    assert [f[0] for f in fields] == ["float64"] * 5
    assert [f[1] for f in fields] == ["time", "alpha", "V_tas", "v_der_x_", "q"]
    assert "[rad/s]" in schema and "variable 'der(x)'" in schema


def test_mcap_ros1_decoder_reads_messages(tmp_path):
    decoder = pytest.importorskip("mcap_ros1.decoder")
    path = tmp_path / "run.mcap"
    _write_run(path, steps=5)
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[decoder.DecoderFactory()])
        decoded = [(c.topic, msg) for _, c, _, msg in reader.iter_decoded_messages()]
    eom = [msg for topic, msg in decoded if topic == "eom"]
    assert eom[4].time == 0.04
    assert eom[4].V_tas == 84.0
    assert eom[4].v_der_x_ == -0.2


def test_failure_inside_context_manager_leaves_valid_file_up_to_failure(tmp_path):
    path = tmp_path / "failed.mcap"
    with pytest.raises(RuntimeError, match="unit eom diverged"), \
            RunLogger(path, {"scenario": "s1"}, chunk_size=512) as log:
        eom = log.add_channel("eom", EOM_NAMES, EOM_UNITS)
        for k in range(137):
            log.write(eom, k * 0.01, _eom_values(k))
        raise RuntimeError("unit eom diverged at t=1.37 s")
    data = path.read_bytes()
    assert data.endswith(b"\x89MCAP0\r\n")  # footer and closing magic written
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics.message_count == 137
        assert len(summary.chunk_indexes) > 1  # small chunk size: several chunks
        times = [m.log_time for _, _, m in reader.iter_messages()]
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert len(times) == 137 and times[-1] == round(1.36 * 1e9)
    assert metadata["summary"]["status"] == "failed"
    assert metadata["summary"]["error"] == "RuntimeError: unit eom diverged at t=1.37 s"
    meta = read_metadata(path)
    assert meta["error"] == "RuntimeError: unit eom diverged at t=1.37 s"
    assert meta["scenario"] == "s1"
    assert len(read_log(path)["eom"]) == 137


def test_explicit_close_with_error_and_idempotent_close(tmp_path):
    path = tmp_path / "run.mcap"
    log = RunLogger(path, {})
    channel = log.add_channel("aero", ["CL"], ["1"])
    log.write(channel, 0.0, np.array([1.0]))
    log.close(error="Aero: fmi2Fatal at t=0.01 s")
    log.close()
    assert read_metadata(path)["error"] == "Aero: fmi2Fatal at t=0.01 s"
    with pytest.raises(LogError, match="closed"):
        log.write(channel, 0.01, np.array([1.0]))


_KILLED_WRITER = """
import os, signal, sys
import numpy as np
from master.logging import RunLogger
log = RunLogger(sys.argv[1], {"seed": 1}, chunk_size=4096)
channel = log.add_channel("eom", ["a", "b", "c"], ["m", "m", "m"])
for k in range(1000):
    log.write(channel, k * 0.01, np.array([k, 2.0 * k, 3.0 * k]))
os.kill(os.getpid(), signal.SIGKILL)
"""


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs POSIX signals")
def test_hard_kill_loses_at_most_the_last_chunk(tmp_path):
    path = tmp_path / "killed.mcap"
    result = subprocess.run([sys.executable, "-c", _KILLED_WRITER, str(path)], cwd=PROJECT_ROOT,
                            env={**os.environ, "PYTHONPATH": str(PROJECT_ROOT)}, timeout=60)
    assert result.returncode == -signal.SIGKILL
    assert not path.read_bytes().endswith(b"\x89MCAP0\r\n")  # no footer: really cut short
    frame = read_log(path)["eom"]
    per_chunk = 4096 // (4 * 8 + 31) + 1  # messages of 32 data bytes + record overhead per chunk
    assert 1000 - per_chunk <= len(frame) < 1000
    np.testing.assert_array_equal(frame["b"].to_numpy(), 2.0 * np.arange(len(frame)))
    meta = read_metadata(path)
    assert meta["status"] == "incomplete" and meta["seed"] == "1"


def test_same_writes_give_byte_identical_files(tmp_path):
    _write_run(tmp_path / "a.mcap")
    _write_run(tmp_path / "b.mcap")
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()


def test_json_encoding_is_read_back_the_same(tmp_path):
    _write_run(tmp_path / "bin.mcap")
    _write_run(tmp_path / "json.mcap", encoding="json")
    binary, text = read_log(tmp_path / "bin.mcap"), read_log(tmp_path / "json.mcap")
    for unit in binary:
        pd.testing.assert_frame_equal(binary[unit], text[unit])
    with open(tmp_path / "json.mcap", "rb") as stream:
        _, channel, message = next(make_reader(stream).iter_messages(topics=["aero"]))
    assert channel.message_encoding == "json"
    assert json.loads(message.data) == {"time": 0.0, "CL": 0.5}


def test_export_csv_and_parquet_one_file_per_unit(tmp_path):
    path = tmp_path / "run.mcap"
    _write_run(path, steps=10)
    csv_files = export_csv(path, tmp_path / "csv")
    parquet_files = export_parquet(path, tmp_path / "pq")
    assert sorted(p.name for p in csv_files) == ["aero.csv", "eom.csv"]
    assert sorted(p.name for p in parquet_files) == ["aero.parquet", "eom.parquet"]
    frames = read_log(path)
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "csv" / "eom.csv"), frames["eom"])
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "pq" / "eom.parquet"), frames["eom"])


@pytest.mark.parametrize(
    ("action", "message"),
    [
        (lambda log, ch: log.write(ch, 0.0, np.zeros(3)), "3 values for 1 names"),
        (lambda log, ch: log.write(99, 0.0, np.zeros(1)), "unknown log channel"),
        (lambda log, ch: log.write(-1, 0.0, np.zeros(1)), "unknown log channel"),
        (lambda log, ch: log.write(ch, -0.01, np.zeros(1)), "must be >= 0"),
        (lambda log, ch: log.write(ch, float("nan"), np.zeros(1)), "must be >= 0"),
        (lambda log, ch: log.add_channel("aero", ["x"], ["1"]), "already exists"),
        (lambda log, ch: log.add_channel("eom", ["x", "y"], ["1"]), "2 names but 1 units"),
        (lambda log, ch: log.add_channel("eom", ["x", "x"], ["1", "1"]), "duplicate"),
        (lambda log, ch: log.add_channel("eom", ["time"], ["s"]), "reserved"),
    ],
)
def test_misuse_is_reported(tmp_path, action, message):
    with RunLogger(tmp_path / "run.mcap", {}) as log:
        channel = log.add_channel("aero", ["CL"], ["1"])
        with pytest.raises(LogError, match=message):
            action(log, channel)


def test_nan_values_are_logged_not_hidden(tmp_path):
    path = tmp_path / "run.mcap"
    with RunLogger(path, {}) as log:
        channel = log.add_channel("aero", ["CL"], ["1"])
        log.write(channel, 0.0, np.array([np.nan]))
    assert np.isnan(read_log(path)["aero"]["CL"].iloc[0])


def test_corrupt_complete_file_is_never_silent(tmp_path):
    from master.logging import LogDamageWarning

    path = tmp_path / "run.mcap"
    _write_run(path)
    data = bytearray(path.read_bytes())
    data[40:48] = b"\xff" * 8  # inside the header/first records, file still ends with the magic
    path.write_bytes(bytes(data))
    with pytest.warns(LogDamageWarning, match="damaged in the record at byte"):
        read_log(path)


def test_file_structure_indexes_and_crcs_are_consistent(tmp_path):
    """Check the summary against the data independently of our reader: chunk indexes point at
    chunk records, message indexes at the messages (log time and offset), the footer CRC holds."""
    import zlib

    import zstandard
    from mcap.records import Chunk, Message, MessageIndex

    path = tmp_path / "run.mcap"
    _write_run(path, steps=300, chunk_size=2048)
    data = path.read_bytes()
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    assert len(summary.chunk_indexes) > 3
    assert summary.statistics.chunk_count == len(summary.chunk_indexes)
    assert summary.statistics.channel_message_counts == {1: 300, 2: 300}
    assert summary.statistics.message_start_time == 0
    assert summary.statistics.message_end_time == round(2.99 * 1e9)
    total = 0
    for index in summary.chunk_indexes:
        record = io_stream(data, index.chunk_start_offset)
        assert record.read1() == 0x06 and record.read8() + 9 == index.chunk_length
        chunk = Chunk.read(record)
        raw = zstandard.ZstdDecompressor().decompress(chunk.data, max_output_size=chunk.uncompressed_size)
        assert zlib.crc32(raw) == chunk.uncompressed_crc and len(raw) == index.uncompressed_size
        for channel_id, offset in index.message_index_offsets.items():
            record = io_stream(data, offset)
            assert record.read1() == 0x07
            record.read8()
            message_index = MessageIndex.read(record)
            assert message_index.channel_id == channel_id
            for log_time, message_offset in message_index.records:
                inner = io_stream(raw, message_offset)
                assert inner.read1() == 0x05
                message = Message.read(inner, inner.read8())
                assert (message.channel_id, message.log_time) == (channel_id, log_time)
                assert index.message_start_time <= log_time <= index.message_end_time
                total += 1
    assert total == 600
    # footer: summary CRC over the summary section and the footer fields before the CRC
    footer = data[-8 - 29:-8]
    summary_start, summary_offset_start, crc = struct.unpack("<QQI", footer[9:])
    assert zlib.crc32(data[summary_start:-8 - 29] + footer[:25]) == crc
    assert summary_start < summary_offset_start < len(data)


def io_stream(data: bytes, offset: int):
    from mcap.data_stream import ReadDataStream

    return ReadDataStream(io.BytesIO(data[offset:]))


def test_same_content_as_the_mcap_package_writer(tmp_path):
    """The same channels, messages and metadata written by mcap.writer.Writer read back equal."""
    from mcap.writer import Writer

    ours = tmp_path / "ours.mcap"
    _write_run(ours, steps=30)
    theirs = tmp_path / "theirs.mcap"
    with open(ours, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        messages = list(reader.iter_messages(log_time_order=False))
        metadata = list(reader.iter_metadata())
    with open(theirs, "wb") as stream:
        writer = Writer(stream)
        writer.start()
        schema_ids = {s.id: writer.register_schema(s.name, s.encoding, s.data)
                      for s in summary.schemas.values()}
        channel_ids = {c.id: writer.register_channel(c.topic, c.message_encoding,
                                                     schema_ids[c.schema_id], c.metadata)
                       for c in summary.channels.values()}
        for _, channel, message in messages:
            writer.add_message(channel_ids[channel.id], message.log_time, message.data,
                               message.publish_time, message.sequence)
        for record in metadata:
            writer.add_metadata(record.name, record.metadata)
        writer.finish()
    for unit, frame in read_log(ours).items():
        pd.testing.assert_frame_equal(frame, read_log(theirs)[unit])
    with open(theirs, "rb") as stream:
        reference = make_reader(stream)
        assert reference.get_summary().statistics == summary.statistics
        assert [m.metadata for m in reference.iter_metadata()] == [m.metadata for m in metadata]


def test_channel_without_messages_reads_as_empty_frame(tmp_path):
    path = tmp_path / "run.mcap"
    with RunLogger(path, {}) as log:
        log.add_channel("mda", ["leg_1", "leg_2"], ["m", "m"])
    frame = read_log(path)["mda"]
    assert list(frame.columns) == ["time", "leg_1", "leg_2"] and len(frame) == 0

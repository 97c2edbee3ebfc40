"""MCAP run log: one channel per unit, one message per communication step.

Encoding (chosen with ``bench/log_encoding.py``, see ``bench/README.md``): every unit channel uses the
well-known MCAP message encoding ``ros1`` with a ``ros1msg`` schema made only of ``float64`` fields,
``time`` first and then one field per logged variable, each commented with its unit::

    # unit 'plant': simulation time and every logged variable, SI units.
    float64 time  # [s] simulation time
    float64 angle  # [rad]
    float64 speed  # [m/s]

A ROS 1 message of fixed-size fields is those fields packed little-endian with no header and no
padding, so a message is exactly ``numpy.float64[time, *values].tobytes()``: no per-field Python
work. Standard tools read it without any project code: Foxglove (ros1 is a native MCAP encoding),
``mcap cat --json`` (the CLI decodes ``ros1msg``), and Python through ``mcap-ros1-support``'s
``DecoderFactory``. The channel metadata keeps the exact variable names (``names``, JSON list; a
field name that ROS 1 would refuse is sanitised in the schema only), ``units`` (JSON list) and
``types`` (JSON list of FMI types: Integer, Enumeration and Boolean values are logged as float64
too; :func:`read_log` gives Enumerations back as int64 and Booleans as bool, Integers as float64).
String outputs have a channel of their own, ``<unit>/strings`` (encoding ``json``, metadata
``strings_of``), with a message only where a value changes; :func:`read_log` merges them into the
unit's frame.

Opening a log: Foxglove -> open local file, then e.g. a Plot panel with the message path
``plant.angle``; ``mcap info run.mcap`` lists channels and counts, ``mcap cat --json --topics plant
run.mcap`` prints the messages as JSON; in Python ``read_log`` (pandas) or ``mcap.reader`` with
``mcap_ros1.decoder.DecoderFactory``. The files are written by ``_McapFileWriter`` below (records of
the ``mcap`` package, own fast message path); a test checks them against the package's reader and
its ``Writer``.

Other channels: ``add_protobuf_channel`` registers a channel of protobuf messages (schema: a
serialized ``FileDescriptorSet``) that the application encodes itself and writes with
``write_message``, e.g. a 3D scene in Foxglove's schemas; ``read_log`` leaves those out.
``add_metadata`` writes a further metadata record.

Times: ``log_time`` = ``publish_time`` = simulation time in ns; the float ``time`` field keeps the
exact value. No wall-clock time is written, so the same writes give byte-identical files.

Crash safety: messages are buffered in memory up to ``chunk_size`` bytes (256 KiB: about 1 s of
the 7-unit system at 100 Hz), then one compressed chunk and its indexes are written and the file is
flushed to the OS. A Python exception inside ``with RunLogger(...)`` or an explicit
``close(error)`` writes the pending chunk, a ``summary`` metadata record with the error and the
MCAP summary/footer, so the file is complete and valid. A hard kill of the process (SIGKILL) loses
only the chunk still in memory: the file then has no footer, ``read_log``/``read_metadata`` still
read every complete chunk (status ``incomplete``), and ``mcap recover`` repairs it for other tools.
No fsync is done, so an OS crash or power loss can lose what the OS had not yet written.
"""

from __future__ import annotations

import functools
import io
import json
import platform
import re
import struct
import zlib
from collections.abc import Callable
from importlib import metadata as importlib_metadata
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

import numpy as np
from mcap.data_stream import RecordBuilder
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Message,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

if TYPE_CHECKING:  # pandas (0.45 s to import) only where a log is read back
    import pandas as pd
from mcap.stream_reader import StreamReader

try:  # the mcap package's own optional compressors
    import zstandard
except ImportError:  # pragma: no cover - zstandard is a dependency of mcap[zstd]
    zstandard = None
try:
    import lz4.frame as lz4_frame
except ImportError:  # pragma: no cover
    lz4_frame = None

#: what the MCAP reader raises on a file cut short or damaged (CRC, framing, a decompressor's error)
_READ_ERRORS: tuple[type[BaseException], ...] = (McapError, EOFError, ValueError, struct.error, zlib.error,
                                                 RuntimeError, *(() if zstandard is None else
                                                                 (zstandard.ZstdError,)))
RUN_METADATA_NAME = "run"
SUMMARY_METADATA_NAME = "summary"
#: The runner's record of how initialization mode ended (master.initialization.InitializationReport).
INITIALIZATION_METADATA_NAME = "initialization"
TIME_FIELD = "time"
ENCODING_ROS1 = "ros1"
ENCODING_JSON = "json"
#: topic suffix and channel metadata key of a unit's String channel
STRINGS_SUFFIX = "/strings"
STRINGS_OF = "strings_of"
#: read_log dtype per logged FMI type (Integer stays float64, as logs have always decoded it)
_DTYPES = {"Enumeration": "int64", "Boolean": "bool"}
ENCODING_PROTOBUF = "protobuf"
DEFAULT_CHUNK_SIZE = 256 * 1024  # bytes of messages per chunk: about 1 s of the 7-unit system at 100 Hz
_NS_PER_S = 1_000_000_000
_MCAP_MAGIC = b"\x89MCAP0\r\n"
_VERSIONED_PACKAGES = ("fmpy", "pythonfmu", "numpy", "mcap")
_ROS1_FIELD = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_TYPE_NAME_BAD = re.compile(r"[^A-Za-z0-9_]")


class LogError(RuntimeError):
    """Misuse of a run log (unknown channel, wrong value count, write after close), or a file that
    is not an MCAP log."""


class LogDamageWarning(UserWarning):
    """A run log is damaged (not merely cut short): what precedes the damage is read."""


def _package_versions() -> dict[str, str]:
    """Versions of the packages a run depends on, as metadata entries ``version.<name>``."""
    return dict(_installed_versions())


@functools.lru_cache(maxsize=1)
def _installed_versions() -> tuple[tuple[str, str], ...]:
    """(entry, version) of :func:`_package_versions`, read from the installed packages' metadata
    once per process (each read parses the package's metadata file)."""
    versions = {"version.python": platform.python_version()}
    for name in _VERSIONED_PACKAGES:
        try:
            versions[f"version.{name}"] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            versions[f"version.{name}"] = "not installed"
    return tuple(versions.items())


def _metadata_text(value: object) -> str:
    """A metadata value as MCAP text: strings as they are, anything else as sorted JSON."""
    if isinstance(value, str):
        return value
    return json.dumps(value, sort_keys=True, default=str)


def _field_names(names: list[str]) -> list[str]:
    """ROS 1 field names for variable names: invalid characters become '_', clashes get a suffix."""
    used = {TIME_FIELD}
    fields = []
    for name in names:
        field = name if _ROS1_FIELD.match(name) else "v_" + re.sub(r"[^A-Za-z0-9_]", "_", name)
        candidate, k = field, 2
        while candidate in used:
            candidate, k = f"{field}_{k}", k + 1
        used.add(candidate)
        fields.append(candidate)
    return fields


def _one_line(text: str) -> str:
    """A description fit for a one-line schema comment."""
    return " ".join(text.split())


def ros1_schema(unit: str, names: list[str], units: list[str], descriptions: list[str] | None = None) -> str:
    """The ros1msg definition of one unit's message: float64 time then float64 per variable,
    each commented with its unit and (when given) its description."""
    lines = [
        f"# unit '{unit}': simulation time and every logged variable, SI units.",
        "# Exact variable names are in the channel metadata 'names' (JSON list).",
        f"float64 {TIME_FIELD}  # [s] simulation time",
    ]
    descriptions = descriptions or [""] * len(names)
    for field, name, unit_name, text in zip(_field_names(names), names, units, descriptions, strict=True):
        note = f"[{unit_name or '1'}]" + ("" if field == name else f" variable '{name}'")
        note += f" {_one_line(text)}" if text else ""
        lines.append(f"float64 {field}  # {note}")
    return "\n".join(lines) + "\n"


def json_schema(unit: str, names: list[str], units: list[str], descriptions: list[str] | None = None) -> str:
    """The JSON Schema of one unit's message (used when the channel encoding is 'json')."""
    properties = {TIME_FIELD: {"type": "number", "description": "[s] simulation time"}}
    descriptions = descriptions or [""] * len(names)
    for name, unit_name, text in zip(names, units, descriptions, strict=True):
        note = f"[{unit_name or '1'}]" + (f" {_one_line(text)}" if text else "")
        properties[name] = {"type": "number", "description": note}
    schema = {"title": unit, "type": "object", "properties": properties}
    return json.dumps(schema, sort_keys=True)


_MESSAGE_HEADER = struct.Struct("<BQHIQQ")  # opcode, record length, channel, sequence, log, publish time
#: the same header followed by the first float64 field of a unit's ros1 message (its time)
_TIMED_MESSAGE_HEADER = struct.Struct("<BQHIQQd")
_OPCODE_MESSAGE = int(Opcode.MESSAGE)
_FLOAT64 = np.dtype("<f8")
_MESSAGE_FIXED = 2 + 4 + 8 + 8
_INDEX_HEADER = struct.Struct("<BQHI")  # opcode, record length, channel, byte length of the entries
#: the fields of a message header that change from step to step: sequence, log time, publish time
#: [ns] and the message's first float64 (its time [s]), at _STEP_FIELDS_AT in the header
_STEP_FIELDS = struct.Struct("<IQQd")
_STEP_FIELDS_AT = 1 + 8 + 2
#: zstd level of the chunks: level 1 compresses the logs' float rows as tightly as the library's
#: default (3) within 1 % at about half the time per chunk
ZSTD_LEVEL = 1


class _McapFileWriter:
    """A minimal MCAP writer with a fast message path.

    The records are those of the ``mcap`` package (``mcap.records``), written in the layout of its
    ``Writer``: schemas and channels in the data section (and repeated in the summary), messages
    in compressed chunks each followed by its message indexes, metadata records, then the summary
    (schemas, channels, statistics, chunk and metadata indexes, summary offsets) and the footer.
    Only the per-message work is done here, with one ``struct.pack`` and two list appends instead
    of the package's per-field record builder (about 4x faster, see bench/log_encoding.py).
    """

    def __init__(self, stream: Any, compression: str, library: str) -> None:
        if compression == "zstd" and zstandard is None:
            raise LogError("zstd compression needs the 'zstandard' package")
        if compression == "lz4" and lz4_frame is None:
            raise LogError("lz4 compression needs the 'lz4' package")
        self._stream = stream
        self._compression = compression
        self._zstd = zstandard.ZstdCompressor(level=ZSTD_LEVEL) if compression == "zstd" else None
        self._records = RecordBuilder()
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk = bytearray()
        self._chunk_times: dict[int, list[int]] = {}
        self._chunk_offsets: dict[int, list[int]] = {}
        #: the StepRecords appended whole to the chunk in memory (their offsets and stamps in it)
        self._chunk_steps: list[StepRecords] = []
        self._chunk_start = self._chunk_end = 0
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._channel_counts: dict[int, int] = {}
        self._message_count = 0
        self._start_time = self._end_time = 0
        self._stream.write(_MCAP_MAGIC)
        Header(profile="", library=library).write(self._records)
        self._emit()

    def _emit(self) -> int:
        """Write the records built so far; returns the file offset where they start."""
        offset = self._stream.tell()
        self._stream.write(self._records.end())
        return offset

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        schema.write(self._records)
        self._emit()
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str]) -> int:
        channel = Channel(id=len(self._channels) + 1, topic=topic, message_encoding=message_encoding,
                          schema_id=schema_id, metadata=metadata)
        self._channels.append(channel)
        self._channel_counts[channel.id] = 0
        channel.write(self._records)
        self._emit()
        return channel.id

    def add_message(self, channel_id: int, stamp: int, data: bytes, sequence: int) -> int:
        """Append one message to the chunk in memory; returns the chunk size in bytes."""
        return self.append(channel_id, stamp, _MESSAGE_HEADER.pack(
            _OPCODE_MESSAGE, _MESSAGE_FIXED + len(data), channel_id, sequence, stamp, stamp), data)

    def append(self, channel_id: int, stamp: int, head: bytes, tail: bytes) -> int:
        """Append a packed message record, ``head`` + ``tail`` (the record header, then its
        data, split anywhere), of channel ``channel_id`` at ``stamp`` [ns] to the chunk in memory
        and index it; returns the chunk size in bytes."""
        self._note_stamp(stamp, not self._chunk)
        self._index(channel_id, stamp)
        chunk = self._chunk
        chunk += head
        chunk += tail
        self._message_count += 1
        self._channel_counts[channel_id] += 1
        return len(chunk)

    def append_step(self, stamp: int, time: float, rows: list, chunk_size: int,
                    flush: Callable[[], None]) -> None:
        """Append one ros1 message per ``(channel state, row, row bytes)`` of ``rows``, all at
        ``stamp`` [ns] = ``time`` [s]: the records :meth:`append` would make one by one, with
        ``flush()`` called wherever the chunk reaches ``chunk_size`` bytes."""
        chunk, pack = self._chunk, _TIMED_MESSAGE_HEADER.pack
        counts, chunk_times, chunk_offsets = self._channel_counts, self._chunk_times, self._chunk_offsets
        self._note_stamp(stamp, not chunk)
        last = len(rows) - 1
        for i, (state, _, data) in enumerate(rows):
            channel_id = state.mcap_id
            times = chunk_times.get(channel_id)
            if times is None:  # the channel's first message in this chunk
                self._index(channel_id, stamp)
            else:
                chunk_offsets[channel_id].append(len(chunk))
                times.append(stamp)
            chunk += pack(_OPCODE_MESSAGE, state.record_length, channel_id, state.sequence, stamp, stamp,
                          time)
            chunk += data
            state.sequence += 1
            counts[channel_id] += 1
            if len(chunk) >= chunk_size:
                flush()
                if i < last:
                    self._note_stamp(stamp, True)  # the next chunk starts with this step's next row
        self._message_count += len(rows)

    def append_records(self, stamp: int, time: float, step: StepRecords, chunk_size: int,
                       flush: Callable[[], None]) -> None:
        """:meth:`append_step` of ``step``'s rows, from its prepared records: the varying header
        fields and the row bytes are written into the records, which join the chunk in one piece.
        The step's message indexes are kept as the step's offset in the chunk and its stamp (each
        record's offset is that plus its place in the step); :meth:`flush_chunk` expands and
        counts them.
        A step at whose rows the chunk would end is appended row by row instead."""
        chunk = self._chunk
        base = len(chunk)
        if base + step.before_last >= chunk_size:
            self.append_step(stamp, time, step.rows, chunk_size, flush)
            return
        self._note_stamp(stamp, not chunk)
        records, pack_into = step.records, _STEP_FIELDS.pack_into
        for state, data, at, start, end in step.layout:
            pack_into(records, at, state.sequence, stamp, stamp, time)
            records[start:end] = data
            state.sequence += 1
        if not step.chunk_bases:  # the step's first records in this chunk
            self._chunk_steps.append(step)
        step.chunk_bases.append(base)
        step.chunk_stamps.append(stamp)
        chunk += records
        self._message_count += len(step.layout)
        if len(chunk) >= chunk_size:
            flush()

    def _index(self, channel_id: int, stamp: int) -> None:
        """Index the message of ``channel_id`` at ``stamp`` [ns] about to be appended to the chunk."""
        times = self._chunk_times.get(channel_id)
        if times is None:
            times = self._chunk_times[channel_id] = []
            self._chunk_offsets[channel_id] = []
        self._chunk_offsets[channel_id].append(len(self._chunk))
        times.append(stamp)

    def _note_stamp(self, stamp: int, first_in_chunk: bool) -> None:
        """Widen the file's and the chunk's time range to ``stamp`` [ns], for a message about to be
        appended (``first_in_chunk``: the chunk is empty)."""
        if self._message_count == 0:
            self._start_time = self._end_time = stamp
        elif stamp > self._end_time:
            self._end_time = stamp
        elif stamp < self._start_time:
            self._start_time = stamp
        if first_in_chunk:
            self._chunk_start = self._chunk_end = stamp
        elif stamp > self._chunk_end:
            self._chunk_end = stamp
        elif stamp < self._chunk_start:
            self._chunk_start = stamp

    def flush_chunk(self) -> None:
        """Write the chunk in memory (if any) with its message indexes."""
        if not self._chunk:
            return
        raw = bytes(self._chunk)
        if self._compression == "zstd":
            data = self._zstd.compress(raw)
        elif self._compression == "lz4":
            data = lz4_frame.compress(raw)
        else:
            data = raw
        Chunk(message_start_time=self._chunk_start, message_end_time=self._chunk_end,
              uncompressed_size=len(raw), uncompressed_crc=zlib.crc32(raw),
              compression=self._compression, data=data).write(self._records)
        chunk_length = self._records.count
        chunk_offset = self._emit()
        index_offsets: dict[int, int] = {}
        index_bytes = bytearray()
        index_start = chunk_offset + chunk_length
        for channel_id, pairs in sorted(self._chunk_message_indexes().items()):
            entries = pairs.tobytes()
            index_offsets[channel_id] = index_start + len(index_bytes)
            index_bytes += _INDEX_HEADER.pack(Opcode.MESSAGE_INDEX, 2 + 4 + len(entries), channel_id,
                                              len(entries))
            index_bytes += entries
        self._stream.write(bytes(index_bytes))
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=self._chunk_start, message_end_time=self._chunk_end,
            chunk_start_offset=chunk_offset, chunk_length=chunk_length,
            message_index_offsets=index_offsets, message_index_length=len(index_bytes),
            compression=self._compression, compressed_size=len(data), uncompressed_size=len(raw)))
        self._chunk.clear()
        self._chunk_times.clear()
        self._chunk_offsets.clear()
        for step in self._chunk_steps:
            for state, *_ in step.layout:
                self._channel_counts[state.mcap_id] += len(step.chunk_bases)
            step.chunk_bases.clear()
            step.chunk_stamps.clear()
        self._chunk_steps.clear()

    def _chunk_message_indexes(self) -> dict[int, np.ndarray]:
        """Per channel of the chunk in memory, its (stamp, offset in the chunk) pairs in the
        order of the offsets (the order written), as little-endian uint64."""
        parts: dict[int, list[tuple[list[int] | np.ndarray, list[int] | np.ndarray]]] = {
            channel_id: [(times, self._chunk_offsets[channel_id])]
            for channel_id, times in self._chunk_times.items()}
        for step in self._chunk_steps:
            stamps = np.asarray(step.chunk_stamps, dtype="<u8")
            heads = np.array([at - _STEP_FIELDS_AT for _, _, at, _, _ in step.layout], dtype="<u8")
            offsets = np.add.outer(np.asarray(step.chunk_bases, dtype="<u8"), heads)  # step x row
            for column, (state, _data, _at, _start, _end) in enumerate(step.layout):
                parts.setdefault(state.mcap_id, []).append((stamps, offsets[:, column]))
        indexes = {}
        for channel_id, pieces in parts.items():
            if len(pieces) == 1:
                pairs = np.empty((len(pieces[0][0]), 2), dtype="<u8")
                pairs[:, 0], pairs[:, 1] = pieces[0]
            else:
                pairs = np.concatenate([np.column_stack((np.asarray(times, dtype="<u8"),
                                                         np.asarray(offsets, dtype="<u8")))
                                        for times, offsets in pieces])
                pairs = pairs[np.argsort(pairs[:, 1], kind="stable")]
            indexes[channel_id] = pairs
        return indexes

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        Metadata(name=name, metadata=data).write(self._records)
        length = self._records.count
        offset = self._emit()
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=length, name=name))

    def finish(self) -> None:
        """Write the last chunk, the data end, the summary section, the footer and the magic."""
        self.flush_chunk()
        DataEnd(data_section_crc=0).write(self._records)
        self._emit()
        summary_start = self._stream.tell()
        summary = RecordBuilder()
        offsets: list[SummaryOffset] = []

        def group(opcode: Opcode, records: list) -> None:
            start = summary.count
            for record in records:
                record.write(summary)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + start,
                                         group_length=summary.count - start))

        statistics = Statistics(
            message_count=self._message_count, schema_count=len(self._schemas),
            channel_count=len(self._channels), attachment_count=0,
            metadata_count=len(self._metadata_indexes), chunk_count=len(self._chunk_indexes),
            message_start_time=self._start_time, message_end_time=self._end_time,
            channel_message_counts=dict(self._channel_counts))
        group(Opcode.SCHEMA, self._schemas)
        group(Opcode.CHANNEL, self._channels)
        group(Opcode.STATISTICS, [statistics])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        summary_offset_start = summary_start + summary.count
        for offset in offsets:
            offset.write(summary)
        summary_data = summary.end()
        crc = zlib.crc32(summary_data)
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 8 + 8 + 4, summary_start,
                                     summary_offset_start), crc)
        self._stream.write(summary_data)
        Footer(summary_start=summary_start, summary_offset_start=summary_offset_start,
               summary_crc=crc).write(self._records)
        self._emit()
        self._stream.write(_MCAP_MAGIC)
        self._stream.flush()


class _Channel:
    """Writer-side state of one unit channel: MCAP id, names and a reusable packing buffer."""

    def __init__(self, mcap_id: int, unit: str, names: list[str]) -> None:
        self.mcap_id = mcap_id
        self.unit = unit
        self.names = names
        self.buffer = np.zeros(len(names) + 1, dtype="<f8")
        self.count = len(names)
        #: MCAP record length of one of this channel's ros1 messages (time + one float64 per name)
        self.record_length = _MESSAGE_FIXED + 8 * (len(names) + 1)
        self.sequence = 0


class _RawChannel:
    """Writer-side state of a channel of pre-encoded messages (``add_protobuf_channel``)."""

    def __init__(self, mcap_id: int, topic: str) -> None:
        self.mcap_id = mcap_id
        self.topic = topic
        self.sequence = 0


class StepRecords:
    """The ros1 message records of one step of bound rows, laid out once: every record's header
    with its fixed fields (opcode, record length, channel) and room for its varying fields and its
    row's bytes; ``layout`` holds per row (channel state, row bytes, offset of the varying fields,
    data start, data end) and ``before_last`` the size of every record but the last.
    ``chunk_bases`` and ``chunk_stamps`` are the offsets in the writer's chunk in memory where
    this step's records were appended whole, and their stamps [ns]."""

    __slots__ = ("rows", "records", "layout", "before_last", "chunk_bases", "chunk_stamps")

    def __init__(self, rows: list[tuple[_Channel, np.ndarray, memoryview]]) -> None:
        self.rows = rows
        self.records = bytearray()
        self.layout = []
        self.chunk_bases: list[int] = []
        self.chunk_stamps: list[int] = []
        head = 0
        for state, _values, data in rows:
            head = len(self.records)
            self.records += _TIMED_MESSAGE_HEADER.pack(_OPCODE_MESSAGE, state.record_length, state.mcap_id,
                                                       0, 0, 0, 0.0)
            start = len(self.records)
            self.records += bytes(len(data))
            self.layout.append((state, data, head + _STEP_FIELDS_AT, start, len(self.records)))
        self.before_last = head


class BoundRows:
    """Rows bound once for :meth:`RunLogger.write_bound`: ``(channel state, float64 row, its bytes
    as a memoryview)`` triples, and for ros1 their :class:`StepRecords`."""

    __slots__ = ("rows", "ros1", "step")

    def __init__(self, rows: list[tuple[_Channel, np.ndarray, memoryview]], ros1: bool) -> None:
        self.rows = rows
        self.ros1 = ros1
        self.step = StepRecords(rows) if ros1 else None


class RunLogger:
    """Writes one MCAP file for one run (also a context manager; see the module docstring).

    ``metadata`` goes into the ``run`` metadata record together with the package versions
    (``version.python``, ``version.fmpy``, ...). Non-string values are stored as JSON.
    """

    def __init__(
        self,
        path: Path,
        metadata: dict[str, str],
        *,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        encoding: str = ENCODING_ROS1,
        compression: str = "zstd",
    ) -> None:
        if encoding not in (ENCODING_ROS1, ENCODING_JSON):
            raise LogError(f"unknown log encoding {encoding!r} (use 'ros1' or 'json')")
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.encoding = encoding
        self._ros1 = encoding == ENCODING_ROS1
        self._chunk_size = int(chunk_size)
        self._channels: list[_Channel] = []
        self._raw_channels: list[_RawChannel] = []
        self._topics: set[str] = set()
        self._message_count = 0
        self._last_time: float | None = None
        self._closed = False
        if compression not in ("zstd", "lz4", "none"):
            raise LogError(f"unknown compression {compression!r} (use 'zstd', 'lz4' or 'none')")
        self._file = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        self._writer = _McapFileWriter(self._file, "" if compression == "none" else compression,
                                       library="master.logging (FMI co-simulation master)")
        run = {key: _metadata_text(value) for key, value in metadata.items()}
        for key, value in _package_versions().items():
            run.setdefault(key, value)
        run["log_encoding"] = encoding
        self._writer.add_metadata(RUN_METADATA_NAME, dict(sorted(run.items())))
        self._file.flush()

    # -- channels and messages -------------------------------------------------------------
    def add_channel(self, unit: str, names: list[str], units: list[str],
                    types: list[str] | None = None, descriptions: list[str] | None = None) -> int:
        """Register the channel of one unit (topic = unit name); returns the id for ``write``.

        ``types`` (FMI type per variable: Real, Integer, Enumeration, Boolean) go into the channel
        metadata ``types``; :func:`read_log` gives Enumerations back as int64, Booleans as bool.
        ``descriptions`` (one per variable, '' for none) go into the channel metadata
        ``descriptions`` and the schema's field comments."""
        self._check_open()
        names, units = [str(n) for n in names], [str(u) for u in units]
        if types is not None and len(types) != len(names):
            raise LogError(f"unit {unit!r}: {len(names)} names but {len(types)} types")
        if descriptions is not None and len(descriptions) != len(names):
            raise LogError(f"unit {unit!r}: {len(names)} names but {len(descriptions)} descriptions")
        descriptions = [str(d) for d in descriptions] if descriptions is not None else [""] * len(names)
        if unit in self._topics:
            raise LogError(f"log channel for unit {unit!r} already exists")
        if len(names) != len(units):
            raise LogError(f"unit {unit!r}: {len(names)} names but {len(units)} units")
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise LogError(f"unit {unit!r}: duplicate variable names {duplicates}")
        if TIME_FIELD in names:
            raise LogError(f"unit {unit!r}: variable name {TIME_FIELD!r} is reserved for the step time")
        type_name = "upset_sim/" + (_TYPE_NAME_BAD.sub("_", unit) or "unit")
        if self.encoding == ENCODING_ROS1:
            schema_id = self._writer.register_schema(
                type_name, "ros1msg", ros1_schema(unit, names, units, descriptions).encode())
        else:
            schema_id = self._writer.register_schema(
                type_name, "jsonschema", json_schema(unit, names, units, descriptions).encode())
        channel_metadata = {"names": json.dumps(names), "units": json.dumps(units)}
        if types is not None:
            channel_metadata["types"] = json.dumps([str(t) for t in types])
        if any(descriptions):
            channel_metadata["descriptions"] = json.dumps(descriptions)
        mcap_id = self._writer.register_channel(unit, self.encoding, schema_id, channel_metadata)
        self._file.flush()
        self._topics.add(unit)
        self._channels.append(_Channel(mcap_id, unit, names))
        return len(self._channels) - 1

    def add_string_channel(self, unit: str, names: list[str]) -> int:
        """Register the String outputs of one unit: topic ``<unit>/strings``, JSON messages written
        only where a value changes (:meth:`write_strings`); returns the id for ``write_strings``.
        :func:`read_log` merges them into the unit's frame, held between changes."""
        self._check_open()
        topic = f"{unit}{STRINGS_SUFFIX}"
        names = [str(n) for n in names]
        if topic in self._topics:
            raise LogError(f"log channel for the strings of unit {unit!r} already exists")
        properties = {TIME_FIELD: {"type": "number", "description": "[s] simulation time"}}
        properties.update({name: {"type": "string"} for name in names})
        schema = json.dumps({"title": topic, "type": "object", "properties": properties}, sort_keys=True)
        schema_id = self._writer.register_schema("upset_sim/" + (_TYPE_NAME_BAD.sub("_", unit) or "unit")
                                                 + "_strings", "jsonschema", schema.encode())
        metadata = {"names": json.dumps(names), "types": json.dumps(["String"] * len(names)),
                    STRINGS_OF: unit}
        mcap_id = self._writer.register_channel(topic, ENCODING_JSON, schema_id, metadata)
        self._file.flush()
        self._topics.add(topic)
        self._channels.append(_Channel(mcap_id, topic, names))
        return len(self._channels) - 1

    def write_strings(self, channel: int, time: float, values: list[str]) -> None:
        """Log the String outputs of one unit at simulation time [s] (call it where they change)."""
        self._check_open()
        state = self._channels[channel]
        if len(values) != len(state.names):
            raise LogError(f"{state.unit!r}: {len(values)} values for {len(state.names)} names")
        data = json.dumps({TIME_FIELD: time, **dict(zip(state.names, map(str, values), strict=True))})
        size = self._writer.add_message(state.mcap_id, round(time * _NS_PER_S), data.encode(), state.sequence)
        state.sequence += 1
        self._message_count += 1
        if size >= self._chunk_size:
            self.flush()

    def write(self, channel: int, time: float, values: np.ndarray) -> None:
        """Log one step of one unit: ``values`` (float64, one per name) at simulation time [s]."""
        try:
            if channel < 0:
                raise IndexError(channel)
            state = self._channels[channel]
        except (IndexError, TypeError):
            self._check_open()
            raise LogError(f"unknown log channel {channel!r}") from None
        if self._closed:
            raise LogError(f"run log {self.path} is closed")
        if len(values) != state.count:
            raise LogError(f"unit {state.unit!r}: {len(values)} values for {state.count} names")
        if not time >= 0.0:
            raise LogError(f"unit {state.unit!r}: log time must be >= 0, got {time!r}")
        stamp = round(time * _NS_PER_S)
        if self._ros1 and type(values) is np.ndarray and values.dtype is _FLOAT64 and values.ndim == 1:
            # the message bytes of the buffer path below, without staging the row in the buffer
            head = _TIMED_MESSAGE_HEADER.pack(_OPCODE_MESSAGE, state.record_length, state.mcap_id,
                                              state.sequence, stamp, stamp, time)
            size = self._writer.append(state.mcap_id, stamp, head, values.tobytes())
        else:
            buffer = state.buffer
            buffer[0] = time
            buffer[1:] = values
            if self._ros1:
                data = buffer.tobytes()
            else:
                row = buffer.tolist()
                data = json.dumps(dict(zip((TIME_FIELD, *state.names), row, strict=True))).encode()
            size = self._writer.add_message(state.mcap_id, stamp, data, state.sequence)
        state.sequence += 1
        self._message_count += 1
        self._last_time = time
        if size >= self._chunk_size:
            self.flush()

    def bind_rows(self, rows: list[tuple[int, np.ndarray]]) -> BoundRows:
        """Bind ``(channel, row)`` pairs whose row buffers are written at every step (the same
        float64 arrays, refilled in place) for :meth:`write_bound`; the channels and lengths are
        checked here, once."""
        self._check_open()
        bound = []
        for channel, values in rows:
            if not (isinstance(channel, int) and 0 <= channel < len(self._channels)):
                raise LogError(f"unknown log channel {channel!r}")
            state = self._channels[channel]
            if len(values) != state.count:
                raise LogError(f"unit {state.unit!r}: {len(values)} values for {state.count} names")
            if not (type(values) is np.ndarray and values.dtype == _FLOAT64 and values.ndim == 1
                    and values.flags.c_contiguous):
                raise LogError(f"unit {state.unit!r}: a bound row must be a contiguous float64 array")
            bound.append((state, values, memoryview(values).cast("B")))  # the bytes, read at each write
        return BoundRows(bound, self._ros1)

    def write_bound(self, bound: BoundRows, time: float) -> None:
        """Log one step of every row of ``bound`` (of :meth:`bind_rows`) at simulation time [s]:
        the same messages, in the same order, as one :meth:`write` per row."""
        if not bound.ros1:
            for state, values, _ in bound.rows:
                self.write(self._channels.index(state), time, values)
            return
        if self._closed:
            raise LogError(f"run log {self.path} is closed")
        if not time >= 0.0:
            raise LogError(f"log time must be >= 0, got {time!r}")
        self._writer.append_records(round(time * _NS_PER_S), time, bound.step, self._chunk_size, self.flush)
        self._message_count += len(bound.rows)
        self._last_time = time

    # -- channels of other message encodings ------------------------------------------------
    def add_protobuf_channel(self, topic: str, descriptor_set: bytes, schema_name: str,
                             metadata: dict[str, str] | None = None) -> int:
        """Register a channel of protobuf messages; returns the id for ``write_message``.

        ``descriptor_set``: the serialized ``FileDescriptorSet`` of the message type and its
        dependencies (MCAP schema encoding ``protobuf``); ``schema_name``: the full message name.
        ``read_log`` leaves these channels out (they are not tables of unit variables)."""
        self._check_open()
        if topic in self._topics:
            raise LogError(f"log channel {topic!r} already exists")
        if not schema_name:
            raise LogError(f"protobuf channel {topic!r}: empty schema name")
        schema_id = self._writer.register_schema(schema_name, ENCODING_PROTOBUF, bytes(descriptor_set))
        mcap_id = self._writer.register_channel(topic, ENCODING_PROTOBUF, schema_id, dict(metadata or {}))
        self._file.flush()
        self._topics.add(topic)
        self._raw_channels.append(_RawChannel(mcap_id, topic))
        return len(self._raw_channels) - 1

    def write_message(self, channel: int, time: float, data: bytes) -> None:
        """Log one encoded message on a channel of ``add_protobuf_channel`` at simulation time [s]."""
        self._check_open()
        if not isinstance(channel, int) or not 0 <= channel < len(self._raw_channels):
            raise LogError(f"unknown protobuf log channel {channel!r}")
        state = self._raw_channels[channel]
        if not time >= 0.0:
            raise LogError(f"channel {state.topic!r}: log time must be >= 0, got {time!r}")
        size = self._writer.add_message(state.mcap_id, round(time * _NS_PER_S), bytes(data), state.sequence)
        state.sequence += 1
        self._message_count += 1
        if size >= self._chunk_size:
            self.flush()

    def add_metadata(self, name: str, values: dict[str, object]) -> None:
        """Write a further metadata record (``run`` and ``summary`` are the logger's own)."""
        self._check_open()
        if name in (RUN_METADATA_NAME, SUMMARY_METADATA_NAME):
            raise LogError(f"metadata record name {name!r} is reserved")
        self._writer.add_metadata(name, {str(k): _metadata_text(v) for k, v in values.items()})
        self._file.flush()

    def flush(self) -> None:
        """Write the chunk in progress and flush the file to the OS."""
        self._check_open()
        self._writer.flush_chunk()
        self._file.flush()

    # -- closing -----------------------------------------------------------------------------
    def close(self, error: str | None = None, stopped: str | None = None,
              terminated: str | None = None, interrupted: str | None = None) -> None:
        """Write the pending chunk, the ``summary`` metadata and the footer; idempotent.

        ``summary.status`` is ``failed`` (with ``error``), ``interrupted`` (a signal or the caller
        ended the run; ``interrupted`` says why and when), ``stopped`` (a stop condition ended the
        run early; ``stopped`` says which), ``terminated`` (a unit asked to end the simulation;
        ``terminated`` says which and when) or ``completed``."""
        if self._closed:
            return
        self._closed = True
        try:
            status = ("failed" if error is not None else "interrupted" if interrupted is not None
                      else "stopped" if stopped is not None
                      else "terminated" if terminated is not None else "completed")
            summary = {
                "status": status,
                "messages": str(self._message_count),
                "end_time": "" if self._last_time is None else repr(self._last_time),
            }
            if error is not None:
                summary["error"] = str(error)
            if stopped is not None:
                summary["stopped"] = str(stopped)
            if terminated is not None:
                summary["terminated"] = str(terminated)
            if interrupted is not None:
                summary["interrupted"] = str(interrupted)
            self._writer.flush_chunk()
            self._writer.add_metadata(SUMMARY_METADATA_NAME, summary)
            self._writer.finish()
        finally:
            self._file.close()

    def __enter__(self) -> RunLogger:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close(None if exc is None else f"{exc_type.__name__}: {exc}")

    def _check_open(self) -> None:
        if self._closed:
            raise LogError(f"run log {self.path} is closed")

    @property
    def closed(self) -> bool:
        return self._closed


# -- reading ---------------------------------------------------------------------------------
class _LogContents:
    """Everything read back from one MCAP file in one linear pass."""

    def __init__(self) -> None:
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.messages: dict[int, list[Message]] = {}
        self.metadata: dict[str, dict[str, str]] = {}
        self.complete = False
        self.damage: str | None = None  # where the file is damaged (None: it is not)


def _scan(path: Path | str) -> _LogContents:
    """Read every record; a file cut short (hard kill) yields everything before the cut, a damaged
    one (a corrupt chunk) everything before the damage, with a :class:`LogDamageWarning` saying where."""
    import warnings

    contents = _LogContents()
    data = Path(path).read_bytes()
    if not data.startswith(_MCAP_MAGIC):
        raise LogError(f"{path} is not an MCAP run log (it does not start with the MCAP magic bytes"
                       f"{'; the file is empty' if not data else ''})")
    stream = io.BytesIO(data)
    reader = StreamReader(stream, validate_crcs=True)
    record_start = 0
    try:
        for record in reader.records:
            if isinstance(record, Message):
                contents.messages.setdefault(record.channel_id, []).append(record)
            elif isinstance(record, Channel):
                contents.channels.setdefault(record.id, record)
            elif isinstance(record, Schema):
                contents.schemas.setdefault(record.id, record)
            elif isinstance(record, Metadata):
                contents.metadata[record.name] = dict(record.metadata)
            record_start = stream.tell()
        contents.complete = True
    except _READ_ERRORS as exc:  # keep what was read before the cut or the damage
        if not _is_truncation(exc, data):
            count = sum(len(m) for m in contents.messages.values())
            contents.damage = (f"damaged in the record at byte {record_start} of {len(data)} "
                               f"({type(exc).__name__}: {exc})")
            warnings.warn(f"run log {path} is {contents.damage}; read the {count} messages before it",
                          LogDamageWarning, stacklevel=3)
    return contents


def _is_truncation(exc: BaseException, data: bytes) -> bool:
    """True when a read error comes from a file cut short: it does not end with the MCAP magic."""
    return not data.endswith(_MCAP_MAGIC)


def _channel_frame(channel: Channel, messages: list[Message]) -> pd.DataFrame:
    """One unit's messages as a float64 DataFrame: 'time' then the variable names."""
    import pandas as pd

    names = json.loads(channel.metadata.get("names", "[]"))
    columns = [TIME_FIELD, *names]
    messages = sorted(messages, key=lambda m: (m.log_time, m.sequence))
    if channel.message_encoding == ENCODING_ROS1:
        raw = b"".join(m.data for m in messages)
        table = np.frombuffer(raw, dtype="<f8").reshape(len(messages), len(columns))
        table = table.astype(np.float64)
    elif channel.message_encoding == ENCODING_JSON:
        rows = [json.loads(m.data) for m in messages]
        table = np.array([[row[c] for c in columns] for row in rows], dtype=np.float64)
        table = table.reshape(len(messages), len(columns))
    else:
        raise LogError(f"channel {channel.topic!r}: unsupported message encoding "
                       f"{channel.message_encoding!r}")
    return pd.DataFrame(table, columns=columns)


def read_log(path: Path | str, *, time_index: bool = False) -> dict[str, pd.DataFrame]:
    """Every unit channel of a run log: unit name -> DataFrame ('time' [s] + variables).

    Reals and Integers are float64, Enumerations int64, Booleans bool (as the channel metadata
    ``types`` says); String outputs (``<unit>/strings``) are merged in as str columns, each value
    held from the time it was logged. ``frame.attrs["units"]`` maps every column to its unit
    ('' for none), ``frame.attrs["descriptions"]`` to its description ('' for none).
    ``time_index``: the time [s] is the index instead of a column."""
    contents = _scan(path)
    frames = {}
    strings = []
    for channel_id, channel in sorted(contents.channels.items()):
        if channel.message_encoding == ENCODING_PROTOBUF:  # add_protobuf_channel: not a unit table
            continue
        if STRINGS_OF in channel.metadata:
            strings.append((channel, contents.messages.get(channel_id, [])))
            continue
        frame = _channel_frame(channel, contents.messages.get(channel_id, []))
        types = json.loads(channel.metadata.get("types", "[]"))
        names = json.loads(channel.metadata.get("names", "[]"))
        for name, type_ in zip(names, types, strict=False):
            if type_ in _DTYPES:
                frame[name] = frame[name].astype(_DTYPES[type_])
        frames[channel.topic] = frame
    for channel, messages in strings:
        unit = channel.metadata[STRINGS_OF]
        if unit in frames:
            _merge_strings(frames[unit], json.loads(channel.metadata.get("names", "[]")), messages)
    channels = contents.channels.values()
    units = {c.topic: json.loads(c.metadata.get("units", "[]")) for c in channels}
    descriptions = {c.topic: json.loads(c.metadata.get("descriptions", "[]")) for c in channels}
    for unit, frame in list(frames.items()):
        names = [c for c in frame.columns if c != TIME_FIELD]
        column_units = {TIME_FIELD: "s", **dict.fromkeys(names, ""), **dict(zip(names, units.get(unit, []),
                                                                                 strict=False))}
        column_texts = {TIME_FIELD: "simulation time", **dict.fromkeys(names, ""),
                        **dict(zip(names, descriptions.get(unit, []), strict=False))}
        if time_index:
            frame = frames[unit] = frame.set_index(TIME_FIELD)
        frame.attrs["units"] = column_units
        frame.attrs["descriptions"] = column_texts
    return frames


def _merge_strings(frame: pd.DataFrame, names: list[str], messages: list[Message]) -> None:
    """Add String columns to ``frame``: each logged change held until the next ('' before the first)."""
    rows = [json.loads(m.data) for m in sorted(messages, key=lambda m: (m.log_time, m.sequence))]
    times = np.array([row[TIME_FIELD] for row in rows], dtype=np.float64)
    positions = np.searchsorted(times, frame[TIME_FIELD].to_numpy(), side="right") - 1
    for name in names:
        values = [row.get(name, "") for row in rows]
        frame[name] = [values[i] if i >= 0 else "" for i in positions]
        frame[name] = frame[name].astype(object)


def read_metadata(path: Path | str) -> dict[str, str]:
    """The run metadata merged with the closing summary.

    Keys: everything the runner passed, ``version.*``, ``log_encoding``, then ``status``
    (``completed``, ``stopped``, ``terminated``, ``failed``, or ``incomplete`` when the file was
    cut before close), ``messages``, ``end_time`` [s] and, for a failed run, ``error``; for a
    stopped one ``stopped``, for a terminated one ``terminated``.
    """
    contents = _scan(path)
    result = dict(contents.metadata.get(RUN_METADATA_NAME, {}))
    summary = contents.metadata.get(SUMMARY_METADATA_NAME)
    if summary is None:
        result["status"] = "incomplete"
    else:
        result.update(summary)
    if contents.damage is not None:
        result["damage"] = contents.damage
    return result


def read_metadata_record(path: Path | str, name: str) -> dict[str, str] | None:
    """The metadata record ``name`` of a run log (e.g. the runner's ``initialization``), or None."""
    record = _scan(path).metadata.get(name)
    return None if record is None else dict(record)


def read_run_metadata(path: Path | str) -> dict[str, str]:
    """The metadata the run was started with (no summary, no status), read through the file's
    summary index without decompressing the messages; a file cut before its summary is scanned."""
    try:
        with open(path, "rb") as stream:
            for record in SeekingReader(stream).iter_metadata():
                if record.name == RUN_METADATA_NAME:
                    return dict(record.metadata)
    except (McapError, OSError, ValueError, struct.error):
        pass
    return dict(_scan(path).metadata.get(RUN_METADATA_NAME, {}))


def _file_stem(unit: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", unit) or "unit"


def _with_unit(name: str, unit: str) -> str:
    return f"{name} [{unit}]" if unit else name


def export_csv(path: Path | str, out_dir: Path | str, units_in_header: bool = False) -> list[Path]:
    """Write one ``<unit>.csv`` per unit channel into ``out_dir``; returns the files.
    ``units_in_header``: column headers like ``angle [rad]``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for unit, frame in read_log(path).items():
        target = out / f"{_file_stem(unit)}.csv"
        units = frame.attrs["units"]
        header = [_with_unit(c, units.get(c, "")) for c in frame.columns] if units_in_header else True
        frame.to_csv(target, index=False, header=header)  # shortest round-trip repr of each float64
        files.append(target)
    return files


def export_parquet(path: Path | str, out_dir: Path | str) -> list[Path]:
    """Write one ``<unit>.parquet`` per unit channel into ``out_dir`` (each field's unit in its
    field metadata, key ``unit``); returns the files."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for unit, frame in read_log(path).items():
        target = out / f"{_file_stem(unit)}.parquet"
        _write_parquet_with_units(frame, target)
        files.append(target)
    return files


def _write_parquet_with_units(frame: pd.DataFrame, target: Path) -> None:
    """The frame as Parquet, each field's unit in its field metadata (``unit``)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    units = frame.attrs.get("units", {})
    table = pa.Table.from_pandas(frame, preserve_index=False)
    fields = [field.with_metadata({b"unit": units.get(field.name, "").encode()}) for field in table.schema]
    pq.write_table(table.cast(pa.schema(fields, metadata=table.schema.metadata)), target)


def describe(path: Path | str) -> dict[str, Any]:
    """Small overview of a log: channels with message counts, and whether the footer is there."""
    contents = _scan(path)
    return {
        "complete": contents.complete,
        "damage": contents.damage,
        "channels": {c.topic: len(contents.messages.get(i, [])) for i, c in contents.channels.items()},
    }

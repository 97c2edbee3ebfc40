"""Cost of one RunLogger.write (one unit, one step) for the candidate MCAP encodings.

A system like the full one: 7 unit channels of 40 float64 signals each, 2,000 steps (20 s at 100 Hz),
zstd chunks of the default size. For each encoding it prints microseconds per write (encode +
MCAP record + amortised chunk compression and file write), the encode-only part and the file size.
``log_bound_write_us`` is the same per message on the runner's path (a step's rows bound once and
written in one ``RunLogger.write_bound`` call). The last line is the figure of the chosen encoding
(ros1: packed float64, see master/logging.py) written one ``write`` per row, ``log_write_us``,
recorded in ``bench/results/log_encoding.json`` unless ``--no-record``.
Run: ``.venv/bin/python bench/log_encoding.py [--no-record]``.
"""

from __future__ import annotations

import argparse
import json
import struct
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run as `python bench/log_encoding.py`
from machine import describe  # noqa: E402
from recording import Figures, add_record_option  # noqa: E402

from master.logging import ENCODING_JSON, ENCODING_ROS1, RunLogger  # noqa: E402

UNITS = 7
SIGNALS = 40
STEPS = 2000
DT = 0.01


def _signals(steps: int) -> np.ndarray:
    """Smooth, distinct signals (compress like real trajectories, not like zeros)."""
    t = np.arange(steps)[:, None] * DT
    k = np.arange(SIGNALS)[None, :]
    return np.sin(0.1 * (k + 1) * t) * (k + 1) + 0.001 * k


def time_logger(encoding: str, folder: Path) -> tuple[float, int]:
    """Microseconds per write and file size for one encoding."""
    values = _signals(STEPS)
    names = [f"signal_{i}" for i in range(SIGNALS)]
    units = ["m"] * SIGNALS
    path = folder / f"{encoding}.mcap"
    start = time.perf_counter()
    with RunLogger(path, {"bench": "log_encoding"}, encoding=encoding) as log:
        channels = [log.add_channel(f"unit_{u}", names, units) for u in range(UNITS)]
        for step in range(STEPS):
            row = values[step]
            for channel in channels:
                log.write(channel, step * DT, row)
    elapsed = time.perf_counter() - start
    return elapsed / (STEPS * UNITS) * 1e6, path.stat().st_size


def time_bound_logger(folder: Path) -> float:
    """Microseconds per message of the runner's path: the 7 rows of a step bound once
    (``RunLogger.bind_rows``) and written in one ``write_bound`` per step (ros1)."""
    values = _signals(STEPS)
    names = [f"signal_{i}" for i in range(SIGNALS)]
    rows = [np.zeros(SIGNALS) for _ in range(UNITS)]
    start = time.perf_counter()
    with RunLogger(folder / "bound.mcap", {"bench": "log_encoding"}) as log:
        bound = log.bind_rows([(log.add_channel(f"unit_{u}", names, ["m"] * SIGNALS), rows[u])
                               for u in range(UNITS)])
        for step in range(STEPS):
            for row in rows:
                row[:] = values[step]
            log.write_bound(bound, step * DT)
    return (time.perf_counter() - start) / (STEPS * UNITS) * 1e6


def time_encode_only(encoding: str) -> float:
    """Microseconds to turn one row into message bytes, without the chunk and its indexes: for
    ros1 as ``RunLogger.write`` does it for a float64 row (the record header and the time in one
    ``struct`` pack, then the row's bytes), for json the row as a JSON object."""
    values = _signals(STEPS)
    names = ["time", *(f"signal_{i}" for i in range(SIGNALS))]
    header = struct.Struct("<BQHIQQd")
    start = time.perf_counter()
    for step in range(STEPS):
        t = step * DT
        row = values[step]
        if encoding == ENCODING_ROS1:
            stamp = round(t * 1e9)
            header.pack(5, 22 + 8 * (SIGNALS + 1), 1, step, stamp, stamp, t)
            row.tobytes()
        else:
            json.dumps(dict(zip(names, [t, *row.tolist()], strict=True))).encode()
    return (time.perf_counter() - start) / STEPS * 1e6


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_record_option(parser)
    args = parser.parse_args(argv)
    print(describe())
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for encoding in (ENCODING_JSON, ENCODING_ROS1):
            time_logger(encoding, Path(tmp))  # warm-up
            per_write, size = min((time_logger(encoding, Path(tmp)) for _ in range(3)),
                                  key=lambda r: r[0])
            encode = min(time_encode_only(encoding) for _ in range(3))
            results[encoding] = per_write
            print(f"{encoding:5s}: {per_write:6.2f} us/write (encode only {encode:5.2f} us), "
                  f"file {size / 1024:7.1f} KiB for {UNITS} units x {SIGNALS} signals x {STEPS} steps")
        time_bound_logger(Path(tmp))  # warm-up
        bound = min(time_bound_logger(Path(tmp)) for _ in range(3))
        print(f"ros1 bound rows (one write_bound per step of {UNITS} rows): {bound:6.2f} us/message, "
              "the row copies included")
    figures = Figures("log_encoding")
    figures.add("log_bound_write_us", bound)
    figures.add("json_ros1_ratio", results[ENCODING_JSON] / results[ENCODING_ROS1], 1)
    figures.add("log_write_us", results[ENCODING_ROS1])
    figures.finish(record=not args.no_record)


if __name__ == "__main__":
    main()

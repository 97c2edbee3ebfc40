"""A damaged run log is read up to the damage with a warning saying where; a file that is not an MCAP
log is an error saying so; ``upset report`` says what it salvaged."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.stream_reader import StreamReader

from master.logging import LogDamageWarning, LogError, RunLogger, describe, read_log, read_metadata

ROOT = Path(__file__).resolve().parents[2]
EOM = ["alpha", "beta", "phi", "theta", "psi", "gamma", "p", "q", "r", "nz", "altitude", "V_tas"]


def _write_log(path: Path, steps: int = 4000) -> None:
    """A small log of several chunks (an eom channel the run report can show)."""
    with RunLogger(path, {"scenario": "damaged"}, chunk_size=16 * 1024) as log:
        eom = log.add_channel("eom", EOM, ["rad"] * 9 + ["1", "m", "m/s"])
        for k in range(steps):
            values = np.full(len(EOM), 0.01 * np.sin(0.01 * k))
            values[-2:] = (3000.0, 120.0)
            log.write(eom, 0.01 * k, values)


@pytest.fixture()
def damaged(tmp_path) -> tuple[Path, int]:
    path = tmp_path / "run.mcap"
    _write_log(path)
    data = bytearray(path.read_bytes())
    chunks = [r for r in StreamReader(io.BytesIO(bytes(data)), emit_chunks=True).records
              if type(r).__name__ == "Chunk"]
    assert len(chunks) >= 3
    offset = data.index(chunks[2].data) + len(chunks[2].data) // 2  # a byte inside the third chunk
    data[offset] ^= 0xFF
    path.write_bytes(bytes(data))
    return path, offset


def test_a_damaged_chunk_is_read_up_to_the_damage_with_a_warning_giving_where(damaged):
    path, offset = damaged
    with pytest.warns(LogDamageWarning, match=r"damaged in the record at byte \d+ of \d+") as caught:
        frames = read_log(path)
    where = int(str(caught[0].message).split("at byte ")[1].split(" ")[0])
    assert where < offset
    assert 0 < len(frames["eom"]) < 4000  # the chunks before the damage
    assert np.all(np.diff(frames["eom"]["time"]) > 0)
    with pytest.warns(LogDamageWarning):
        assert "damaged" in read_metadata(path)["damage"]
    with pytest.warns(LogDamageWarning):
        assert describe(path)["damage"] is not None


def test_an_intact_log_has_no_damage(tmp_path):
    path = tmp_path / "run.mcap"
    _write_log(path, 100)
    assert describe(path)["damage"] is None and "damage" not in read_metadata(path)


@pytest.mark.parametrize("content", [b"", b"time,alpha\n0,1\n"], ids=["empty", "csv"])
def test_a_file_that_is_not_mcap_is_an_error_saying_so(tmp_path, content):
    path = tmp_path / "not_a_log.mcap"
    path.write_bytes(content)
    with pytest.raises(LogError, match=rf"{path} is not an MCAP run log"):
        read_log(path)


def test_upset_report_says_what_it_salvaged_from_a_damaged_log(damaged, tmp_path):
    path, _ = damaged
    command = [sys.executable, "-m", "analysis.report", str(path), "--out", str(tmp_path / "r.html")]
    done = subprocess.run(command, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "upset report: warning: run log" in done.stderr and "what was salvaged" in done.stderr
    assert "Traceback" not in done.stderr
    assert "what precedes the damage is shown" in (tmp_path / "r.html").read_text()


def test_upset_report_of_a_file_that_is_not_mcap_says_so(tmp_path):
    path = tmp_path / "notes.mcap"
    path.write_text("hello")
    done = subprocess.run([sys.executable, "-m", "analysis.report", str(path)], capture_output=True,
                          text=True, timeout=300, cwd=ROOT)
    assert done.returncode == 1
    assert done.stderr.strip() == f"upset report: {path} is not an MCAP run log (it does not start with " \
        "the MCAP magic bytes)"

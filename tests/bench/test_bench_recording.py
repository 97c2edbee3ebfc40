"""A benchmark's figures: printed as key: value lines, recorded with the machine stamp unless --no-record."""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[2] / "bench"
sys.path.insert(0, str(BENCH))

import machine  # noqa: E402
import recording  # noqa: E402


def sample() -> recording.Figures:
    figures = recording.Figures("sample")
    figures.add("sample_us", 12.345, 1)
    figures.add("sample_ratio", 1.8)
    return figures


def test_recorded_file_holds_the_printed_figures_and_the_stamp(tmp_path, capsys):
    path = sample().finish(record=True, folder=tmp_path)
    assert path == tmp_path / "sample.json"
    lines = capsys.readouterr().out.splitlines()
    assert lines[-2:] == ["sample_us: 12.3", "sample_ratio: 1.80"]
    document = json.loads(path.read_text(encoding="utf-8"))
    assert document["benchmark"] == "sample"
    assert document["figures"] == {"sample_us": 12.3, "sample_ratio": 1.8}
    stamp_keys = {"architecture", "cpu", "cores", "load_average", "python", "commit", "date"}
    assert set(document["stamp"]) == stamp_keys
    assert len(document["stamp"]["load_average"]) == 3


def test_no_record_prints_the_figures_and_writes_nothing(tmp_path, capsys):
    assert sample().finish(record=False, folder=tmp_path) is None
    assert capsys.readouterr().out.splitlines()[-1] == "sample_ratio: 1.80"
    assert list(tmp_path.iterdir()) == []


def test_no_record_option():
    parser = argparse.ArgumentParser()
    recording.add_record_option(parser)
    assert parser.parse_args(["--no-record"]).no_record
    assert not parser.parse_args([]).no_record


def test_stamp_names_the_checkout_commit_and_the_date():
    stamp = machine.stamp()
    assert re.fullmatch(r"[0-9a-f]{7,}(\+modified)?", stamp["commit"])
    assert re.fullmatch(r"\d{4}-\d\d-\d\d \d\d:\d\d UTC", stamp["date"])
    assert stamp["cores"] >= 1 and stamp["python"].count(".") == 2


def test_commit_outside_a_checkout_is_unknown(tmp_path):
    assert machine.git_commit(tmp_path) == "unknown"

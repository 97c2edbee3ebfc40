"""The figures of one benchmark run: printed as ``key: value`` lines and recorded as JSON.

A benchmark collects its figures with :meth:`Figures.add` and ends with :meth:`Figures.finish`,
which writes ``bench/results/<benchmark>.json`` (the figures, the options and the machine stamp
of :func:`machine.stamp`) unless ``--no-record`` was given, then prints the ``key: value`` lines,
so they stay the last lines of the output. ``bench/table.py`` turns the recorded files into the
figures table of bench/README.md.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from machine import stamp

RESULTS_DIR = Path(__file__).resolve().parent / "results"


def add_record_option(parser: argparse.ArgumentParser) -> None:
    """The ``--no-record`` option: print the figures only (quick tries)."""
    parser.add_argument("--no-record", action="store_true",
                        help="print the figures only; do not write bench/results/<benchmark>.json")


def result_path(benchmark: str, folder: Path = RESULTS_DIR) -> Path:
    return folder / f"{benchmark}.json"


class Figures:
    """The ``key: value`` figures of one run of ``benchmark``, in the order they were added."""

    def __init__(self, benchmark: str) -> None:
        self.benchmark = benchmark
        self.values: dict[str, float] = {}
        self._printed: dict[str, str] = {}

    def add(self, key: str, value: float, digits: int = 2) -> None:
        """One figure, rounded to ``digits`` decimals as it is printed and recorded."""
        text = f"{value:.{digits}f}"
        self._printed[key] = text
        self.values[key] = float(text)

    def record(self, options: list[str] | None = None) -> dict[str, object]:
        """The JSON document of this run."""
        return {"benchmark": self.benchmark, "figures": dict(self.values),
                "options": list(sys.argv[1:] if options is None else options), "stamp": stamp()}

    def write(self, folder: Path = RESULTS_DIR, options: list[str] | None = None) -> Path:
        folder.mkdir(parents=True, exist_ok=True)
        path = result_path(self.benchmark, folder)
        path.write_text(json.dumps(self.record(options), indent=2) + "\n", encoding="utf-8")
        return path

    def finish(self, record: bool, folder: Path = RESULTS_DIR) -> Path | None:
        """Write the result file (when ``record``), then print the ``key: value`` lines."""
        path = self.write(folder) if record else None
        print(f"recorded in {path}" if path else "not recorded (--no-record)")
        for key, text in self._printed.items():
            print(f"{key}: {text}")
        return path

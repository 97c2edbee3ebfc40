"""bench/README.md's figures table is what bench/table.py makes of the committed bench/results/*.json."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench"
sys.path.insert(0, str(BENCH))

import table  # noqa: E402

STAMP_KEYS = {"architecture", "cpu", "cores", "load_average", "python", "commit", "date"}
HELPERS = {"machine.py", "recording.py", "table.py"}


def benchmark_scripts() -> list[Path]:
    return sorted(p for p in BENCH.glob("*.py") if p.name not in HELPERS)


def is_figure(value: object) -> bool:
    """A number, or a documented [low, high] range of a transcribed result."""
    if isinstance(value, list):
        return len(value) == 2 and all(isinstance(v, int | float) for v in value) and value[0] <= value[1]
    return isinstance(value, int | float) and not isinstance(value, bool)


def test_readme_table_is_generated_from_the_committed_results():
    text = table.README.read_text(encoding="utf-8")
    assert text == table.with_table(text, table.render(table.load_results())), (
        "bench/README.md differs from bench/results/*.json: run .venv/bin/python bench/table.py")
    assert table.main(["--check"]) == 0


def test_every_benchmark_has_a_committed_result_with_its_stamp():
    paths = table.RESULTS_DIR.glob("*.json")
    results = {path.stem: json.loads(path.read_text(encoding="utf-8")) for path in paths}
    assert set(results) | set(table.AWAITING) == {p.stem for p in benchmark_scripts()}
    assert not set(results) & set(table.AWAITING), "a benchmark with a committed result awaits no more"
    for name, result in results.items():
        assert result["benchmark"] == name
        assert result["figures"] and all(is_figure(v) for v in result["figures"].values()), name
        assert set(result["stamp"]) >= STAMP_KEYS, name
        if result["stamp"]["commit"] != "unknown":
            assert len(result["stamp"]["commit"].split("+")[0]) >= 7, name


def test_every_target_is_a_figure_its_benchmark_records():
    for target in table.TARGETS:
        source = (BENCH / f"{target.benchmark}.py").read_text(encoding="utf-8")
        assert f'Figures("{target.benchmark}")' in source, target
        per_unit = ((target.key.startswith("unit_") and 'f"unit_{name}_us"' in source)
                    or any(target.key.endswith(suffix) and f'f"{{name}}{suffix}"' in source
                           for suffix in ("_fmu_us", "_in_process_us")))
        assert f'"{target.key}"' in source or per_unit, target


def test_every_benchmark_records_unless_asked_not_to():
    for script in benchmark_scripts():
        source = script.read_text(encoding="utf-8")
        assert "add_record_option(parser)" in source, script.name
        assert "figures.finish(record=not args.no_record)" in source, script.name


def result(figures: dict, benchmark: str = "aero_eval") -> dict:
    stamp = {"architecture": "x86_64", "cpu": "Test CPU", "cores": 2, "load_average": [0.5, 0.25, 1.0],
             "python": "3.11.7", "commit": "abcdef0", "date": "2026-12-20 10:00 UTC"}
    return {"benchmark": benchmark, "figures": figures, "options": [], "stamp": stamp}


def test_rows_say_whether_each_target_is_met():
    text = table.render([result({"aero_eval_us": 14.0, "aero_fmu_us": 41.5, "extra": 3.0})])
    assert "| aero_eval | `aero_eval_us` | 14 | <= 15 | met |" in text
    assert "| aero_eval | `aero_fmu_us` | 41.5 | <= 40 | **not met** |" in text
    assert "| aero_eval | `extra` | 3 |  |  |" in text
    machine = ("| aero_eval | Test CPU (x86_64), 2 cores | 0.5 0.25 1 | 3.11.7 | abcdef0 | "
               "2026-12-20 10:00 UTC |")
    assert machine in text


def test_a_target_figure_without_a_record_is_listed_as_not_recorded():
    text = table.render([result({"aero_eval_us": 14.0})])
    assert "| aero_eval | `aero_fmu_us` | not recorded | <= 40 | |" in text


def test_a_documented_range_meets_a_target_only_at_its_worse_end():
    speedup = next(t for t in table.TARGETS if t.key == "campaign_speedup_2w")
    ratio = next(t for t in table.TARGETS if t.key == "jsbsim_ratio")
    assert speedup.met([1.8, 2.0]) and not speedup.met([1.7, 2.0])
    assert ratio.met([12.0, 20.0]) and not ratio.met([12.0, 21.0])
    assert table.number([18.7, 25.0]) == "18.7-25"


def test_results_are_listed_in_the_pages_order(tmp_path):
    assert table.load_results(tmp_path) == []
    for name in ("trim_time", "zz_new", "closed_loop", "aa_new"):
        (tmp_path / f"{name}.json").write_text(json.dumps(result({}, name)), encoding="utf-8")
    names = [r["benchmark"] for r in table.load_results(tmp_path)]
    assert names == ["closed_loop", "trim_time", "aa_new", "zz_new"]


def test_the_table_replaces_only_what_is_between_the_markers():
    text = f"intro\n{table.BEGIN}\nold table\n{table.END}\noutro\n"
    assert table.with_table(text, "new") == f"intro\n{table.BEGIN}\nnew\n{table.END}\noutro\n"
    with pytest.raises(ValueError, match="needs the lines"):
        table.with_table("no markers\n", "new")


@pytest.mark.parametrize("script", [p.name for p in benchmark_scripts()])
def test_every_benchmark_imports_and_shows_its_options(script):
    """A benchmark whose imports broke (a module moved) fails here, not at measuring time."""
    done = subprocess.run([sys.executable, str(BENCH / script), "--help"], capture_output=True,
                          text=True, timeout=120, cwd=BENCH.parent)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "usage" in done.stdout.lower()

"""scripts/scenario_tables.py: README's tables of what the scenarios fly sit between its markers,
one row per scenario, and the script rewrites only what lies between them."""

from __future__ import annotations

import sys
from pathlib import Path

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"
sys.path.insert(0, str(SCRIPTS))

import scenario_tables  # noqa: E402


def table_lines(which: str) -> list[str]:
    text = scenario_tables.README.read_text(encoding="utf-8")
    begin, end = scenario_tables.BEGIN.format(which), scenario_tables.END.format(which)
    return text.split(begin, 1)[1].split(end, 1)[0].strip().splitlines()


def test_the_readme_tables_have_a_row_for_every_scenario_they_fly():
    assert len(table_lines("scenarios")) == 2 + len(scenario_tables.SCENARIO_ROWS)
    assert len(table_lines("variants")) == 2 + 6
    for name in scenario_tables.SCENARIO_ROWS:
        assert (scenario_tables.SCENARIOS / f"{name}.toml").is_file()


def test_the_script_replaces_only_the_lines_between_the_markers():
    begin, end = scenario_tables.BEGIN.format("x"), scenario_tables.END.format("x")
    text = f"before\n{begin}\n| old |\n{end}\nafter\n"
    assert scenario_tables.replaced(text, "x", ["| new |"]) == f"before\n{begin}\n| new |\n{end}\nafter\n"

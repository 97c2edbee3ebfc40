"""One range per signal: upset_common.signals, docs/icd.md "Signal ranges" and every built FMU agree.

The table in the ICD is parsed and compared with ``SIGNALS``; each unit's modelDescription is
read and every input carrying a listed signal must declare the same unit, min, max and start, so
a value one unit accepts is accepted by every unit that reads it. The start values are one flight
condition (CR-2144 FC2 power approach at 300 m): its ISA density and speed of sound are checked
against the atmosphere core.
"""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path

import pytest
from fmpy import read_model_description

from upset_atmosphere.isa import isa
from upset_common.physics import DEG
from upset_common.signals import DEFAULT_FLIGHT_CONDITION, SIGNALS

ICD = Path(__file__).resolve().parents[2] / "docs" / "icd.md"
UNITS = ("aero", "atmosphere", "controls", "eom", "mda", "pilot", "propulsion")


def _number(text: str) -> float:
    """A table cell: a number, ``N deg``, ``pi``, ``pi/2``, ``2 pi`` with an optional sign."""
    text = text.strip()
    sign = -1.0 if text.startswith("-") else 1.0
    body = text.lstrip("-").strip()
    named = {"pi": math.pi, "pi/2": 0.5 * math.pi, "2 pi": 2 * math.pi}
    if body in named:
        return sign * named[body]
    if body.endswith("deg"):
        return sign * float(body.removesuffix("deg")) * DEG
    return sign * float(body)


def _names(cell: str) -> list[str]:
    """Signal names of a cell: ``a b c`` or ``x_1 .. x_12``."""
    tokens = cell.strip().strip("`").split()
    if len(tokens) == 3 and tokens[1] == "..":
        stem, first = tokens[0].rsplit("_", 1)
        last = tokens[2].rsplit("_", 1)[1]
        return [f"{stem}_{n}" for n in range(int(first), int(last) + 1)]
    return tokens


def icd_ranges() -> dict[str, tuple[str, float, float, float]]:
    """The ICD's "Signal ranges" table: name -> (unit, low, high, start)."""
    section = ICD.read_text().split("## Signal ranges", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| `")]
    table = {}
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        names, unit, low, high, start = cells
        for name in _names(names):
            assert name not in table, f"docs/icd.md lists '{name}' twice"
            table[name] = (unit, _number(low), _number(high), _number(start))
    return table


def _close(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-9)


def test_the_icd_table_and_the_signal_table_agree():
    documented = icd_ranges()
    assert sorted(documented) == sorted(SIGNALS), "signals in one table only: " + \
        str(sorted(set(documented) ^ set(SIGNALS)))
    for name, (unit, low, high, start) in documented.items():
        signal = SIGNALS[name]
        assert unit == signal.unit, f"{name}: unit {unit} in docs/icd.md, {signal.unit} in signals.py"
        for what, doc, code in (("low", low, signal.low), ("high", high, signal.high),
                                ("start", start, signal.start)):
            assert _close(doc, code), f"{name}: {what} {doc} in docs/icd.md, {code} in signals.py"


def test_a_disagreement_is_found(monkeypatch, tmp_path):
    text = ICD.read_text().replace("| `V_tas` | m/s | 0 | 450 |", "| `V_tas` | m/s | 0 | 1000 |")
    changed = tmp_path / "icd.md"
    changed.write_text(text)
    monkeypatch.setattr(sys.modules[__name__], "ICD", changed)
    with pytest.raises(AssertionError, match="V_tas: high 1000"):
        test_the_icd_table_and_the_signal_table_agree()


@pytest.mark.parametrize("unit", UNITS)
def test_every_input_carrying_a_signal_declares_its_range_and_start(build_fmu, unit):
    model = read_model_description(str(build_fmu(unit)))
    checked = 0
    for variable in model.modelVariables:
        if variable.causality != "input" or variable.name not in SIGNALS:
            continue
        signal = SIGNALS[variable.name]
        where = f"{unit}.{variable.name}"
        assert (variable.unit or "1") == signal.unit, where
        assert _close(float(variable.min), signal.low) and _close(float(variable.max), signal.high), where
        assert _close(float(variable.start), signal.start), where
        checked += 1
    assert checked > 0


def test_the_default_flight_condition_is_isa_at_its_height():
    condition = DEFAULT_FLIGHT_CONDITION
    state = isa(condition.height)
    assert condition.rho == pytest.approx(state.density, rel=1e-5)
    assert condition.speed_of_sound == pytest.approx(state.speed_of_sound, rel=1e-5)
    assert condition.V_tas == pytest.approx(278 * 0.3048)
    assert re.search(r"VT 278 ft/s, alpha 5.7 deg", ICD.read_text())

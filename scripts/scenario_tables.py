"""Fly every scenario as committed and write README.md's two tables of what they fly.

The first table flies scenarios/s1..s7 with aero ``enhanced``, the second s1..s6 with the roll
model as the thesis flew it (``aero_asym = 1``, no turbulence) and with ``original_extrapolate``:
full durations, trimmed, one process (about five minutes). The tables sit between the
``scenario-table`` marker comments; ``--check`` compares them instead of writing (exit 1 on a
difference), ``--out DIR`` keeps the logs (default: a temporary folder).

Run: ``.venv/bin/python scripts/scenario_tables.py [--check] [--out DIR]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from analysis.display_units import to_display  # noqa: E402
from upset import api  # noqa: E402
from upset.metrics import criteria_from_log  # noqa: E402

README = ROOT / "README.md"
SCENARIOS = ROOT / "scenarios"
#: scenario file stem -> (table label, what the thesis (or, for s7, the accident report) describes)
SCENARIO_ROWS = {
    "s1_nagoya_deep_stall": ("s1 Nagoya deep stall", "pitch > 50 deg, alpha 60-65 deg"),
    "s2_gthof_stall": ("s2 G-THOF stall", "alpha < 30 deg"),
    "s3_stansted_roll": ("s3 Stansted roll", "bank to about 90 deg in the climb"),
    "s4_pittsburgh_rudder": ("s4 Pittsburgh rudder", "bank 39-66 deg, about 1,500 ft lost"),
    "s5_charlotte_microburst": ("s5 Charlotte microburst", "windshear on approach, go-around"),
    "s6_pilot_induced_stall": ("s6 pilot-induced stall", "stall while tracking a pitch profile, aft CG"),
    "s7_china_airlines_006": ("s7 China Airlines 006", "engine 4 out at FL410, roll right and dive"),
}
#: The variants of the second table (s1-s6) and the values they are flown with.
ROLL = {"aero.variant": "roll", "aero.aero_asym": 1, "atmosphere.turbulence_model": 0}
ORIGINAL = {"aero.variant": "original_extrapolate"}
#: The lowest height above ground is shown beside the altitude lost below this height [ft].
LOW_PASS_FT = 1000.0
BEGIN, END = "<!-- scenario-table:{} begin (scripts/scenario_tables.py) -->", "<!-- scenario-table:{} end -->"


def deg(radians: float) -> float:
    return to_display(radians, "rad")[0]


def fly(name: str, out: Path, values: dict[str, object], tag: str):
    """(summary, flight) of scenario ``name`` flown with ``values``."""
    log = out / f"{name}_{tag}.mcap"
    api.run(SCENARIOS / f"{name}.toml", log, values=values)
    print(f"flown {name} ({tag})", file=sys.stderr)
    flight = api.flight(log)    # the log read once: the summary with the scenario's criteria from it
    return flight.summary(criteria_from_log(api.read_metadata(log))), flight


def recovered(summary) -> str:
    return f"at {summary.recovery_time:.1f} s" if summary.recovered else "no"


def altitude_lost(summary, flight) -> str:
    text = f"{summary.altitude_lost:,.0f} m"
    lowest_ft = float(flight["altitude"].min()) / 0.3048
    return text + (f" (lowest {lowest_ft:,.0f} ft)" if lowest_ft < LOW_PASS_FT else "")


def scenario_table(out: Path) -> list[str]:
    lines = ["| scenario | thesis description | peak alpha | pitch max / min | max bank | nz range | "
             "altitude lost | recovered |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, (label, described) in SCENARIO_ROWS.items():
        s, flight = fly(name, out, {}, "enhanced")
        theta = flight["theta"]
        lines.append(f"| {label} | {described} | {deg(s.peak_alpha):.1f} deg | "
                     f"{deg(float(theta.max())):.1f} / {deg(float(theta.min())):.1f} deg | "
                     f"{deg(s.max_bank):.0f} deg | {s.nz_min:.2f}-{s.nz_max:.2f} g | "
                     f"{altitude_lost(s, flight)} | {recovered(s)} |")
    return lines


def variant_table(out: Path) -> list[str]:
    lines = ["| scenario | roll: peak alpha / beta | roll: max bank, lost | roll: recovered | "
             "original: peak alpha, max bank | original: lost, recovered |",
             "| --- | --- | --- | --- | --- | --- |"]
    for name in list(SCENARIO_ROWS)[:6]:
        roll, roll_flight = fly(name, out, ROLL, "roll")
        original, _ = fly(name, out, ORIGINAL, "original")
        beta = deg(float(abs(roll_flight["beta"]).max()))
        lines.append(f"| {name.split('_')[0]} | {deg(roll.peak_alpha):.1f} / {beta:.1f} deg | "
                     f"{deg(roll.max_bank):.0f} deg, {roll.altitude_lost:,.0f} m | {recovered(roll)} | "
                     f"{deg(original.peak_alpha):.1f} deg, {deg(original.max_bank):.0f} deg | "
                     f"{original.altitude_lost:,.0f} m, {recovered(original)} |")
    return lines


def replaced(text: str, which: str, lines: list[str]) -> str:
    """``text`` with the lines between the ``which`` markers replaced by ``lines``."""
    begin, end = BEGIN.format(which), END.format(which)
    if begin not in text or end not in text:
        raise SystemExit(f"{README}: the markers '{begin}' and '{end}' are missing")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return head + begin + "\n" + "\n".join(lines) + "\n" + end + tail


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare the README's tables, do not write")
    parser.add_argument("--out", type=Path, help="keep the run logs in this folder")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as scratch:
        out = args.out or Path(scratch)
        out.mkdir(parents=True, exist_ok=True)
        tables = {"scenarios": scenario_table(out), "variants": variant_table(out)}
    text = README.read_text()    # read after the flights: an edit made meanwhile is kept
    new = text
    for which, lines in tables.items():
        new = replaced(new, which, lines)
    if args.check:
        if new != text:
            print("README.md: the scenario tables differ from what the scenarios fly", file=sys.stderr)
            return 1
        return 0
    README.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())

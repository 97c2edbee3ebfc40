"""Scenario files: unit conversion, every validation error path, the documented example."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from upset.scenario import (
    Event,
    ScenarioError,
    Stop,
    TimeTable,
    dump_scenario,
    field_lines,
    load_scenario,
    parse_quantity,
)

PROJECT_ROOT = Path(__file__).resolve().parents[2]

MINIMAL = """\
[scenario]
name = "test"
duration = "10 s"
step = "0.01 s"
"""


def _write(tmp_path: Path, text: str, name: str = "case.toml", system: bool = True) -> Path:
    if system:
        (tmp_path / "systems").mkdir(exist_ok=True)
        (tmp_path / "systems" / "default.ssd").write_text("<ssd/>")
    path = tmp_path / name
    path.write_text(text)
    return path


def _errors(tmp_path: Path, text: str, **kwargs) -> list:
    path = _write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, **kwargs)
    for issue in info.value.issues:
        assert issue.file == str(path)
    return info.value.issues


def _line(text: str, fragment: str) -> int:
    """1-based line of the first line containing fragment."""
    return next(k for k, line in enumerate(text.splitlines(), 1) if fragment in line)


def _one(issues: list, field: str):
    found = [issue for issue in issues if issue.field == field]
    assert found, f"no issue for {field}: {[str(i) for i in issues]}"
    return found[0]


# -- units ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "si", "dimension"),
    [
        ("150 kt", 77.1667, "speed"),  # 1 kt = 1852 m / 3600 s
        ("1000 ft", 304.8, "length"),
        ("-3 deg", -0.0523599, "angle"),
        ("0.5 rad", 0.5, "angle"),
        ("3 m", 3.0, "length"),
        ("3 m/s", 3.0, "speed"),
        ("-500 ft/min", -2.54, "speed"),
        ("12 s", 12.0, "time"),
        ("1.5 min", 90.0, "time"),
        ("564000 lb", 255826.1, "mass"),
        ("1 slug", 14.5939, "mass"),  # lbf s2/ft
        ("5 kg", 5.0, "mass"),
        ("25 %", 0.25, "fraction"),
        ("2.5 g", 2.5, "load factor"),
        ("7 N", 7.0, "force"),
        ("1 lbf", 4.44822, "force"),
        ("10 deg/s", 0.174533, "angular rate"),
        ("0.2 rad/s", 0.2, "angular rate"),
        ("1e3 ft", 304.8, "length"),
    ],
)
def test_quantity_conversion_to_si(text, si, dimension):
    value, got = parse_quantity(text)
    assert value == pytest.approx(si, rel=1e-5)
    assert got == dimension


def test_numbers_are_si_and_strings_converted_in_sections(tmp_path):
    text = MINIMAL + '[initial]\nairspeed = "150 kt"\nflight_path = -0.05\naltitude = 100\n'
    scenario = load_scenario(_write(tmp_path, text))
    assert scenario.initial["airspeed"] == pytest.approx(77.1667, rel=1e-5)
    assert scenario.initial["flight_path"] == -0.05
    assert scenario.initial["altitude"] == 100.0
    assert scenario.duration == 10.0 and scenario.step == 0.01
    assert scenario.seed == 0 and scenario.description == ""
    assert scenario.system_path == (tmp_path / "systems" / "default.ssd").resolve()


def test_parameter_values_numbers_quantities_strings_and_json(tmp_path):
    text = MINIMAL + """
[parameters.aero]
variant = "enhanced"
aero_asym = -1
cg_frac_mac = "30 %"
[parameters.pilot]
reaction_delay = "1.5 s"
recovery_enabled = true
script = { column = [[0, 0.0], [10, -0.5]] }
gains = [1.0, 2.0]
"""
    scenario = load_scenario(_write(tmp_path, text))
    aero, pilot = scenario.parameters["aero"], scenario.parameters["pilot"]
    assert aero["variant"] == "enhanced"
    assert aero["aero_asym"] == -1 and isinstance(aero["aero_asym"], int)
    assert aero["cg_frac_mac"] == pytest.approx(0.30)
    assert pilot["reaction_delay"] == 1.5
    assert pilot["recovery_enabled"] is True
    assert pilot["script"] == '{"column": [[0, 0.0], [10, -0.5]]}'
    assert pilot["gains"] == "[1.0, 2.0]"


def test_timetable_unit_step_interpolation_and_event_order(tmp_path):
    text = MINIMAL + """
[[timetable]]
target = "controls.wheel"
interpolation = "step"
unit = "deg"
points = [[0, 0], [2, 90]]
[[event]]
time = "5 s"
target = "propulsion.engine_failed_1"
value = true
[[event]]
time = 1.0
target = "controls.jam"
value = "12 deg"
"""
    scenario = load_scenario(_write(tmp_path, text))
    assert scenario.timetables == [
        TimeTable("controls", "wheel", [0.0, 2.0], [0.0, math.pi / 2], "step")]
    assert scenario.events == [
        Event(1.0, "controls", "jam", pytest.approx(math.radians(12))),
        Event(5.0, "propulsion", "engine_failed_1", 1),
    ]


# -- errors: file and syntax -----------------------------------------------------------------------
def test_missing_scenario_file(tmp_path):
    with pytest.raises(ScenarioError, match="scenario file not found") as info:
        load_scenario(tmp_path / "nope.toml")
    assert str(tmp_path / "nope.toml") in str(info.value)


def test_toml_syntax_error_has_file_and_line(tmp_path):
    text = MINIMAL + "seed = = 3\n"
    issues = _errors(tmp_path, text)
    assert len(issues) == 1
    assert issues[0].line == 5
    assert "TOML syntax error" in issues[0].message
    assert re.match(rf"{re.escape(str(tmp_path))}/case.toml:5: TOML syntax error", str(issues[0]))


def test_toml_error_at_end_of_document_has_a_line(tmp_path):
    issues = _errors(tmp_path, MINIMAL + 'description = "unterminated\n')
    assert issues[0].line is not None and "TOML syntax error" in issues[0].message


def test_missing_system_file_and_check_files_switch(tmp_path):
    text = MINIMAL.replace('name = "test"', 'name = "test"\nsystem = "systems/other.ssd"')
    issue = _one(_errors(tmp_path, text), "scenario.system")
    assert "not found" in issue.message and issue.line == 3
    assert load_scenario(tmp_path / "case.toml", check_files=False).system_path.name == "other.ssd"


# -- errors: unknown names --------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "field", "fragment", "suggestion"),
    [
        (MINIMAL + "[recovry]\nbank_max = 1.0\n", "recovry", "[recovry]", "recovery"),
        (MINIMAL.replace("duration", "durration"), "scenario.durration", "durration", "duration"),
        (MINIMAL + '[initial]\naltitud = "1000 ft"\n', "initial.altitud", "altitud", "altitude"),
        (MINIMAL + '[recovery]\nhold_tim = "5 s"\n', "recovery.hold_tim", "hold_tim", "hold_time"),
        (MINIMAL + '[[event]]\ntime = 1\ntarget = "a.b"\nvalue = 1\nvalu = 2\n', "event[0].valu", "valu ",
         "value"),
        (MINIMAL + '[[timetable]]\ntarget = "a.b"\npoints = [[0, 1]]\ninterp = "linear"\n',
         "timetable[0].interp", "interp", "interpolation"),
        (MINIMAL + '[log]\ninput = ["a.b"]\n', "log.input", "input", "inputs"),
    ],
)
def test_unknown_key_reports_line_and_nearest_name(tmp_path, text, field, fragment, suggestion):
    issue = _one(_errors(tmp_path, text), field)
    assert issue.line == _line(text, fragment)
    assert issue.suggestion == suggestion
    assert f"did you mean '{suggestion}'" in str(issue)


def test_unknown_unit_suggests_nearest_unit(tmp_path):
    text = MINIMAL + '[recovery]\nhold_time = "5 sec"\nbank_max = "45 degs"\n'
    issues = _errors(tmp_path, text)
    hold = _one(issues, "recovery.hold_time")
    assert "unknown unit 'sec'" in hold.message and hold.suggestion == "s"
    assert hold.line == _line(text, "hold_time")
    assert _one(issues, "recovery.bank_max").suggestion == "deg"


def test_unknown_unit_in_parameter_and_timetable_unit(tmp_path):
    text = MINIMAL + ('[parameters.controls]\nrunaway = "12 sec"\n'
                      '[[timetable]]\ntarget = "a.b"\nunit = "knots"\npoints = [[0, 1]]\n')
    issues = _errors(tmp_path, text)
    assert _one(issues, "parameters.controls.runaway").suggestion == "s"
    assert _one(issues, "parameters.controls.runaway").line == _line(text, "runaway")
    assert _one(issues, "timetable[0].unit").suggestion == "kt"


# -- errors: types, dimensions, ranges --------------------------------------------------------------
@pytest.mark.parametrize(
    ("replace", "field", "message"),
    [
        (('name = "test"', "name = 5"), "scenario.name", "expected a string"),
        (('name = "test"', 'name = "my run/1"'), "scenario.name", "names the log"),
        (('step = "0.01 s"', 'step = "0.01 s"\nseed = 1.5'), "scenario.seed", "expected an integer"),
        (('step = "0.01 s"', 'step = "0.01 s"\nseed = "1"'), "scenario.seed", "expected an integer"),
        (('step = "0.01 s"', 'step = "0.01 s"\nseed = -1'), "scenario.seed", "outside"),
        (('duration = "10 s"', 'duration = "10 ft"'), "scenario.duration", "is a length, expected a time"),
        (('duration = "10 s"', "duration = 0"), "scenario.duration", "must be positive"),
        (('duration = "10 s"', 'duration = "-5 s"'), "scenario.duration", "must be positive"),
        (('step = "0.01 s"', "step = 0"), "scenario.step", "must be positive"),
        (('step = "0.01 s"', 'step = "20 s"'), "scenario.step", "longer than the duration"),
        (('duration = "10 s"', 'duration = "ten s"'), "scenario.duration", "not a quantity"),
        (('duration = "10 s"', 'duration = "10"'), "scenario.duration", "has no unit"),
        (('duration = "10 s"', "duration = [10]"), "scenario.duration", "expected a number"),
        (('duration = "10 s"', "duration = true"), "scenario.duration", "expected a number"),
        (('duration = "10 s"', "duration = nan"), "scenario.duration", "finite"),
    ],
)
def test_scenario_section_value_errors(tmp_path, replace, field, message):
    text = MINIMAL.replace(*replace)
    issue = _one(_errors(tmp_path, text), field)
    assert message in issue.message
    key = field.split(".")[1]
    assert issue.line == _line(text, key)


@pytest.mark.parametrize(
    ("line", "field", "message"),
    [
        ('altitude = "10 s"', "initial.altitude", "is a time, expected a length"),
        ('airspeed = "150 ft"', "initial.airspeed", "expected a speed"),
        ('flight_path = "100 deg"', "initial.flight_path", "outside [-90 deg, 90 deg]"),
        ("cg_frac_mac = 3", "initial.cg_frac_mac", "outside"),
        ('mass = "-1 kg"', "initial.mass", "must be positive"),
        ('gear = "down"', "initial.gear", "not a quantity"),
        ('heading = "1 g"', "initial.heading", "is a load factor, expected an angle"),
    ],
)
def test_initial_dimension_and_range_errors(tmp_path, line, field, message):
    text = MINIMAL + "[initial]\n" + line + "\n"
    issue = _one(_errors(tmp_path, text), field)
    assert message in issue.message
    assert issue.line == 6


def test_recovery_dimension_error(tmp_path):
    text = MINIMAL + '[recovery]\nbank_max = "45 kt"\nnz_max = "2.5 g"\n'
    issue = _one(_errors(tmp_path, text), "recovery.bank_max")
    assert "expected an angle" in issue.message


def test_section_of_wrong_type(tmp_path):
    text = 'initial = 5\n' + MINIMAL
    issue = _one(_errors(tmp_path, text), "initial")
    assert "must be a table" in issue.message and issue.line == 1


def test_missing_scenario_section_and_required_keys(tmp_path):
    issues = _errors(tmp_path, "[initial]\naltitude = 10\n")
    assert _one(issues, "scenario").message == "missing section [scenario]"
    issues = _errors(tmp_path, '[scenario]\ndescription = "x"\n')
    assert _one(issues, "scenario.name").line == 1  # the section header
    assert "missing required key 'duration'" in _one(issues, "scenario.duration").message


def test_parameters_structure_errors(tmp_path):
    text = MINIMAL + '[parameters]\nvariant = "enhanced"\n[parameters.aero]\nwhen = 1979-05-27\n'
    issues = _errors(tmp_path, text)
    assert "must be a table [parameters.variant]" in _one(issues, "parameters.variant").message
    assert _one(issues, "parameters.variant").line == _line(text, "variant")
    assert "unsupported value type" in _one(issues, "parameters.aero.when").message


# -- errors: time tables and events -----------------------------------------------------------------
def test_timetable_errors_with_point_lines(tmp_path):
    text = MINIMAL + """
[[timetable]]
target = "controls.column"
points = [
  [0, 0.0],
  [5, -0.3],
  [5, -0.4],
  [4, 0.0],
  [6],
  [7, "x"],
  [-1, 0.0],
]
[[timetable]]
target = "column"
interpolation = "cubic"
points = []
[[timetable]]
target = "controls.column"
points = [[0, 1]]
[[timetable]]
points = 3
"""
    issues = _errors(tmp_path, text)
    assert "increase strictly" in _one(issues, "timetable[0].points[2]").message
    assert "increase strictly" in _one(issues, "timetable[0].points[3]").message
    assert "not a pair" in _one(issues, "timetable[0].points[4]").message
    assert "not a pair" in _one(issues, "timetable[0].points[5]").message
    assert "negative" in _one(issues, "timetable[0].points[6]").message
    assert _one(issues, "timetable[0].points[2]").line == _line(text, "points = [")
    assert "not 'component.variable'" in _one(issues, "timetable[1].target").message
    assert _one(issues, "timetable[1].target").line == _line(text, 'target = "column"')
    assert _one(issues, "timetable[1].interpolation").line == _line(text, "cubic")
    assert "non-empty" in _one(issues, "timetable[1].points").message
    assert "already driven by timetable[0]" in _one(issues, "timetable[2].target").message
    assert _one(issues, "timetable[2].target").line == _line(text, "points = [[0, 1]]") - 1
    assert "missing required key 'target'" in _one(issues, "timetable[3].target").message
    assert _one(issues, "timetable[3].points").line == _line(text, "points = 3")


def test_timetable_written_as_table_not_array(tmp_path):
    text = MINIMAL + '[timetable]\ntarget = "a.b"\npoints = [[0, 1]]\n'
    issue = _one(_errors(tmp_path, text), "timetable")
    assert "[[timetable]]" in issue.message and issue.line == 5


def test_event_errors(tmp_path):
    text = MINIMAL + """
[[event]]
time = "20 s"
target = "propulsion.engine_failed_1"
value = 1
[[event]]
time = "1 ft"
target = 3
value = [1, 2]
[[event]]
target = "a.b"
"""
    issues = _errors(tmp_path, text)
    assert "after the end of the run" in _one(issues, "event[0].time").message
    assert _one(issues, "event[0].time").line == _line(text, '"20 s"')
    assert "expected a time" in _one(issues, "event[1].time").message
    assert "expected a string 'component.variable'" in _one(issues, "event[1].target").message
    assert _one(issues, "event[1].value").line == _line(text, "[1, 2]")
    assert "missing required key 'time'" in _one(issues, "event[2].time").message
    assert _one(issues, "event[2].value").line == _line(text, 'target = "a.b"') - 1


def test_stop_conditions_and_their_errors(tmp_path):
    good = load_scenario(_write(tmp_path, MINIMAL + """
[[stop]]
target = "eom.alpha"
above = "60 deg"
reason = "deep stall"
[[stop]]
target = "eom.below_ground"
above = 0.5
"""))
    assert good.stops == [Stop("eom", "alpha", math.radians(60), None, "deep stall"),
                          Stop("eom", "below_ground", 0.5, None, "stop condition")]
    text = MINIMAL + """
[[stop]]
target = "eom.altitude"
above = 1
below = 0
[[stop]]
targte = "eom.altitude"
below = "zero"
[[stop]]
target = "altitude"
below = 0
reason = ""
"""
    issues = _errors(tmp_path, text)
    assert "exactly one of 'above' and 'below'" in _one(issues, "stop[0]").message
    unknown = _one(issues, "stop[1].targte")
    assert unknown.suggestion == "target" and unknown.line == _line(text, "targte")
    assert "missing required key 'target'" in _one(issues, "stop[1].target").message
    assert _one(issues, "stop[1].below").line == _line(text, '"zero"')
    assert "is not 'component.variable'" in _one(issues, "stop[2].target").message
    assert "must be a non-empty string" in _one(issues, "stop[2].reason").message


def test_log_inputs_errors(tmp_path):
    issues = _errors(tmp_path, MINIMAL + '[log]\ninputs = ["aero.elevator", "elevator", 3]\n')
    assert "not 'component.variable'" in _one(issues, "log.inputs[1]").message
    assert _one(issues, "log.inputs[2]").line == 6
    issues = _errors(tmp_path, MINIMAL + '[log]\ninputs = "aero.elevator"\n')
    assert "must be an array" in _one(issues, "log.inputs").message


def test_several_errors_reported_together_in_line_order(tmp_path):
    text = MINIMAL.replace('duration = "10 s"', 'duration = "10 ft"') + (
        '[initial]\naltitude = "5 s"\nspeed = 3\n[[event]]\ntime = 1\ntarget = "x"\nvalue = 1\n')
    path = _write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    lines = [issue.line for issue in info.value.issues]
    assert len(lines) == 4 and lines == sorted(lines)
    message = str(info.value)
    assert message.startswith("4 errors in scenario file:")
    for field in ("scenario.duration", "initial.altitude", "initial.speed", "event[0].target"):
        assert field in message
    assert f"{path}:{_line(text, 'speed = 3')}: initial.speed: unknown key" in message


def test_scenario_error_helper_for_master_checks(tmp_path):
    text = MINIMAL + '[parameters.aero]\nvarient = "enhanced"\n'
    scenario = load_scenario(_write(tmp_path, text))
    error = scenario.error("parameters.aero.varient", "no such parameter in Aero",
                           ["variant", "aero_asym", "cg_frac_mac"])
    issue = error.issues[0]
    assert issue.line == _line(text, "varient") and issue.suggestion == "variant"
    assert str(error).startswith(f"{tmp_path / 'case.toml'}:{issue.line}: parameters.aero.varient")


def test_field_lines_ignore_brackets_in_strings_and_multiline_arrays():
    text = ('[scenario]\nname = "a [b] # c"\n"quoted.key" = 1\n[[event]]\nvalue = """\n[not a table]\n'
            '"""\n[[event]]\nx = [\n [1, 2],\n]\ny = 1\n[parameters.pilot]\nscript = { a = [1] }\n')
    lines = field_lines(text)
    assert lines["scenario.name"] == 2
    assert lines["scenario.quoted.key"] == 3
    assert lines["event[0].value"] == 5
    assert "not a table" not in lines
    assert lines["event[1]"] == 8 and lines["event[1].y"] == 12
    assert lines["parameters.pilot.script"] == 14


# -- the documented example -------------------------------------------------------------------------
def _doc_example() -> str:
    doc = (PROJECT_ROOT / "docs" / "scenario_format.md").read_text()
    return re.search(r"## Full example\s+```toml\n(.*?)```", doc, re.S).group(1)


def test_documented_example_loads_with_si_values(tmp_path):
    scenario = load_scenario(_write(tmp_path, _doc_example(), "s1.toml"))
    assert scenario.name == "s1_nagoya_deep_stall"
    assert scenario.source_path == (tmp_path / "s1.toml").resolve()
    assert (scenario.duration, scenario.step, scenario.seed) == (90.0, 0.01, 1)
    assert scenario.initial["altitude"] == pytest.approx(304.8)
    assert scenario.initial["airspeed"] == pytest.approx(77.1667, rel=1e-5)
    assert scenario.initial["flight_path"] == pytest.approx(math.radians(-3))
    assert scenario.initial["mass"] == pytest.approx(564000 * 0.45359237)
    assert scenario.initial["cg_frac_mac"] == pytest.approx(0.25)
    assert scenario.parameters["aero"] == {"variant": "enhanced", "aero_asym": 0}
    assert scenario.parameters["controls"]["stab_runaway_time"] == 12.0
    assert scenario.parameters["pilot"]["script"] == '{"column": [[0, 0.0], [10, -0.5]]}'
    assert scenario.parameters["pilot"]["nz_max"] == 2.5
    assert [t.variable for t in scenario.timetables] == ["column", "throttle_1", "stab_trim_cmd"]
    assert scenario.timetables[1].interpolation == "step"
    assert scenario.timetables[2].values == [0.0, 1.0, 1.0, 0.0]
    assert scenario.events == [Event(20.0, "propulsion", "engine_failed_1", 1)]
    assert scenario.recovery["bank_max"] == pytest.approx(math.pi / 4)
    assert scenario.recovery["airspeed_min"] == pytest.approx(130 * 1852 / 3600)
    assert scenario.recovery["roll_rate_max"] == pytest.approx(math.radians(5))
    assert scenario.recovery["hold_time"] == 5.0
    assert scenario.log_inputs == ["aero.elevator", "aero.stabilizer"]
    assert scenario.line_of("event[0].value") == _line(_doc_example(), "value = 1")
    assert scenario.stops == [Stop("eom", "altitude", None, 0.0, "ground impact")]


def test_documented_example_round_trip_through_dump(tmp_path):
    original = load_scenario(_write(tmp_path, _doc_example(), "s1.toml"))
    out_dir = tmp_path / "copy"
    out_dir.mkdir()
    copy_path = out_dir / "s1_si.toml"
    copy_path.write_text(dump_scenario(original, out_dir))
    copy = load_scenario(copy_path)
    assert copy.source_path == copy_path.resolve()
    copy.source_path = original.source_path
    assert copy == original

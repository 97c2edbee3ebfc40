"""Flight-control core: limits (thesis Table 3.1), rates, signs (docs/icd.md), spoiler modes, failures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from upset.build import default_data_dir
from upset_controls import ControlInputs, ControlsModel, ControlsParameters, FcsTables, column_for_elevator
from upset_controls.bundle import BundleError, extract_tables

DEG = math.pi / 180
KT = 1852 / 3600
LEFT = [f"spoiler_{n}" for n in range(1, 7)]
RIGHT = [f"spoiler_{n}" for n in range(7, 13)]


@pytest.fixture(scope="module")
def tables() -> FcsTables:
    return FcsTables.from_dict(extract_tables(default_data_dir()))


def model(tables, **parameters) -> ControlsModel:
    m = ControlsModel(tables, ControlsParameters(**parameters))
    m.initialize(ControlInputs(flap_lever=parameters.get("init_flaps", 0.0),
                               gear_lever=parameters.get("init_gear", 0.0)))
    return m


def run(m: ControlsModel, inputs: ControlInputs, seconds: float, dt: float = 0.01, t0: float = 0.0) -> float:
    steps = round(seconds / dt)
    for k in range(steps):
        m.step(t0 + k * dt, dt, inputs)
    return t0 + steps * dt


def deg(m: ControlsModel, name: str) -> float:
    return m.position[name] / DEG


# ------------------------------------------------------------------ limits
@pytest.mark.parametrize("column, expected", [(1.0, -23.0), (-1.0, 17.0)])
def test_full_column_gives_the_table_3_1_elevator_limits(tables, column, expected):
    m = model(tables)
    run(m, ControlInputs(column=column), 2.0)
    assert deg(m, "elevator") == pytest.approx(expected)


def test_full_pedal_gives_25_deg_rudder_and_full_wheel_the_aileron_limits(tables):
    m = model(tables, init_flaps=30 * DEG)
    run(m, ControlInputs(pedal=1.0, wheel=1.0, flap_lever=30 * DEG), 2.0)
    assert deg(m, "rudder") == pytest.approx(-25.0)
    assert deg(m, "aileron_right_inboard") == pytest.approx(-20.0)
    assert deg(m, "aileron_left_inboard") == pytest.approx(20.0)
    assert deg(m, "aileron_right_outboard") == pytest.approx(-25.0)   # trailing edge up limit
    assert deg(m, "aileron_left_outboard") == pytest.approx(15.0)     # trailing edge down limit
    run(m, ControlInputs(pedal=-1.0, wheel=-1.0, flap_lever=30 * DEG), 2.0, t0=2.0)
    assert deg(m, "rudder") == pytest.approx(25.0)
    assert deg(m, "aileron_left_outboard") == pytest.approx(-25.0)
    assert deg(m, "aileron_right_outboard") == pytest.approx(15.0)


@pytest.mark.parametrize("cmd, stop", [(1.0, -12.0), (-1.0, 3.0)])
def test_trim_stops_at_the_stabilizer_limits(tables, cmd, stop):
    m = model(tables)
    run(m, ControlInputs(stab_trim_cmd=cmd), 40.0, dt=0.05)
    assert deg(m, "stabilizer") == pytest.approx(stop)


def test_spoilers_and_flaps_never_exceed_their_limits(tables):
    m = model(tables)
    for handle in np.linspace(0, 1, 6):
        for wheel in np.linspace(-1, 1, 9):
            run(m, ControlInputs(speedbrake_handle=handle, wheel=wheel, flap_lever=30 * DEG), 1.0, dt=0.05)
            for n in range(1, 13):
                limit = 20.0 if n in (5, 6, 7, 8) else 45.0
                assert -1e-9 <= deg(m, f"spoiler_{n}") <= limit + 1e-9
    assert deg(m, "flaps") <= 30.0 + 1e-9


# ------------------------------------------------------------------ rates
@pytest.mark.parametrize("field, inputs, rate", [
    ("elevator", ControlInputs(column=1.0), -37.0),
    ("elevator", ControlInputs(column=-1.0), 37.0),
    ("rudder", ControlInputs(pedal=1.0), -50.0),
    ("aileron_right_inboard", ControlInputs(wheel=1.0), -40.0),
])
def test_step_command_moves_at_exactly_the_rate_limit(tables, field, inputs, rate):
    m = model(tables)
    run(m, inputs, 0.2)
    assert deg(m, field) == pytest.approx(rate * 0.2, rel=1e-12)


def test_spoiler_step_moves_at_75_deg_s_and_ground_spoilers_at_25(tables):
    m = model(tables)
    run(m, ControlInputs(speedbrake_handle=1.0), 0.2)
    assert deg(m, "spoiler_1") == pytest.approx(15.0, rel=1e-12)
    assert deg(m, "spoiler_6") == pytest.approx(5.0, rel=1e-12)


@pytest.mark.parametrize("kcas, rate", [(0.0, 0.5), (150.0, 0.5), (215.0, 0.35), (300.0, 0.2)])
def test_stabilizer_moves_at_the_trim_rate_schedule(tables, kcas, rate):
    m = model(tables)
    run(m, ControlInputs(stab_trim_cmd=1.0, V_tas=kcas * KT, rho=1.225), 4.0)
    assert deg(m, "stabilizer") == pytest.approx(-rate * 4.0, rel=1e-9)


def test_trim_rate_uses_equivalent_airspeed(tables):
    m = model(tables)
    rho = 0.38  # ~35 kft: 250 kt EAS is ~485 kt TAS
    run(m, ControlInputs(stab_trim_cmd=-1.0, V_tas=250 * KT / math.sqrt(rho / 1.225), rho=rho), 2.0)
    assert deg(m, "stabilizer") == pytest.approx(0.2 * 2.0, rel=1e-9)


def test_flaps_follow_the_747_traverse_times(tables):
    m = model(tables)
    inputs = ControlInputs(flap_lever=30 * DEG)
    run(m, inputs, 6.0)
    assert deg(m, "flaps") == pytest.approx(1.0, abs=1e-9)   # 0 -> 1 in 6 s
    run(m, inputs, 18.0, t0=6.0)
    assert deg(m, "flaps") == pytest.approx(5.0, abs=1e-9)   # 1 -> 5 in 18 s
    run(m, inputs, 2.0, t0=24.0)
    assert deg(m, "flaps") == pytest.approx(7.5, abs=1e-9)   # 5 -> 10 at 1.25 deg/s
    run(m, inputs, 17.0, t0=26.0)
    assert deg(m, "flaps") == pytest.approx(30.0, abs=1e-9)  # 43 s in all
    run(m, ControlInputs(flap_lever=25 * DEG), 2.5, t0=43.0)
    assert deg(m, "flaps") == pytest.approx(27.5, abs=1e-9)  # retraction at the same segment rate


def test_gear_takes_its_transit_time(tables):
    m = model(tables, gear_transit_time=10.0)
    run(m, ControlInputs(gear_lever=1.0), 5.0)
    assert m.position["gear"] == pytest.approx(0.5)
    run(m, ControlInputs(gear_lever=1.0), 6.0, t0=5.0)
    assert m.position["gear"] == pytest.approx(1.0)


# ------------------------------------------------------------------ signs
def test_sign_conventions_of_docs_icd(tables):
    m = model(tables, init_flaps=10 * DEG)
    run(m, ControlInputs(column=0.5, wheel=0.5, pedal=0.5, stab_trim_cmd=0.5, flap_lever=10 * DEG), 0.5)
    assert m.position["elevator"] < 0                       # column aft: trailing edge up, nose up
    assert m.position["aileron_right_inboard"] < 0 < m.position["aileron_left_inboard"]
    assert m.position["aileron_right_outboard"] < 0 < m.position["aileron_left_outboard"]
    assert sum(m.position[s] for s in RIGHT) > 0            # right roll: right-wing spoilers up
    assert all(m.position[s] == 0 for s in LEFT)
    assert m.position["rudder"] < 0                         # right pedal: trailing edge right
    assert m.position["stabilizer"] < 0                     # nose-up trim
    assert m.position["flaps"] > 0


def test_column_for_elevator_inverts_the_gearing():
    from upset_controls.schedules import elevator_command

    for elevator in (-23 * DEG, -5 * DEG, 0.0, 4 * DEG, 17 * DEG):
        column = column_for_elevator(elevator)
        assert -1 <= column <= 1
        assert elevator_command(column) == pytest.approx(elevator, abs=1e-15)
    assert column_for_elevator(-11.5 * DEG) == pytest.approx(0.5)   # half aft = half of -23 deg


# ------------------------------------------------------------------ outboard-aileron lockout
def test_outboard_ailerons_locked_with_flaps_up(tables):
    m = model(tables)
    run(m, ControlInputs(wheel=1.0, V_tas=120.0), 1.0)
    assert m.position["aileron_right_outboard"] == 0.0
    assert m.position["aileron_left_outboard"] == 0.0
    assert deg(m, "aileron_right_inboard") == pytest.approx(-20.0)   # inboard ailerons still work


def test_outboard_ailerons_work_with_flaps_extended(tables):
    m = model(tables, init_flaps=10 * DEG)
    run(m, ControlInputs(wheel=-0.4, flap_lever=10 * DEG), 1.0)
    assert deg(m, "aileron_left_outboard") == pytest.approx(-0.4 * 25.0)
    assert deg(m, "aileron_right_outboard") == pytest.approx(0.4 * 15.0)


# ------------------------------------------------------------------ spoiler modes (thesis 3.4.2)
def test_speed_brake_only_deploys_both_wings_symmetrically(tables):
    for handle in (0.15, 0.28, 0.48, 0.7, 1.0):
        panels = tables.spoiler_commands(handle, 0.0)
        assert panels == pytest.approx(panels[::-1])             # panel n == panel 13 - n
    full = tables.spoiler_commands(1.0, 0.0) / DEG
    assert full == pytest.approx([45, 45, 45, 45, 20, 20, 20, 20, 45, 45, 45, 45])
    assert tables.spoiler_commands(0.0, 0.0) == pytest.approx(np.zeros(12))


@pytest.mark.parametrize("wheel", [0.3, 0.6, 1.0])
def test_wheel_only_deploys_the_spoilers_of_one_wing(tables, wheel):
    right = tables.spoiler_commands(0.0, wheel)
    assert np.all(right[:6] == 0) and right[6:].sum() > 0
    left = tables.spoiler_commands(0.0, -wheel)
    assert np.all(left[6:] == 0) and left[:6].sum() > 0
    assert left == pytest.approx(right[::-1])
    assert right[5] == 0 and right[6] == 0                       # the inboard panels are not lateral


def test_combined_mode_gives_larger_roll_spoiler_deflection(tables):
    wheel, handle = 30 / 89, 21.5 / 77                          # 30 deg wheel, intermediate handle
    alone = tables.spoiler_commands(0.0, wheel)
    combined = tables.spoiler_commands(handle, wheel)
    assert combined[6:].sum() > alone[6:].sum()                 # more on the up-going (right) wing
    assert combined[6:].sum() - combined[:6].sum() > alone[6:].sum() - alone[:6].sum()
    assert combined[:6].sum() < tables.spoiler_commands(handle, 0.0)[:6].sum()  # left wing retracts


def test_spoiler_panels_deploy_progressively_with_wheel(tables):
    totals = [tables.spoiler_commands(0.0, w)[6:].sum() for w in np.linspace(0, 1, 11)]
    assert np.all(np.diff(totals) >= 0) and totals[0] == 0 and totals[-1] > 0


# ------------------------------------------------------------------ failures
def test_elevator_jam_at_a_value_ignores_the_column(tables):
    m = model(tables, jam_surface="elevator", jam_time=1.0, jam_value=-5 * DEG)
    run(m, ControlInputs(column=-0.5), 1.0)
    assert deg(m, "elevator") == pytest.approx(8.5)
    assert m.failure_active == 0
    run(m, ControlInputs(column=1.0), 1.0, t0=1.0)
    assert deg(m, "elevator") == pytest.approx(-5.0)
    assert m.failure_active & 1
    run(m, ControlInputs(column=-1.0), 1.0, t0=2.0)
    assert deg(m, "elevator") == pytest.approx(-5.0)


def test_jam_hold_current_freezes_the_surface_where_it_is(tables):
    m = model(tables, jam_surface="rudder", jam_time=0.1, jam_hold_current=True)
    run(m, ControlInputs(pedal=1.0), 0.1)                       # 5 deg at 50 deg/s, then jammed
    run(m, ControlInputs(pedal=-1.0), 2.0, t0=0.1)
    assert deg(m, "rudder") == pytest.approx(-5.0)


def test_aileron_jam_is_antisymmetric(tables):
    m = model(tables, jam_surface="aileron", jam_time=0.0, jam_value=10 * DEG, init_flaps=20 * DEG)
    assert deg(m, "aileron_right_inboard") == pytest.approx(10.0)  # jammed from the start
    run(m, ControlInputs(wheel=1.0, flap_lever=20 * DEG), 1.0)
    assert deg(m, "aileron_right_inboard") == pytest.approx(10.0)
    assert deg(m, "aileron_right_outboard") == pytest.approx(10.0)
    assert deg(m, "aileron_left_inboard") == pytest.approx(-10.0)
    assert deg(m, "aileron_left_outboard") == pytest.approx(-10.0)


def test_single_aileron_jam_leaves_the_others_working(tables):
    m = model(tables, jam_surface="aileron_left_inboard", jam_time=0.0, jam_value=3 * DEG)
    run(m, ControlInputs(wheel=0.5), 1.0)
    assert deg(m, "aileron_left_inboard") == pytest.approx(3.0)
    assert deg(m, "aileron_right_inboard") == pytest.approx(-10.0)


def test_stabilizer_jam_ignores_trim(tables):
    m = model(tables, jam_surface="stabilizer", jam_time=0.0, jam_hold_current=True, init_stabilizer=-2 * DEG)
    run(m, ControlInputs(stab_trim_cmd=1.0), 5.0)
    assert deg(m, "stabilizer") == pytest.approx(-2.0)


def test_rudder_hardover_at_time_rate_and_target_ignores_pedals(tables):
    m = model(tables, rudder_hardover_time=2.0, rudder_hardover_rate=10 * DEG,
              rudder_hardover_target=25 * DEG)
    run(m, ControlInputs(pedal=0.2), 2.0)
    assert deg(m, "rudder") == pytest.approx(-5.0)             # pilot still in control
    run(m, ControlInputs(pedal=1.0), 1.0, t0=2.0)
    assert deg(m, "rudder") == pytest.approx(5.0)              # -5 + 10 deg/s * 1 s
    assert m.failure_active & 2
    run(m, ControlInputs(pedal=1.0), 3.0, t0=3.0)
    assert deg(m, "rudder") == pytest.approx(25.0)             # at the target, pedals ignored


def test_rudder_hardover_from_the_start_begins_at_the_target(tables):
    m = model(tables, rudder_hardover_time=0.0, rudder_hardover_target=-20 * DEG)
    assert deg(m, "rudder") == pytest.approx(-20.0)


@pytest.mark.parametrize("direction, stop", [(1, -12.0), (-1, 3.0)])
def test_stabilizer_runaway_to_its_stop_at_trim_rate(tables, direction, stop):
    m = model(tables, stab_runaway_time=1.0, stab_runaway_direction=direction, init_stabilizer=-1 * DEG)
    run(m, ControlInputs(), 1.0)
    assert deg(m, "stabilizer") == pytest.approx(-1.0)
    run(m, ControlInputs(stab_trim_cmd=float(direction)), 2.0, t0=1.0)  # same-way trim ignored
    assert deg(m, "stabilizer") == pytest.approx(-1.0 - direction * 0.5 * 2.0)
    run(m, ControlInputs(stab_trim_cmd=-float(direction)), 40.0, t0=3.0, dt=0.05)
    assert deg(m, "stabilizer") == pytest.approx(stop)
    assert m.failure_active & 4


def test_stabilizer_runaway_at_a_given_rate(tables):
    m = model(tables, stab_runaway_time=0.0, stab_runaway_rate=1.0 * DEG)
    run(m, ControlInputs(stab_trim_cmd=-1.0), 3.0)
    assert deg(m, "stabilizer") == pytest.approx(-3.0)


def test_stabilizer_runaway_stops_at_the_cutout_and_trim_works_again(tables):
    m = model(tables, stab_runaway_time=0.0, stab_runaway_end_time=4.0, init_stabilizer=-1 * DEG)
    run(m, ControlInputs(stab_trim_cmd=-1.0), 4.0)                 # nose-down trim ignored
    assert deg(m, "stabilizer") == pytest.approx(-1.0 - 0.5 * 4.0)
    assert m.failure_active & 4
    run(m, ControlInputs(), 2.0, t0=4.0)                           # cut out: stays where it stopped
    assert deg(m, "stabilizer") == pytest.approx(-3.0) and not m.failure_active & 4
    run(m, ControlInputs(stab_trim_cmd=-1.0), 2.0, t0=6.0)         # trims nose down again
    assert deg(m, "stabilizer") == pytest.approx(-2.0)


# ------------------------------------------------------------------ initialisation and parameters
def test_trimmed_start_has_no_transient(tables):
    params = dict(init_elevator=-4 * DEG, init_stabilizer=-3 * DEG, init_flaps=20 * DEG, init_gear=1.0)
    m = ControlsModel(tables, ControlsParameters(**params))
    inputs = ControlInputs(column=column_for_elevator(-4 * DEG), flap_lever=20 * DEG, gear_lever=1.0)
    m.initialize(inputs)
    before = dict(m.position)
    run(m, inputs, 5.0)
    assert m.position == pytest.approx(before, abs=1e-12)
    assert deg(m, "elevator") == pytest.approx(-4.0)


@pytest.mark.parametrize("field, value, name", [
    ("jam_surface", "wing", "jam_surface"),
    ("stab_runaway_direction", 0, "stab_runaway_direction"),
    ("stab_runaway_end_time", 0.5, "stab_runaway_end_time"),
    ("elevator_rate", 0.0, "elevator_rate"),
    ("init_stabilizer", -20 * DEG, "init_stabilizer"),
    ("jam_value", 40 * DEG, "jam_value"),
])
def test_bad_parameters_are_rejected_by_name(tables, field, value, name):
    extra = {"jam_value": {"jam_surface": "elevator"},
             "stab_runaway_end_time": {"stab_runaway_time": 1.0}}.get(field, {})
    with pytest.raises(ValueError, match=f"'{name}'"):
        ControlsModel(tables, ControlsParameters(**{field: value, **extra}))


def test_missing_data_directory_names_the_file(tmp_path):
    with pytest.raises(BundleError, match="747-400.xml"):
        extract_tables(tmp_path)


def test_init_column_starts_the_elevator_at_its_command(tables):
    m = ControlsModel(tables, ControlsParameters(init_column=0.25))
    inputs = ControlInputs(column=0.25)
    m.initialize(ControlInputs())                              # inputs not yet propagated at init
    assert deg(m, "elevator") == pytest.approx(-23 * 0.25)
    run(m, inputs, 1.0)
    assert deg(m, "elevator") == pytest.approx(-23 * 0.25)


def test_init_column_and_init_elevator_must_agree(tables):
    with pytest.raises(ValueError, match="'init_elevator'.*'init_column'"):
        ControlsModel(tables, ControlsParameters(init_column=0.5, init_elevator=2 * DEG))
    ControlsModel(tables, ControlsParameters(init_column=0.5, init_elevator=-11.5 * DEG))

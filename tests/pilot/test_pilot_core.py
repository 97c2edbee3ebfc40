"""Recovery pilot core: script playback, upset recognition, control-law signs, phase logic."""

from __future__ import annotations

import json
import math

import pytest

from upset_pilot import ControlScript, PilotCore, PilotSettings, Upset, classify_upset
from upset_pilot.laws import (
    DEG,
    G0,
    LawGains,
    PiLoop,
    bounded_by_limits,
    flight_path_rate_command,
    pitch_rate_command,
    roll_rate_command,
)
from upset_pilot.pilot import Phase
from upset_pilot.recognition import AircraftState, Thresholds
from upset_pilot.script import ScriptError


def state(**overrides) -> AircraftState:
    values = dict(alpha=3 * DEG, beta=0.0, V_tas=80.0, p=0.0, q=0.0, r=0.0, phi=0.0, theta=3 * DEG,
                  gamma=0.0, nz=1.0, altitude=600.0, vel_down=0.0)
    values.update(overrides)
    return AircraftState(**values)


def rolling_nz_target(pilot: PilotCore, reading: AircraftState) -> float:
    """The load factor the pilot targets rolling to wings level with the instruments reading ``reading``."""
    pilot.read_instruments(reading)
    return pilot._rolling_nz_target()


def test_script_interpolates_linearly_and_holds_after_the_last_point():
    script = ControlScript.from_json(json.dumps({"column": [[0, 0.0], [10, -0.5]], "throttle": [[0, 0.3]]}))
    assert script.value("column", 5.0, 9.9) == pytest.approx(-0.25)
    assert script.value("column", 20.0, 9.9) == -0.5
    assert script.value("throttle_3", 1.0, 9.9) == 0.3          # "throttle" sets all four
    assert script.value("wheel", 1.0, 0.123) == 0.123            # not scripted: default (trim)


def test_script_trim_entries_take_the_trimmed_value():
    script = ControlScript.from_json('{"throttle": [[0, "trim"], [5, 1.0], [10, "trim"]]}', {"throttle": 0.3})
    assert script.value("throttle_2", 2.5, 9.9) == pytest.approx(0.65)
    assert script.value("throttle_2", 12.0, 9.9) == pytest.approx(0.3)
    with pytest.raises(ScriptError, match="no trim value"):
        ControlScript.from_json('{"column": [[0, "trim"]]}')


@pytest.mark.parametrize("text, fragment", [
    ('{"colum": [[0, 1]]}', "unknown control 'colum'"),
    ('{"column": [[0, 1], [0, 2]]}', "increase strictly"),
    ('{"column": [[0]]}', "point 0"),
    ("[1, 2]", "JSON object"),
    ("{bad json", "not valid JSON"),
])
def test_script_errors_name_the_key(text, fragment):
    with pytest.raises(ScriptError, match=fragment):
        ControlScript.from_json(text)


@pytest.mark.parametrize("overrides, expected", [
    (dict(), Upset.NONE),
    (dict(alpha=20 * DEG), Upset.STALL),
    (dict(theta=30 * DEG), Upset.NOSE_HIGH),
    (dict(theta=-15 * DEG), Upset.NOSE_LOW_HIGH_BANK),
    (dict(phi=-60 * DEG), Upset.NOSE_LOW_HIGH_BANK),
    (dict(phi=100 * DEG, theta=30 * DEG), Upset.NOSE_LOW_HIGH_BANK),   # bank first: roll, then pitch
    (dict(altitude=100.0, vel_down=9.0, V_tas=65.0), Upset.WINDSHEAR),
    (dict(beta=10 * DEG, r=-8 * DEG, phi=-30 * DEG), Upset.YAW_ROLL_DIVERGENCE),
    (dict(alpha=20 * DEG, phi=80 * DEG), Upset.STALL),                 # a stall is recovered first
])
def test_upset_recognition_follows_the_aurta_definition(overrides, expected):
    assert classify_upset(state(**overrides), reference_airspeed=80.0) == expected


@pytest.mark.parametrize("phi_deg, sign", [(120, -1), (-170, 1), (30, -1), (-60, 1), (179, -1)])
def test_roll_command_takes_the_shortest_way_to_wings_level(phi_deg, sign):
    p_cmd = roll_rate_command(phi_deg * DEG, LawGains(), aggressiveness=1.0)
    assert math.copysign(1.0, p_cmd) == sign


def test_pitch_command_respects_alpha_and_load_factor_limits():
    gains = LawGains()
    free = pitch_rate_command(10 * DEG, 0.0, 5 * DEG, 1.0, alpha_limit=14 * DEG, nz_max=2.0, nz_min=0.0,
                              gains=gains, aggressiveness=1.0)
    assert free == pytest.approx(gains.max_pitch_rate)
    near_stall = pitch_rate_command(10 * DEG, 0.0, 16 * DEG, 1.0, alpha_limit=14 * DEG, nz_max=2.0,
                                    nz_min=0.0, gains=gains, aggressiveness=1.0)
    assert near_stall < 0                       # above the alpha limit: nose down even below target pitch
    over_g = pitch_rate_command(10 * DEG, 0.0, 5 * DEG, 2.4, alpha_limit=14 * DEG, nz_max=2.0,
                                nz_min=0.0, gains=gains, aggressiveness=1.0)
    assert over_g < 0                           # above nz_max: relax the pull


def test_pi_loop_does_not_wind_up_while_saturated():
    loop = PiLoop(kp=1.0, ki=10.0)
    for _ in range(1000):
        loop.update(5.0, 0.01)                  # far beyond saturation
    assert loop.integral <= 1.0
    assert loop.update(-0.5, 0.01) < 1.0        # comes off the limit at once when the error reverses


def test_scripted_part_is_played_then_recovery_waits_for_the_reaction_delay():
    settings = PilotSettings(script_end_time=5.0, reaction_delay=1.5, trim_column=0.1)
    pilot = PilotCore(settings, ControlScript.from_json('{"column": [[0, 0.1], [5, 0.8]]}'))
    stalled = state(alpha=22 * DEG, q=0.05)
    assert pilot.step(2.5, 0.01, stalled, 0.0).column == pytest.approx(0.45)   # script, no recognition
    assert pilot.phase == Phase.SCRIPT
    pilot.step(5.0, 0.01, stalled, 0.0)
    pilot.step(5.01, 0.01, stalled, 0.0)
    assert pilot.phase == Phase.REACTING and pilot.upset == Upset.STALL
    held = pilot.step(6.0, 0.01, stalled, 0.0).column
    assert held == pytest.approx(0.8)                                          # still reacting
    t = 6.0
    for _ in range(100):
        t += 0.01
        controls = pilot.step(t, 0.01, stalled, -10 * DEG)
    assert pilot.phase == Phase.STALL_UNLOAD
    assert controls.column < 0                  # push to unload
    assert controls.stab_trim_cmd == -1.0       # take out the nose-up trim
    assert controls.throttle == [0.0] * 4       # brief thrust reduction (under-wing engines)


def test_scripted_flight_director_roll_bar_is_tracked_with_the_wheel():
    script = ControlScript.from_json(json.dumps({"bank_target": [[0, 0.0], [10, 0.0], [10.1, 0.35]]}))
    pilot = PilotCore(PilotSettings(script_end_time=60.0), script)
    right_wing_down = pilot.step(1.0, 0.01, state(phi=10 * DEG), 0.0).wheel
    assert right_wing_down < 0                                 # wings level: roll left
    assert pilot.step(1.01, 0.01, state(phi=-10 * DEG), 0.0).wheel > right_wing_down
    pilot = PilotCore(PilotSettings(script_end_time=60.0), script)
    assert pilot.step(11.0, 0.01, state(phi=0.0), 0.0).wheel > 0       # to the 20 deg bank: roll right
    assert pilot.phase == Phase.SCRIPT
    unscripted = PilotCore(PilotSettings(script_end_time=60.0), ControlScript.from_json(""))
    assert unscripted.step(1.0, 0.01, state(phi=10 * DEG), 0.0).wheel == 0.0   # no roll bar: held


def test_a_roll_off_beyond_the_abort_bank_ends_the_scripted_part_early():
    script = ControlScript.from_json(json.dumps({"column": [[0, 0.5]]}))
    pilot = PilotCore(PilotSettings(script_end_time=60.0, script_abort_bank=45 * DEG), script)
    pilot.step(1.0, 0.01, state(phi=44 * DEG), 0.0)
    assert pilot.phase == Phase.SCRIPT                          # within the bank: keeps tracking
    pilot.step(1.01, 0.01, state(phi=-46 * DEG), 0.0)
    assert pilot.phase == Phase.MONITOR                         # rolled off: the task is abandoned
    pilot.step(1.02, 0.01, state(phi=-50 * DEG, theta=-5 * DEG), 0.0)
    assert pilot.phase == Phase.REACTING and pilot.upset == Upset.NOSE_LOW_HIGH_BANK
    default = PilotCore(PilotSettings(script_end_time=60.0), script)
    default.step(1.0, 0.01, state(phi=170 * DEG), 0.0)
    assert default.phase == Phase.SCRIPT                        # by default the script plays on


def test_stall_recovery_restores_thrust_after_the_brief_reduction():
    settings = PilotSettings(reaction_delay=0.0, thrust_reduction_time=2.0)
    pilot = PilotCore(settings, ControlScript.from_json(""))
    t = 0.0
    for _ in range(300):
        t += 0.01
        controls = pilot.step(t, 0.01, state(alpha=22 * DEG), -2 * DEG)
    assert controls.throttle == [1.0] * 4


def test_rudder_hardover_recovery_uses_asymmetric_thrust_toward_the_wheel():
    settings = PilotSettings(reaction_delay=0.0, asymmetric_thrust_delay=1.0)
    pilot = PilotCore(settings, ControlScript.from_json(""))
    rolling_left = state(beta=10 * DEG, r=-8 * DEG, phi=-50 * DEG, p=-10 * DEG)
    t = 0.0
    for _ in range(400):
        t += 0.01
        controls = pilot.step(t, 0.01, rolling_left, 0.0)
    assert pilot.upset == Upset.YAW_ROLL_DIVERGENCE
    assert controls.wheel == pytest.approx(1.0)                  # full right wheel
    assert controls.throttle == [1.0, 1.0, 0.0, 0.0]             # left engines yaw the nose right


def test_rudder_hardover_thrust_differential_follows_the_wheel_once_used():
    settings = PilotSettings(reaction_delay=0.0, asymmetric_thrust_delay=0.0, trim_throttle=0.5)
    pilot = PilotCore(settings, ControlScript.from_json(""))
    rolling_left = state(beta=10 * DEG, r=-8 * DEG, phi=-50 * DEG, p=-10 * DEG)
    t = 0.0
    for _ in range(100):
        t += 0.01
        pilot.step(t, 0.01, rolling_left, 0.0)
    assert pilot.asymmetric_thrust_on
    partial = 0
    for _ in range(300):                                         # nearly level, rolling back: less wheel
        t += 0.01
        controls = pilot.step(t, 0.01, state(beta=10 * DEG, phi=-5 * DEG, p=8 * DEG), 0.0)
        if abs(controls.wheel) < 0.5:
            partial += 1
            assert controls.throttle[0] == pytest.approx(0.5 + controls.wheel)   # in proportion
            assert controls.throttle[3] == pytest.approx(0.5 - controls.wheel)
    assert partial > 0


def test_rudder_hardover_unloads_while_full_wheel_cannot_stop_the_roll():
    pilot = PilotCore(PilotSettings(reaction_delay=0.0, unload_nz=0.5), ControlScript.from_json(""))
    rolling_left = state(beta=10 * DEG, r=-8 * DEG, phi=-50 * DEG, p=-10 * DEG, theta=-5 * DEG)
    t = 0.0
    for _ in range(100):
        t += 0.01
        pilot.step(t, 0.01, rolling_left, 0.0)
    assert pilot.controls.wheel == pytest.approx(1.0)
    assert rolling_nz_target(pilot, rolling_left) == 0.5          # still rolling the wrong way
    stopped = state(beta=10 * DEG, r=-8 * DEG, phi=-50 * DEG, p=5 * DEG, theta=-5 * DEG)
    assert rolling_nz_target(pilot, stopped) > 1.0                # rolling back: the pull-out starts


def test_windshear_escape_sets_maximum_thrust_and_pitches_up():
    pilot = PilotCore(PilotSettings(reaction_delay=0.0), ControlScript.from_json(""))
    sinking = state(altitude=120.0, vel_down=10.0, V_tas=62.0, theta=0.0)
    t = 0.0
    for _ in range(100):
        t += 0.01
        controls = pilot.step(t, 0.01, sinking, 0.0)
    assert pilot.phase == Phase.WINDSHEAR_ESCAPE
    assert controls.throttle == [1.0] * 4 and controls.column > 0


def test_closed_loop_stall_recovery_on_a_short_period_plant_reduces_alpha():
    """A linear short-period plant (alpha, q) driven by the column: the pilot brings alpha down."""
    settings = PilotSettings(reaction_delay=0.5)
    pilot = PilotCore(settings, ControlScript.from_json(""))
    alpha, q, theta = 20 * DEG, 0.0, 25 * DEG
    dt, t = 0.01, 0.0
    z_alpha, m_alpha, m_q, m_de = -0.6, -1.2, -0.8, 1.5          # 1/s, 1/s2, 1/s, column -> q_dot
    for _ in range(2000):
        controls = pilot.step(t, dt, state(alpha=alpha, q=q, theta=theta, gamma=theta - alpha), 0.0)
        alpha_dot = z_alpha * (alpha - 5 * DEG) + q
        q_dot = m_alpha * (alpha - 5 * DEG) + m_q * q + m_de * controls.column
        alpha, q, theta, t = alpha + alpha_dot * dt, q + q_dot * dt, theta + q * dt, t + dt
    assert alpha < settings.thresholds.stick_shaker_alpha
    assert pilot.phase in (Phase.PULL_OUT, Phase.STABILISED)


def test_closed_loop_nose_high_recovery_unloads_at_idle_then_pulls_out_to_the_climb_pitch():
    """The short-period plant at 30 deg of pitch and a normal alpha (AURTA nose high, no stall): the
    pilot pushes toward level pitch at idle thrust until the pitch is below the climb pitch, then
    pulls out and holds the climb pitch (no scenario flies this recovery)."""
    settings = PilotSettings(reaction_delay=0.5)
    pilot = PilotCore(settings, ControlScript.from_json(""))
    alpha, q, theta = 5 * DEG, 0.0, 30 * DEG
    dt, t = 0.01, 0.0
    z_alpha, m_alpha, m_q, m_de = -0.6, -1.2, -0.8, 1.5          # 1/s, 1/s2, 1/s, column -> q_dot
    phases, unload_throttles, peak_alpha = [], set(), alpha
    for _ in range(4000):
        controls = pilot.step(t, dt, state(alpha=alpha, q=q, theta=theta, gamma=theta - alpha), 0.0)
        if pilot.phase == Phase.NOSE_HIGH_UNLOAD:
            unload_throttles.update(controls.throttle)
        if not phases or phases[-1] != pilot.phase:
            phases.append(pilot.phase)
        alpha_dot = z_alpha * (alpha - 5 * DEG) + q
        q_dot = m_alpha * (alpha - 5 * DEG) + m_q * q + m_de * controls.column
        alpha, q, theta, t = alpha + alpha_dot * dt, q + q_dot * dt, theta + q * dt, t + dt
        peak_alpha = max(peak_alpha, alpha)
    assert pilot.upset == Upset.NOSE_HIGH
    # recognised at the first reading, acted on after the reaction delay
    assert phases == [Phase.REACTING, Phase.NOSE_HIGH_UNLOAD, Phase.PULL_OUT, Phase.STABILISED]
    assert unload_throttles == {0.0}                              # idle while unloading
    assert theta == pytest.approx(settings.climb_pitch, abs=settings.pullout_pitch_tolerance)
    assert peak_alpha < settings.thresholds.stick_shaker_alpha   # the push never stalls it


def run_for(pilot: PilotCore, seconds: float, aircraft: AircraftState, stabilizer: float = 0.0,
            t: float = 0.0, dt: float = 0.01):
    """Step the pilot for ``seconds`` with a constant state; returns (time, controls)."""
    controls = pilot.controls
    for _ in range(round(seconds / dt)):
        t += dt
        controls = pilot.step(t, dt, aircraft, stabilizer)
    return t, controls


def test_stall_unload_trims_nose_down_while_the_stick_shaker_is_on_without_a_stabilizer_reading():
    pilot = PilotCore(PilotSettings(reaction_delay=0.0), ControlScript.from_json(""))
    _, controls = run_for(pilot, 1.0, state(alpha=30 * DEG), stabilizer=0.0)
    assert pilot.phase == Phase.STALL_UNLOAD
    assert controls.stab_trim_cmd == -1.0


def test_relief_trim_trims_against_the_held_column_with_hysteresis():
    pilot = PilotCore(PilotSettings(trim_relief_column=0.2), ControlScript.from_json(""))
    pilot.phase = Phase.STABILISED
    expected = [(-0.3, -1.0), (-0.15, -1.0), (-0.05, 0.0), (0.15, 0.0), (0.3, 1.0), (0.15, 1.0), (0.05, 0.0)]
    for column, trim in expected:
        pilot.controls.column = column
        assert pilot._trim_command(stabilizer=-5 * DEG) == trim, column
    pilot.phase = Phase.PULL_OUT                 # no nose-up trim while pulling out
    pilot.controls.column = 0.5
    assert pilot._trim_command(stabilizer=-5 * DEG) == 0.0
    pilot.phase = Phase.ROLL_TO_LEVEL            # no trimming while rolling
    pilot.controls.column = -0.5
    assert pilot._trim_command(stabilizer=-5 * DEG) == 0.0


def test_scripted_trim_stops_when_the_script_ends():
    pilot = PilotCore(PilotSettings(script_end_time=2.0),
                      ControlScript.from_json('{"stab_trim_cmd": [[0, 1.0]]}'))
    _, controls = run_for(pilot, 1.0, state())
    assert controls.stab_trim_cmd == 1.0
    _, controls = run_for(pilot, 2.0, state(), t=1.0)
    assert pilot.phase == Phase.MONITOR and controls.stab_trim_cmd == 0.0


def test_pilot_does_not_pull_while_the_angle_of_attack_is_above_the_stall_warning():
    """Nose falling fast through a deep stall: the pilot may relax the push but never pulls."""
    settings = PilotSettings(reaction_delay=0.0, trim_column=0.05)
    pilot = PilotCore(settings, ControlScript.from_json(""))
    _, controls = run_for(pilot, 2.0, state(alpha=45 * DEG, q=-20 * DEG, nz=0.3, V_tas=40.0, theta=0.0))
    assert pilot.phase == Phase.STALL_UNLOAD
    assert controls.column <= settings.trim_column


def test_alpha_rate_is_estimated_from_the_alpha_readings():
    pilot = PilotCore(PilotSettings(reaction_delay=0.0), ControlScript.from_json(""))
    t = 0.0
    for k in range(200):                         # alpha falling at 10 deg/s
        t += 0.01
        pilot.step(t, 0.01, state(alpha=(40 - 0.1 * k) * DEG), 0.0)
    assert pilot.alpha_rate == pytest.approx(-10 * DEG, rel=0.02)


def test_load_factor_limit_with_airspeed_allows_the_steady_pull_at_the_limit():
    gains = LawGains()
    limits = dict(alpha_limit=14 * DEG, nz_max=2.0, nz_min=0.0, gains=gains)
    at_limit = bounded_by_limits(1.0, 5 * DEG, 2.0, V_tas=80.0, **limits)
    assert at_limit == pytest.approx(G0 / 80.0)                 # g (nz_max - 1) / V
    assert bounded_by_limits(1.0, 5 * DEG, 2.0, **limits) == pytest.approx(0.0)   # no airspeed: plain
    pushing = bounded_by_limits(-1.0, 5 * DEG, 0.0, V_tas=80.0, **limits)
    assert pushing == pytest.approx(-G0 / 80.0)                 # steady push-over at nz_min = 0
    at_alpha = bounded_by_limits(1.0, 14 * DEG, 1.5, V_tas=80.0, **limits)
    assert at_alpha == pytest.approx(G0 * 0.5 / 80.0)           # holds alpha at its limit in a pull


def test_brief_stick_shaker_in_a_pull_out_stays_in_the_pull_out():
    settings = PilotSettings(reaction_delay=0.0)
    pilot = PilotCore(settings, ControlScript.from_json(""))
    pilot.phase = Phase.PULL_OUT
    shaker = settings.thresholds.stick_shaker_alpha
    run_for(pilot, 0.1, state(alpha=shaker + 0.5 * settings.alpha_margin, theta=-10 * DEG))
    assert pilot.phase == Phase.PULL_OUT
    run_for(pilot, 0.1, state(alpha=shaker + 2 * settings.alpha_margin, theta=-10 * DEG), t=0.1)
    assert pilot.phase == Phase.STALL_UNLOAD


@pytest.mark.parametrize("bank_deg, theta_deg, expected", [
    (120.0, -20.0, 0.5),       # past 90 deg: unload (unload_nz)
    (75.0, -20.0, 1.0),        # high bank: 1 g while rolling
    (40.0, 20.0, 1.0),         # nose high: no pull
    (0.0, -20.0, 2.0),         # wings level, nose low: the full pull
    (45.0, -20.0, 1.5),        # in between: cos^2
])
def test_rolling_pull_starts_within_60_deg_of_wings_level_when_nose_low(bank_deg, theta_deg, expected):
    pilot = PilotCore(PilotSettings(nz_max=2.0, unload_nz=0.5), ControlScript.from_json(""))
    target = rolling_nz_target(pilot, state(phi=-bank_deg * DEG, theta=theta_deg * DEG))
    assert target == pytest.approx(expected)


def test_speed_hold_throttle_is_continuous_through_the_reference_speed():
    """After the recovery the throttle holds the reference speed without chattering at it."""
    settings = PilotSettings(reference_airspeed=75.0, trim_throttle=0.35)
    throttles = []
    for speed in (74.99, 75.0, 75.01):
        pilot = PilotCore(settings, ControlScript.from_json(""))
        pilot.phase = Phase.STABILISED
        _, controls = run_for(pilot, 0.05, state(V_tas=speed), t=100.0)
        throttles.append(controls.throttle[0])
    assert max(throttles) - min(throttles) < 0.01
    assert throttles[0] > throttles[1] > throttles[2]              # more thrust when slower
    pilot = PilotCore(settings, ControlScript.from_json(""))
    pilot.phase = Phase.STABILISED
    _, controls = run_for(pilot, 0.05, state(V_tas=50.0), t=100.0)
    assert controls.throttle == [1.0] * 4                         # far below: full thrust


def test_flight_path_hold_pitches_toward_the_glide_path_within_the_alpha_limit():
    gains = LawGains()
    kwargs = dict(alpha_limit=12 * DEG, nz_max=2.0, nz_min=0.0, gains=gains, V_tas=75.0)
    below = flight_path_rate_command(-3 * DEG, -5 * DEG, 6 * DEG, 1.0, **kwargs)
    above = flight_path_rate_command(-3 * DEG, -1 * DEG, 6 * DEG, 1.0, **kwargs)
    assert below == pytest.approx(gains.gamma_to_rate * 2 * DEG) and above < 0
    far_below = flight_path_rate_command(-3 * DEG, -20 * DEG, 6 * DEG, 1.0, **kwargs)
    assert far_below == pytest.approx(gains.max_approach_rate)
    near_stall = flight_path_rate_command(-3 * DEG, -8 * DEG, 13 * DEG, 1.0, **kwargs)
    assert near_stall < 0                       # the autopilot does not pull past the alpha limit


@pytest.mark.parametrize("overrides, expected", [
    (dict(altitude=100.0, vel_down=4.0 + 2.0), Upset.NONE),          # 2 m/s beyond the approach sink
    (dict(altitude=100.0, vel_down=4.0 + 3.0), Upset.WINDSHEAR),     # 3 m/s (> 500 ft/min) beyond it
    (dict(altitude=600.0, vel_down=4.0 + 3.0), Upset.NONE),          # too high for a windshear
    (dict(altitude=100.0, vel_down=4.0, V_tas=80.0 + 8.0), Upset.WINDSHEAR),   # 16 kt fast
    (dict(altitude=100.0, vel_down=4.0, V_tas=80.0 + 6.0), Upset.NONE),
])
def test_windshear_is_recognised_on_the_sink_rate_or_airspeed_deviation_of_the_approach(overrides, expected):
    limits = Thresholds(windshear_sink_deviation=2.54, windshear_airspeed_gain=7.5)
    assert classify_upset(state(**overrides), 80.0, limits, approach_sink_rate=4.0) == expected


def test_sink_rate_and_airspeed_gain_criteria_are_off_by_default():
    assert classify_upset(state(altitude=100.0, vel_down=5.9, V_tas=120.0), 80.0) == Upset.NONE


def approach_settings(**overrides) -> PilotSettings:
    values = dict(approach_mode=True, approach_flight_path=-3 * DEG, reference_airspeed=80.0,
                  trim_throttle=0.3, reaction_delay=1.0,
                  thresholds=Thresholds(windshear_sink_deviation=2.54, windshear_airspeed_gain=7.5))
    values.update(overrides)
    return PilotSettings(**values)


def test_approach_mode_holds_the_glide_path_and_the_reference_airspeed():
    pilot = PilotCore(approach_settings(), ControlScript.from_json(""))
    _, controls = run_for(pilot, 1.0, state(gamma=-5 * DEG, vel_down=4.0, V_tas=76.0, altitude=300.0))
    assert pilot.phase == Phase.MONITOR
    assert controls.column > 0                   # below the glide path: pitch up
    assert controls.throttle[0] == pytest.approx(0.3 + LawGains().speed_to_throttle * 4.0)
    pilot = PilotCore(approach_settings(), ControlScript.from_json(""))
    _, controls = run_for(pilot, 1.0, state(gamma=-1 * DEG, vel_down=1.0, V_tas=84.0, altitude=300.0))
    assert controls.column < 0 and controls.throttle[0] < 0.3   # above it and fast: down, less thrust


def test_approach_mode_is_off_by_default_and_the_controls_are_held():
    pilot = PilotCore(PilotSettings(trim_throttle=0.3), ControlScript.from_json(""))
    _, controls = run_for(pilot, 1.0, state(gamma=-5 * DEG, V_tas=70.0, altitude=300.0))
    assert controls.column == 0.0 and controls.throttle == [0.3] * 4


def test_approach_in_a_headwind_surge_ends_in_the_escape_at_maximum_thrust():
    pilot = PilotCore(approach_settings(), ControlScript.from_json(""))
    surge = state(gamma=-3 * DEG, vel_down=4.0, V_tas=88.0, altitude=150.0)   # 16 kt fast
    t, _ = run_for(pilot, 0.5, surge)
    assert pilot.phase == Phase.REACTING and pilot.upset == Upset.WINDSHEAR
    _, controls = run_for(pilot, 1.0, surge, t=t)
    assert pilot.phase == Phase.WINDSHEAR_ESCAPE and not pilot.approach_engaged
    assert controls.throttle == [1.0] * 4


def test_windshear_escape_is_held_while_the_energy_falls_or_the_airspeed_is_high():
    pilot = PilotCore(approach_settings(reaction_delay=0.0), ControlScript.from_json(""))
    pilot.phase, pilot.phase_start = Phase.WINDSHEAR_ESCAPE, 0.0
    t, _ = run_for(pilot, 12.0, state(vel_down=-5.0, V_tas=90.0, altitude=150.0))   # climbing but fast
    assert pilot.phase == Phase.WINDSHEAR_ESCAPE
    decelerating = [state(vel_down=-5.0, V_tas=84.0 - 0.02 * n, altitude=150.0) for n in range(200)]
    for aircraft in decelerating:                # climbing 5 m/s, losing 2 m/s2: energy falls
        t += 0.01
        pilot.step(t, 0.01, aircraft, 0.0)
    assert pilot.energy_rate < 0 and pilot.phase == Phase.WINDSHEAR_ESCAPE
    t, _ = run_for(pilot, 3.0, state(vel_down=-5.0, V_tas=80.0, altitude=150.0), t=t)
    assert pilot.phase == Phase.PULL_OUT         # climbing, energy rising, airspeed back: out of it


def test_energy_rate_adds_the_climb_and_the_airspeed_change():
    pilot = PilotCore(PilotSettings(), ControlScript.from_json(""))
    t = 0.0
    for n in range(1000):                        # 10 s at +1 m/s2, sinking 3 m/s
        t += 0.01
        pilot.step(t, 0.01, state(V_tas=70.0 + 0.01 * n, vel_down=3.0, theta=0.0), 0.0)
    assert pilot.energy_rate == pytest.approx(-3.0 + 80.0 * 1.0 / G0, rel=0.02)


def test_equivalent_airspeed_from_the_air_density():
    assert state(V_tas=200.0).V_eas == pytest.approx(200.0)                   # sea-level density
    assert state(V_tas=200.0, rho=1.225 / 4).V_eas == pytest.approx(100.0)


def test_nose_low_pull_out_near_vmo_uses_speed_brakes_with_hysteresis():
    settings = PilotSettings(reaction_delay=0.0, speedbrake_airspeed=180.0, reference_airspeed=120.0)
    pilot = PilotCore(settings, ControlScript.from_json(""))
    pilot.phase = Phase.PULL_OUT
    dive = dict(theta=-30 * DEG, phi=0.0, alpha=3 * DEG)
    _, controls = run_for(pilot, 0.05, state(V_tas=185.0, **dive))
    assert controls.speedbrake_handle == 1.0 and controls.throttle == [0.0] * 4
    _, controls = run_for(pilot, 0.05, state(V_tas=175.0, **dive), t=0.05)
    assert controls.speedbrake_handle == 1.0                   # within the 10 m/s band: still out
    _, controls = run_for(pilot, 0.05, state(V_tas=169.0, **dive), t=0.1)
    assert controls.speedbrake_handle == 0.0                   # slow enough: in
    # high true airspeed, low equivalent airspeed (at altitude): no speed brakes
    _, controls = run_for(pilot, 0.05, state(V_tas=250.0, rho=0.41, **dive), t=0.15)
    assert controls.speedbrake_handle == 0.0
    # nose up, still pulling: out, into the stabilised phase (retracting them mid-pull is a
    # load-factor step); the pull relaxed below speedbrake_retract_nz: in, whatever the speed
    _, controls = run_for(pilot, 0.05, state(V_tas=185.0, **dive), t=0.2)
    assert controls.speedbrake_handle == 1.0
    pulling = state(V_tas=185.0, theta=5 * DEG, alpha=3 * DEG, nz=2.0)
    _, controls = run_for(pilot, 0.05, pulling, t=0.25)
    assert controls.speedbrake_handle == 1.0 and pilot.phase == Phase.PULL_OUT
    pilot.phase = Phase.STABILISED
    _, controls = run_for(pilot, 0.05, pulling, t=0.3)
    assert controls.speedbrake_handle == 1.0
    _, controls = run_for(pilot, 0.05, state(V_tas=185.0, theta=5 * DEG, alpha=3 * DEG, nz=1.4), t=0.35)
    assert controls.speedbrake_handle == 0.0


def test_nose_up_in_the_roll_out_the_speed_brakes_come_in():
    pilot = PilotCore(PilotSettings(reaction_delay=0.0, speedbrake_airspeed=180.0, reference_airspeed=120.0),
                      ControlScript.from_json(""))
    pilot.phase = Phase.ROLL_TO_LEVEL
    _, controls = run_for(pilot, 0.05, state(V_tas=185.0, theta=-30 * DEG, phi=80 * DEG, alpha=3 * DEG))
    assert controls.speedbrake_handle == 1.0
    _, controls = run_for(pilot, 0.05, state(V_tas=185.0, theta=5 * DEG, phi=80 * DEG, alpha=3 * DEG), t=0.05)
    assert controls.speedbrake_handle == 0.0


def test_a_stall_recovery_keeps_the_speed_brakes_in_even_when_fast():
    pilot = PilotCore(PilotSettings(reaction_delay=0.0), ControlScript.from_json(""))
    pilot.phase = Phase.STALL_UNLOAD
    pilot.upset = Upset.STALL
    _, controls = run_for(pilot, 0.05, state(V_tas=200.0, theta=-20 * DEG, alpha=20 * DEG))
    assert controls.speedbrake_handle == 0.0                   # AC 120-109: speed brakes retracted


@pytest.mark.parametrize("upset, expected", [(Upset.STALL, 0.9), (Upset.WINDSHEAR, 0.9),
                                             (Upset.NOSE_LOW_HIGH_BANK, 0.3)])
def test_the_climb_after_a_stall_or_windshear_is_flown_at_climb_thrust(upset, expected):
    settings = PilotSettings(reaction_delay=0.0, reference_airspeed=80.0, trim_throttle=0.3,
                             climb_throttle=0.9)
    pilot = PilotCore(settings, ControlScript.from_json(""))
    pilot.phase, pilot.upset = Phase.STABILISED, upset
    _, controls = run_for(pilot, 0.05, state(V_tas=80.0, theta=10 * DEG, gamma=2 * DEG))
    assert controls.throttle == [pytest.approx(expected)] * 4     # at the reference speed
    _, controls = run_for(pilot, 0.05, state(V_tas=85.0, theta=10 * DEG, gamma=2 * DEG), t=0.05)
    assert controls.throttle[0] == pytest.approx(expected - LawGains().speed_to_throttle * 5.0)   # fast


#: the controls other than the throttles (the pilot unit's outputs of the same names)
CONTROLS = ("column", "wheel", "pedal", "stab_trim_cmd", "speedbrake_handle", "flap_lever", "gear_lever")


def test_step_from_reads_the_readings_and_writes_the_outputs_by_their_names():
    """The facade's path (a dict of readings in, the outputs written back) flies as ``step`` does."""
    settings = PilotSettings(reaction_delay=0.2, script_end_time=0.5)
    by_state = PilotCore(settings, ControlScript.from_json('{"column": [[0, 0.1], [0.5, -0.3]]}'))
    by_dict = PilotCore(settings, ControlScript.from_json('{"column": [[0, 0.1], [0.5, -0.3]]}'))
    t, phases = 0.0, set()
    for k in range(300):
        t += 0.01
        reading = state(alpha=(3 + 0.1 * k) * DEG, phi=0.4 * k * DEG, q=0.01, nz=1.2, rho=0.9)
        controls = by_state.step(t, 0.01, reading, -0.02)
        values = dict(vars(reading), psi=0.3, stabilizer=-0.02)
        by_dict.step_from(t, 0.01, values)
        expected = {name: getattr(controls, name) for name in CONTROLS}
        expected.update({f"throttle_{n}": controls.throttle[n - 1] for n in range(1, 5)})
        expected.update(phase=by_state.phase, upset_kind=by_state.upset,
                        stick_shaker=int(by_state.stick_shaker))
        assert {name: values[name] for name in expected} == expected, k
        phases.add(by_dict.phase)
    assert {Phase.SCRIPT, Phase.REACTING, Phase.STALL_UNLOAD} <= phases

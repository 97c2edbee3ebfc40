"""The pilot's settings are its FMU parameters, and the phase-exit thresholds are settings.

Every ``PilotSettings`` / ``Thresholds`` field with setting metadata is a parameter of the built
Pilot FMU with the field's unit, range and default; the thresholds that were literals in the
phase logic keep their values and move the phase exits when changed.
"""

from __future__ import annotations

import dataclasses
import math

import pytest
from fmpy import read_model_description

from upset_pilot import ControlScript, PilotCore, PilotSettings
from upset_pilot.laws import DEG
from upset_pilot.pilot import Phase
from upset_pilot.recognition import AircraftState, Thresholds

PHASE_EXITS = {"alpha_rate_filter_time": 0.3, "level_bank": 10 * DEG, "level_roll_rate": 5 * DEG,
               "windshear_exit_climb_rate": 2.0, "pullout_pitch_tolerance": 3 * DEG,
               "stall_recovery_min_time": 2.0}

#: literals of the phase logic and recognition that became settings, at their former values
FORMER_LITERALS = {"windshear_escape_min_time": 10.0, "windshear_alpha_margin": 1 * DEG,
                   "airspeed_rate_filter_time": 1.0, "rolling_unload_bank": 90 * DEG,
                   "rolling_pull_bank": 60 * DEG, "full_wheel": 0.95, "overspeed_margin": 15.0,
                   "speedbrake_hysteresis": 10.0}
RECOGNITION_LITERALS = {"pitch_up": 25 * DEG, "pitch_down": -10 * DEG, "bank": 45 * DEG,
                        "windshear_sink_rate": 6.0, "windshear_max_altitude": 450.0, "yaw_rate": 5 * DEG,
                        "sideslip": 6 * DEG}


def state(**overrides) -> AircraftState:
    values = dict(alpha=3 * DEG, beta=0.0, V_tas=80.0, p=0.0, q=0.0, r=0.0, phi=0.0, theta=3 * DEG,
                  gamma=0.0, nz=1.0, altitude=600.0, vel_down=0.0)
    values.update(overrides)
    return AircraftState(**values)


def pilot_in(phase: Phase, **settings) -> PilotCore:
    pilot = PilotCore(PilotSettings(**settings), ControlScript.from_json(""))
    pilot.phase = phase
    return pilot


def phase_complete(pilot: PilotCore, t: float, reading: AircraftState) -> bool:
    """Whether the pilot's phase is done at ``t`` with the instruments reading ``reading``."""
    pilot.read_instruments(reading)
    return pilot._phase_complete(t)


def rolling_nz_target(pilot: PilotCore, reading: AircraftState) -> float:
    """The load factor the pilot targets rolling to wings level with the instruments reading ``reading``."""
    pilot.read_instruments(reading)
    return pilot._rolling_nz_target()


@pytest.mark.parametrize("settings", [PilotSettings, Thresholds])
def test_every_setting_is_a_parameter_with_its_unit_range_and_default(build_fmu, settings):
    variables = {v.name: v for v in read_model_description(str(build_fmu("pilot"))).modelVariables}
    defaults = settings()
    fields = [f for f in dataclasses.fields(settings) if "description" in f.metadata]
    assert fields
    for item in fields:
        variable = variables[item.name]
        meta = item.metadata
        assert variable.causality == "parameter", item.name
        assert float(variable.start) == pytest.approx(float(getattr(defaults, item.name))), item.name
        assert variable.description == meta["description"]
        if variable.type == "Real":
            assert variable.unit == meta["unit"], item.name
            for bound, declared in ((meta["low"], variable.min), (meta["high"], variable.max)):
                assert (declared is None) if math.isinf(bound) else float(declared) == bound, item.name


def test_the_phase_exit_thresholds_keep_their_values():
    defaults = PilotSettings()
    for name, value in PHASE_EXITS.items():
        assert getattr(defaults, name) == pytest.approx(value), name


def test_the_roll_to_level_exit_follows_level_bank_and_level_roll_rate():
    level = state(phi=8 * DEG, p=3 * DEG)
    assert phase_complete(pilot_in(Phase.ROLL_TO_LEVEL), 0.0, level)
    assert not phase_complete(pilot_in(Phase.ROLL_TO_LEVEL, level_bank=5 * DEG), 0.0, level)
    assert not phase_complete(pilot_in(Phase.ROLL_TO_LEVEL, level_roll_rate=2 * DEG), 0.0, level)


def test_the_pull_out_exit_follows_the_pitch_tolerance():
    near = state(theta=10 * DEG + 2.5 * DEG, gamma=1 * DEG)     # climb_pitch 10 deg
    assert phase_complete(pilot_in(Phase.PULL_OUT), 0.0, near)
    assert not phase_complete(pilot_in(Phase.PULL_OUT, pullout_pitch_tolerance=2 * DEG), 0.0, near)


def test_the_stall_unload_lasts_its_minimum_time():
    unloaded = state(alpha=5 * DEG)
    pilot = pilot_in(Phase.STALL_UNLOAD)
    assert not phase_complete(pilot, 1.9, unloaded) and phase_complete(pilot, 2.1, unloaded)
    assert not phase_complete(pilot_in(Phase.STALL_UNLOAD, stall_recovery_min_time=3.0), 2.1, unloaded)


def test_the_windshear_escape_ends_climbing_faster_than_its_exit_rate():
    pilot = pilot_in(Phase.WINDSHEAR_ESCAPE)
    pilot.energy_rate = 1.0
    climbing = state(vel_down=-2.5)
    assert phase_complete(pilot, 11.0, climbing)
    slower = pilot_in(Phase.WINDSHEAR_ESCAPE, windshear_exit_climb_rate=3.0)
    slower.energy_rate = 1.0
    assert not phase_complete(slower, 11.0, climbing)


def test_the_alpha_rate_filter_time_sets_the_reading_lag():
    fast, slow = pilot_in(Phase.MONITOR), pilot_in(Phase.MONITOR, alpha_rate_filter_time=1.0)
    for pilot in (fast, slow):
        pilot._update_alpha_rate(0.0, 0.1)
        pilot._update_alpha_rate(0.01, 0.1)                     # 0.1 rad/s step in the rate
    assert fast.alpha_rate == pytest.approx(0.1 * 0.1 / 0.3)
    assert slow.alpha_rate == pytest.approx(0.1 * 0.1 / 1.0)


def test_the_former_literals_keep_their_values():
    for name, value in FORMER_LITERALS.items():
        assert getattr(PilotSettings(), name) == pytest.approx(value), name
    for name, value in RECOGNITION_LITERALS.items():
        assert getattr(Thresholds(), name) == pytest.approx(value), name


def test_the_windshear_escape_lasts_its_minimum_time():
    climbing = state(vel_down=-2.5)
    for minimum, done in ((10.0, True), (12.0, False)):
        pilot = pilot_in(Phase.WINDSHEAR_ESCAPE, windshear_escape_min_time=minimum)
        pilot.energy_rate = 1.0
        assert phase_complete(pilot, 11.0, climbing) is done


def test_the_rolling_pull_starts_within_rolling_pull_bank():
    nose_low = state(phi=50 * DEG, theta=-20 * DEG)
    assert rolling_nz_target(pilot_in(Phase.ROLL_TO_LEVEL), nose_low) > 1.0
    assert rolling_nz_target(pilot_in(Phase.ROLL_TO_LEVEL, rolling_pull_bank=40 * DEG), nose_low) == 1.0


def test_the_upset_bank_threshold_moves_the_recognition():
    from upset_pilot.recognition import Upset, classify_upset

    banked = state(phi=50 * DEG)
    assert classify_upset(banked, 80.0) == Upset.NOSE_LOW_HIGH_BANK
    assert classify_upset(banked, 80.0, Thresholds(bank=55 * DEG)) == Upset.NONE

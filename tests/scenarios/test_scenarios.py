"""The six thesis upset scenarios (thesis table 4.1, section 4.1) and scenario 7 (China Airlines
006, a high-altitude upset not in the thesis) flown end to end on the full co-simulation: each
reaches the upset its source describes and the recovery pilot recovers it.

Every test trims once and flies its scenario once (about 10-20 s wall each on two cores); the
upset numbers asserted are the thesis' own description (section 4.1 / 4.3, figs 4.1-4.6), the
recovery is the scenario's [recovery] criteria (analysis.recovery) plus the pilot phase flown.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

PROJECT_ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = PROJECT_ROOT / "scenarios"
DEG = math.pi / 180.0

# upset_pilot.pilot.Phase values (the pilot's "phase" output)
STALL_UNLOAD, ROLL_TO_LEVEL, WINDSHEAR_ESCAPE, PULL_OUT, STABILISED = 3, 5, 6, 7, 8


@pytest.fixture(scope="session")
def fmus_built(built_fmus):
    """Every unit's FMU built from source (rebuilt only when its source changed; tests/conftest.py)."""
    return built_fmus


@dataclass
class Flown:
    """One flown scenario: the analysis flight and the run summary (scenario criteria)."""

    flight: object
    summary: object

    def deg(self, name: str) -> np.ndarray:
        return self.flight[name] / DEG

    def phases(self) -> set[int]:
        return set(self.flight["pilot.phase"].astype(int).tolist())


def fly(name: str, tmp_path: Path, **kwargs) -> Flown:
    from upset import api

    log = tmp_path / f"{name}.mcap"
    run = api.run(SCENARIOS / f"{name}.toml", log, **kwargs)
    return Flown(api.flight(log), run.summary)


def assert_recovered(flown: Flown, recovery_phase: int) -> None:
    s = flown.summary
    assert s.recovered, f"not recovered: {s.as_display()}"
    assert recovery_phase in flown.phases(), f"pilot never flew phase {recovery_phase}: {flown.phases()}"
    assert STABILISED in flown.phases()
    assert float(flown.flight["altitude"].min()) > 50.0          # no ground contact on the way


@pytest.fixture(scope="module")
def s1_flown(fmus_built, tmp_path_factory) -> Flown:
    return fly("s1_nagoya_deep_stall", tmp_path_factory.mktemp("s1"), duration=60.0)


@pytest.fixture(scope="module")
def s4_flown(fmus_built, tmp_path_factory) -> Flown:
    return fly("s4_pittsburgh_rudder", tmp_path_factory.mktemp("s4"), duration=40.0)


def test_s1_nagoya_reaches_the_deep_stall_and_recovers(s1_flown):
    flown = s1_flown
    assert flown.deg("theta").max() > 50.0                        # "a little over 50 deg"
    alpha = flown.deg("alpha")
    assert 60.0 < alpha.max() < 75.0                              # deep stall (thesis: 65 deg average)
    above_60 = float(np.sum(alpha > 60.0) * np.median(np.diff(flown.flight.time)))
    assert 2.0 < above_60 < 6.0                                   # thesis 4.3 fn. 12: "about 3 to 4 s"
    assert flown.flight["nz"].min() < 0.5                         # pushing: about 0.27 g in the thesis
    assert flown.deg("controls.stabilizer").min() < -11.9         # full nose-up trim reached
    assert_recovered(flown, STALL_UNLOAD)
    assert flown.deg("controls.stabilizer")[-1] > -8.0            # the pilot took the nose-up trim out


@pytest.mark.xfail(strict=True, reason="thesis 4.3: about +-10 deg of sideslip from the turbulence in the "
                   "stall; here the deep stall stays laterally well behaved, -3 .. +5 deg with light "
                   "turbulence and no more with moderate (scenario notes)")
def test_s1_turbulence_develops_about_10_deg_of_sideslip_in_the_stall(s1_flown):
    assert np.abs(s1_flown.deg("beta")).max() > 8.0


def test_s2_gthof_reaches_a_milder_stall_and_recovers(fmus_built, tmp_path):
    flown = fly("s2_gthof_stall", tmp_path, duration=75.0)
    after_go_around = flown.flight.time > 30.0
    peak_alpha = flown.deg("alpha")[after_go_around].max()
    assert 16.0 < peak_alpha < 30.0                               # stalled, but alpha under 30 deg
    assert flown.deg("theta").max() > 30.0                        # the thrust / trim pitch-up
    assert_recovered(flown, STALL_UNLOAD)
    assert flown.summary.recovery_time > 43.0                     # after the signal (after_time)


def test_s3_stansted_rolls_past_75_deg_and_recovers(fmus_built, tmp_path):
    flown = fly("s3_stansted_roll", tmp_path, duration=40.0)
    assert np.abs(flown.deg("phi")).max() > 75.0                  # "rolled the aircraft to 90 deg"
    assert flown.deg("phi").min() < -75.0                         # to the left
    assert flown.deg("theta").min() < -15.0                       # the nose falls
    assert_recovered(flown, ROLL_TO_LEVEL)


def test_s4_pittsburgh_rudder_hardover_needs_asymmetric_thrust_and_recovers(s4_flown):
    flown = s4_flown
    f = flown.flight
    assert flown.deg("controls.rudder").max() > 20.0              # the hardover
    assert 45.0 < -flown.deg("phi").min() < 66.0                  # thesis recoveries: -39 .. -66 deg
    assert flown.deg("phi").max() < 10.0                          # to the left, no overshoot
    assert -30.0 < flown.deg("theta").min() < -15.0               # thesis fig 4.4: about -20 deg
    assert 300.0 < flown.summary.altitude_lost < 600.0            # fig 4.4: about 6,000 -> 4,500 ft
    assert flown.summary.nz_max < 2.3                             # thesis: 1.2 .. 2.3 g
    assert np.abs(flown.deg("beta")).max() > 5.0
    left = (f["pilot.throttle_1"] + f["pilot.throttle_2"]) / 2
    right = (f["pilot.throttle_3"] + f["pilot.throttle_4"]) / 2
    assert np.abs(left - right).max() > 0.9                       # asymmetric thrust used
    assert_recovered(flown, ROLL_TO_LEVEL)


@pytest.mark.xfail(strict=True, reason="thesis 4.3: peak sideslip 9-11 deg; here 15 deg, the static balance "
                   "of full (25 deg) rudder against Cn_beta, near 17 deg (CR-2144's derivatives give 15-18); "
                   "the sideslip drag and pitch terms do not set it (scenario notes)")
def test_s4_peak_sideslip_is_the_thesis_9_to_11_deg(s4_flown):
    assert 9.0 <= np.abs(s4_flown.deg("beta")).max() <= 11.5


def test_s5_charlotte_microburst_on_the_ils_is_escaped(fmus_built, tmp_path):
    flown = fly("s5_charlotte_microburst", tmp_path)
    f = flown.flight
    kt = 0.514444
    headwind = -f["atmosphere.wind_north"] / kt                   # the approach heads north
    assert flown.deg("controls.flaps").max() == pytest.approx(20.0, abs=0.5)     # thesis fig 4.5
    approach = (f.time > 5.0) & (f.time < 20.0)                   # the ILS flown before the shear
    assert np.abs(flown.deg("gamma")[approach] + 3.0).max() < 1.0
    assert headwind.max() > 33.0 and headwind.min() < -22.0       # accident: ~35 kt head, ~25 kt tail
    assert headwind.max() - headwind.min() > 59.0                 # accident: 61 kt (61.0 here)
    assert f["atmosphere.wind_down"].max() > 10.0                 # the downdraft
    escape = f["pilot.phase"] == WINDSHEAR_ESCAPE
    assert escape.any() and (f["pilot.throttle_1"][escape] == 1.0).all()    # maximum thrust
    assert flown.deg("theta")[escape].max() > 14.0                # pitch toward 15 deg
    assert 12.0 < flown.deg("alpha").max() < 15.0                 # held near, below, the shaker (14)
    assert float(f["altitude"].min()) > 50.0
    assert_recovered(flown, WINDSHEAR_ESCAPE)


def test_s6_pilot_induced_stall_and_recovery(fmus_built, tmp_path):
    flown = fly("s6_pilot_induced_stall", tmp_path, duration=66.0)
    t = flown.flight.time
    alpha = flown.deg("alpha")
    assert alpha.max() > 35.0                                     # deep past the 23 deg stall (fig 4.6)
    assert t[np.argmax(alpha)] < 37.0                             # the peak while tracking / at FD off
    assert 17.0 < flown.deg("theta").max() < 25.0                 # the tracked pitch profile
    assert flown.deg("theta").min() < -12.0                       # the nose-down recovery
    assert flown.deg("controls.stabilizer").min() < -9.0          # trimmed nose up while tracking
    assert_recovered(flown, STALL_UNLOAD)
    assert flown.summary.recovery_time > 35.0                     # after the flight director is off


@pytest.fixture(scope="module")
def s7_flown(fmus_built, tmp_path_factory) -> Flown:
    return fly("s7_china_airlines_006", tmp_path_factory.mktemp("s7"))


def test_s7_china_airlines_006_rolls_and_dives_when_the_wing_leveler_lets_go_and_recovers(s7_flown):
    flown = s7_flown
    f = flown.flight
    assert f["altitude"][0] > 12000.0                             # FL410 (12,497 m)
    failed = f.time > 20.0                                        # engine 4 failed at 10 s, spun down
    assert f["propulsion.thrust_4"][failed].max() < 0.05 * f["propulsion.thrust_1"][failed].min()
    assert np.abs(f["pilot.pedal"][f["pilot.phase"] < ROLL_TO_LEVEL]).max() == 0.0  # no rudder used
    autopilot = (f.time > 10.0) & (f["pilot.phase"] < ROLL_TO_LEVEL)
    assert f["pilot.wheel"][autopilot].min() == pytest.approx(-0.15)   # its aileron authority ran out
    assert flown.deg("phi").max() > 60.0                          # rolled right past 60 deg
    assert flown.deg("theta").min() < -30.0                       # and dived
    assert_recovered(flown, ROLL_TO_LEVEL)
    # the pull-out's 2.5 g limit bounds a pitch-rate command; the load factor follows it within 1 %
    assert flown.summary.nz_max < 2.5 * 1.01


@pytest.mark.xfail(strict=True, reason="the dive reaches about M 1.07, past the flaps-up drag data's last "
                   "Mach column (M 0.92), where every aero table holds its edge value: the model has no "
                   "transonic effects there (scenario 7's notes)")
def test_s7_dive_stays_within_the_mach_range_of_the_drag_data(s7_flown):
    f = s7_flown.flight
    mach = f["V_tas"] / f["atmosphere.speed_of_sound"]
    assert float(mach.max()) <= 0.92


def _upset_reached(name: str, flown: Flown) -> bool:
    """The upset of scenario ``name`` (the thesis' description, section 4.1), whatever the model."""
    f = flown.flight
    if name == "s1_nagoya_deep_stall":
        return flown.deg("theta").max() > 45.0                    # the pitch-up past 45 deg
    if name == "s2_gthof_stall":
        return flown.deg("alpha")[f.time > 30.0].max() > 16.0     # stalled after the go-around
    if name == "s3_stansted_roll":
        return flown.deg("phi").min() < -75.0                     # the large roll to the left
    if name == "s4_pittsburgh_rudder":
        return flown.deg("controls.rudder").max() > 20.0 and flown.deg("phi").min() < -40.0
    if name == "s5_charlotte_microburst":
        return bool((f["pilot.phase"] == WINDSHEAR_ESCAPE).any())  # the shear recognised and escaped
    if name == "s6_pilot_induced_stall":
        return flown.deg("alpha").max() > 19.0                    # past the 19 deg stall
    raise ValueError(name)


#: Each scenario flown to just past its upset (s for the original model's check).
UPSET_BY = {"s1_nagoya_deep_stall": 35.0, "s2_gthof_stall": 46.0, "s3_stansted_roll": 20.0,
            "s4_pittsburgh_rudder": 16.0, "s5_charlotte_microburst": 62.0, "s6_pilot_induced_stall": 36.0}


@pytest.mark.parametrize("name", sorted(UPSET_BY))
def test_every_scenario_reaches_its_upset_with_the_original_model(fmus_built, tmp_path, name):
    """The original B-747 model (data extrapolated past their alpha range) flies each scenario into
    its upset. Its recoveries are not asserted: past alpha 25 deg the extrapolated data are not a
    model of the airplane (README.md, "The other aero variants")."""
    flown = fly(name, tmp_path, duration=UPSET_BY[name], values={"aero.variant": "original_extrapolate"})
    assert _upset_reached(name, flown), flown.summary.as_display()


@pytest.mark.parametrize("name", sorted(UPSET_BY))
def test_every_scenario_with_the_roll_model_reaches_its_upset_and_recovers(fmus_built, tmp_path, name):
    """The roll model as the thesis flew it (section 4.3: the aerodynamic asymmetry AeroAsym as the
    onset disturbance, no turbulence): each upset is reached and recovered; in the stalls the
    asymmetry rolls the airplane off with large sideslip (thesis 3.5.3, fig 4.6 example 3)."""
    flown = fly(name, tmp_path, values={"aero.variant": "roll", "aero.aero_asym": 1,
                                        "atmosphere.turbulence_model": 0})
    assert _upset_reached(name, flown), flown.summary.as_display()
    assert flown.summary.recovered, f"not recovered: {flown.summary.as_display()}"
    assert STABILISED in flown.phases()
    if name in ("s1_nagoya_deep_stall", "s6_pilot_induced_stall"):
        assert np.abs(flown.deg("beta")).max() > 10.0             # "very large sideslip"
    if name == "s6_pilot_induced_stall":
        assert np.abs(flown.deg("phi")).max() > 45.0              # "relatively large roll"
        pulling = np.flatnonzero(flown.flight["pilot.phase"] == PULL_OUT)
        assert pulling.size and flown.deg("alpha")[pulling[0]:].max() < 19.0   # no secondary stall

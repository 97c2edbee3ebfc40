"""Trim through the FMUs against the CR-2144 flight conditions (b747_facts.json), and its limits.

The trim (``upset.trim``) solves for angle of attack, stabilizer and throttle so that one
co-simulation step from the trimmed state has nx = sin(theta), nz = cos(theta), q_dot = 0. The
published conditions are those of NASA CR-2144 Table IX-3 as transcribed in
``../shared/data/b747/b747_facts.json`` (``flight_conditions_CR2144``); alpha there is referred to
the fuselage reference line, which is the body x axis of the EOM unit.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from master.checks import SystemCheckError
from master.instances import InstancePool, new_instance
from master.runner import Simulation, Swap
from master.ssp import read_ssd
from upset.build import default_data_dir
from upset.trim import TRIM_TOLERANCE, TrimError, TrimRequest, trim

DEG = math.pi / 180.0
FT = 0.3048
LB = 0.45359237
FACTS = default_data_dir() / "b747" / "b747_facts.json"
#: Largest accepted |alpha_trim - alpha_published| [deg]. CR-2144's alphas come from the same
#: graphs the database digitises; the largest deviation is at FC5 (the Mach interpolation of graph
#: 2.0-8, docs/aero_b747.md).
ALPHA_TOLERANCE_DEG = 1.0
#: Largest accepted |stabilizer_trim - stabilizer_published| [deg] (FC2, the one published value).
STABILIZER_TOLERANCE_DEG = 0.5
#: The variant CR-2144 describes (the enhanced model is identical below the stall).
VARIANT = "original_extrapolate"


def _conditions() -> dict[str, dict]:
    if not FACTS.is_file():
        pytest.fail(f"data file {FACTS} not found (set UPSET_DATA_DIR)")
    return json.loads(FACTS.read_text(encoding="utf-8"))["flight_conditions_CR2144"]


def _isa(altitude_m: float) -> tuple[float, float]:
    """ISA (ISO 2533) density [kg/m3] and speed of sound [m/s], troposphere and lower stratosphere."""
    temperature = max(288.15 - 0.0065 * altitude_m, 216.65)
    if altitude_m <= 11_000.0:
        density = 1.225 * (temperature / 288.15) ** 4.2559
    else:
        density = 0.36392 * math.exp(-(altitude_m - 11_000.0) / 6341.6)
    return density, math.sqrt(1.4 * 287.053 * temperature)


#: The "sea-level" conditions are free-air derivative conditions; the EOM's altitude is the height
#: above the runway, where ground effect acts below about one span (60 m). They are trimmed at this
#: height with the airspeed raised to keep the published dynamic pressure.
OUT_OF_GROUND_EFFECT = 150.0


def _request(condition: dict) -> TrimRequest:
    altitude = condition["h_ft"] * FT
    density, sound = _isa(altitude)
    airspeed = condition["VT_fps"] * FT if "VT_fps" in condition else condition["M"] * sound
    if altitude < OUT_OF_GROUND_EFFECT:
        airspeed *= math.sqrt(density / _isa(OUT_OF_GROUND_EFFECT)[0])
        altitude = OUT_OF_GROUND_EFFECT
    config = condition["config"]
    flaps_match = re.match(r"flaps (\d+)", config)
    flaps = float(flaps_match.group(1)) * DEG if flaps_match else 0.0
    gear = 1.0 if "gear down" in config else 0.0
    return TrimRequest(altitude=altitude, airspeed=airspeed, flaps=flaps, gear=gear,
                       mass=condition["W_lb"] * LB)


def _trim(default_ssd: Path, request: TrimRequest, variant: str = VARIANT):
    simulation = Simulation(read_ssd(default_ssd), 0.01, {"aero": {"variant": variant}})
    return trim(simulation, request)


@pytest.mark.parametrize("name", ["FC1_landing", "FC2_power_approach", "FC5", "FC7", "FC9_cruise", "FC10"])
def test_trim_lands_close_to_the_published_cr2144_alpha(default_ssd, name):
    condition = _conditions()[name]
    result = _trim(default_ssd, _request(condition))
    deviation = result.alpha / DEG - condition["alpha_deg"]
    line = (f"{name}: alpha {result.alpha / DEG:.2f} deg (CR-2144 {condition['alpha_deg']}, "
            f"deviation {deviation:+.2f}), stabilizer {result.stabilizer / DEG:.2f} deg")
    if "stab_deg" in condition:
        stab_deviation = result.stabilizer / DEG - condition["stab_deg"]
        line += f" (CR-2144 {condition['stab_deg']}, deviation {stab_deviation:+.2f})"
        assert abs(stab_deviation) < STABILIZER_TOLERANCE_DEG, line
    print(line, f"elevator {result.elevator / DEG:.2f} deg, throttle {result.throttle:.3f}")
    assert max(abs(r) for r in result.residual) < TRIM_TOLERANCE
    assert abs(deviation) < ALPHA_TOLERANCE_DEG, line
    assert result.theta == pytest.approx(result.alpha)            # level flight: pitch = alpha
    assert abs(result.elevator) < 0.1 * DEG                      # trimmed by the stabilizer
    assert 0.0 < result.throttle < 1.0


#: Scenario 7's cruise (China Airlines 006, NTSB AAR-86/03): FL410 near M 0.85; the weight is the
#: scenario's (not published for the accident).
FL410 = 41_000 * FT
S7_MACH = 0.85
S7_MASS_LB = 450_000.0


def _fl410_request(mass_lb: float = S7_MASS_LB) -> TrimRequest:
    return TrimRequest(altitude=FL410, airspeed=S7_MACH * _isa(FL410)[1], flaps=0.0, gear=0.0,
                       mass=mass_lb * LB)


@pytest.mark.parametrize("mass_lb", [S7_MASS_LB, 636_636.0])
def test_cruise_at_fl410_and_mach_085_trims_below_full_throttle(default_ssd, mass_lb):
    """Scenario 7 starts here; the heavier weight is CR-2144's FC9/FC10 weight."""
    result = _trim(default_ssd, _fl410_request(mass_lb))
    print(f"FL410 M 0.85 {mass_lb:.0f} lb: alpha {result.alpha / DEG:.2f} deg, stabilizer "
          f"{result.stabilizer / DEG:.2f} deg, throttle {result.throttle:.3f}")
    assert max(abs(r) for r in result.residual) < TRIM_TOLERANCE
    assert 0.0 < result.alpha / DEG < 6.0
    assert 0.0 < result.throttle < 1.0


def test_a_failed_right_outboard_engine_in_cruise_yaws_the_airplane_right(default_ssd):
    """Engine no. 4 out from the trimmed FL410 cruise: the propulsion yaw moment is the thrust of one
    engine times the outboard arm (69.4 ft, CR-114494) times cos(2.5 deg), nose right; with the
    controls fixed the airplane yaws right at once and sideslips nose right of the wind."""
    system = read_ssd(default_ssd)
    simulation = Simulation(system, 0.01, {"aero": {"variant": VARIANT}, "pilot": {"script_end_time": 1e6}})
    result = trim(simulation, _fl410_request())
    parameters = {**result.parameters}
    parameters["propulsion"] = {**parameters.get("propulsion", {}), "engine_failed_4": 1}
    simulation.parameters = parameters
    run = simulation.run(4.0, record=True)
    thrust_3 = run.series("propulsion", "thrust_3")
    assert np.all(run.series("propulsion", "thrust_4") == 0.0)
    expected = thrust_3 * 69.4 * FT * math.cos(2.5 * DEG)
    np.testing.assert_allclose(run.series("propulsion", "mz"), expected, rtol=1e-6)
    assert expected[0] > 0.0
    time = np.asarray(run.times)
    first_second = time <= 1.0
    r, beta = run.series("eom", "r"), run.series("eom", "beta")
    print(f"engine 4 out: r at 1 s {np.degrees(r[first_second][-1]):.3f} deg/s, "
          f"beta at 2 s {np.degrees(beta[time <= 2.0][-1]):.3f} deg")
    assert np.all(r[first_second][1:] > 0.0)                   # yaws toward the dead engine
    assert beta[time <= 2.0][-1] < 0.0                          # nose right of the relative wind


def test_trim_too_slow_for_the_flap_setting_says_so(default_ssd):
    request = TrimRequest(altitude=300.0, airspeed=100.0 * 0.514444, flaps=0.0, mass=255_000.0)
    with pytest.raises(TrimError) as error:
        _trim(default_ssd, request)
    text = str(error.value)
    assert "angle of attack at its upper limit" in text and "too slow for this flap setting" in text
    assert "flaps 0 deg" in text and "51.4 m/s" in text


def test_a_trimmed_start_stays_steady(default_ssd):
    """Flown from the trim with fixed controls, the airplane holds its state for 5 s."""
    request = TrimRequest(altitude=1000 * FT, airspeed=145 * 0.514444, flight_path=-3 * DEG,
                          flaps=30 * DEG, gear=1.0)
    simulation = Simulation(read_ssd(default_ssd), 0.01, {"aero": {"variant": "enhanced"},
                                                          "pilot": {"script_end_time": 1e6}})
    result = trim(simulation, request)
    simulation.parameters = result.parameters
    run = simulation.run(5.0, record=True)
    alpha = run.series("eom", "alpha")
    q = run.series("eom", "q")
    speed = run.series("eom", "V_tas")
    gamma = run.series("eom", "gamma")
    assert abs(alpha - result.alpha).max() < 0.05 * DEG
    assert abs(q).max() < 0.05 * DEG
    assert abs(speed - request.airspeed).max() < 0.1
    assert abs(gamma - request.flight_path).max() < 0.05 * DEG



def test_trim_goes_through_a_swapped_unit_with_other_variable_names(default_ssd, tmp_path, renamed_fmu):
    """The trim writes propulsion.init_throttle and reads eom.nz: with units swapped for FMUs that
    call them ``throttle_at_start`` and ``load_factor_z`` (and a --map), it gives the same trim."""
    system = read_ssd(default_ssd)
    propulsion = renamed_fmu(system.source_path("propulsion"), tmp_path / "Propulsion.fmu",
                              {"init_throttle": "throttle_at_start"})
    eom = renamed_fmu(system.source_path("eom"), tmp_path / "Eom.fmu", {"nz": "load_factor_z"})
    swaps = [Swap("propulsion", propulsion, {"init_throttle": "throttle_at_start"}),
             Swap("eom", eom, {"nz": "load_factor_z"})]
    request = TrimRequest(altitude=1000.0, airspeed=120.0, flaps=20 * DEG)
    reference = _trim(default_ssd, request)
    simulation = Simulation(system, 0.01, {"aero": {"variant": VARIANT}}, use=swaps)
    swapped = trim(simulation, request)
    assert swapped.alpha == pytest.approx(reference.alpha, abs=1e-9)
    assert swapped.throttle == pytest.approx(reference.throttle, abs=1e-9)
    simulation.parameters = swapped.parameters          # the trim's result is in the system's names
    assert simulation.parameters["propulsion"]["throttle_at_start"] == swapped.throttle


def test_a_parameter_set_after_construction_is_checked_by_name(default_ssd):
    simulation = Simulation(read_ssd(default_ssd), 0.01)
    with pytest.raises(SystemCheckError) as error:
        simulation.parameters = {"propulsion": {"init_throtle": 0.5}}
    text = str(error.value)
    assert "propulsion: no variable 'init_throtle'" in text and "init_throttle" in text   # closest name


def test_the_trim_instantiates_each_unit_once_and_matches_fresh_instances(default_ssd, monkeypatch):
    """The ~25 one-step runs of a trim reuse their FMU instances (fmi2Reset) and free them at the
    end; the result is bit-identical to a trim that instantiates every unit for every run."""
    import master.runner

    class NeverKeeps(InstancePool):
        def park(self, name, info, slave, engine) -> bool:
            return False

    request = TrimRequest(altitude=3000.0, airspeed=130.0)
    created: list[str] = []

    def counting(name, info, logging_on=True, engine="fmi"):
        created.append(name)
        return new_instance(name, info, logging_on, engine)

    monkeypatch.setattr(master.runner, "new_instance", counting)
    simulation = Simulation(read_ssd(default_ssd), 0.01, {"aero": {"variant": VARIANT}})
    reused = trim(simulation, request)
    assert sorted(created) == sorted(simulation.system.components)
    assert simulation.instance_pool is None
    created.clear()
    simulation.instance_pool = NeverKeeps()
    fresh = trim(simulation, request)
    assert len(created) > 10 * len(simulation.system.components)
    for field in ("alpha", "stabilizer", "throttle", "elevator"):
        assert getattr(reused, field) == getattr(fresh, field)
    np.testing.assert_array_equal(reused.residual, fresh.residual)

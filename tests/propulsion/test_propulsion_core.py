"""Propulsion core against closed forms: rated thrust, moment arms, engine out, lapse, spool lag."""

from __future__ import annotations

import math

import numpy as np
import pytest

from upset_propulsion import PropulsionModel, PropulsionParameters
from upset_propulsion.lapse import temperature_pressure_ratios, thrust_lapse

LBF = 4.4482216152605
FT = 0.3048
EPS = math.radians(2.5)  # b747_facts geometry.thrust_line_angle_to_FRL_deg
RHO_SL, A_SL = 1.225, 340.294  # ISA sea level


def isa(h: float) -> tuple[float, float]:
    """ISA troposphere/lower stratosphere density [kg/m3] and speed of sound [m/s] at h [m]."""
    if h <= 11000.0:
        t = 288.15 - 0.0065 * h
        p = 101325.0 * (t / 288.15) ** 5.255877
    else:
        t = 216.65
        p = 22632.06 * math.exp(-9.80665 * (h - 11000.0) / (287.05287 * t))
    return p / (287.05287 * t), math.sqrt(1.4 * 287.05287 * t)


def steady(model: PropulsionModel, throttles, v=0.0, rho=RHO_SL, a=A_SL):
    model.initialize(throttles)
    return model.outputs(v, rho, a)


def test_sea_level_static_full_throttle_gives_the_rated_thrust():
    out = steady(PropulsionModel(), [1, 1, 1, 1])
    assert out.thrust == pytest.approx([45500 * LBF] * 4, rel=1e-4)   # TCDS E20EA JT9D-7 take-off dry
    assert out.force[0] == pytest.approx(4 * 45500 * LBF * math.cos(EPS), rel=1e-4)
    assert out.force[2] == pytest.approx(-4 * 45500 * LBF * math.sin(EPS), rel=1e-4)


def test_idle_thrust_is_a_few_percent_of_rated():
    out = steady(PropulsionModel(), [0, 0, 0, 0])
    assert 0.02 < out.thrust[0] / (45500 * LBF) < 0.06


def test_symmetric_thrust_increase_pitches_nose_up_by_dT_times_the_arm():
    model = PropulsionModel()
    low = steady(model, [0.3] * 4)
    high = steady(model, [0.8] * 4)
    d_thrust = high.thrust[0] - low.thrust[0]
    # r x F with F = T (cos e, 0, -sin e): dM = dT sum(z cos e + x sin e);
    # z = 8.3/3.1 ft below the CG (CR-114494 revised), x = +27.58/-2.42 ft (JSBSim B747 vs its CG).
    z_sum = 2 * (8.3 + 3.1) * FT
    x_sum = 2 * ((1327 - 996) + (1327 - 1356)) * 0.0254
    expected = d_thrust * (z_sum * math.cos(EPS) + x_sum * math.sin(EPS))
    assert high.moment[1] - low.moment[1] == pytest.approx(expected, rel=1e-9)
    assert expected > 0                                          # under-wing engines: nose up
    assert high.moment[0] == pytest.approx(0.0, abs=1e-6)       # symmetric: no roll, no yaw
    assert high.moment[2] == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("dead, arm_ft", [(1, 69.4), (2, 39.6)])
def test_left_engine_out_yaws_nose_left_by_thrust_times_lateral_arm(dead, arm_ft):
    failed = tuple(n == dead for n in range(1, 5))
    out = steady(PropulsionModel(PropulsionParameters(failed=failed)), [1, 1, 1, 1])
    thrust = 45500 * LBF
    assert out.thrust[dead - 1] == 0.0
    assert out.moment[2] == pytest.approx(-thrust * arm_ft * FT * math.cos(EPS), rel=1e-4)
    assert out.moment[2] < 0                                     # nose left, toward the dead engine
    assert out.moment[0] == pytest.approx(-thrust * arm_ft * FT * math.sin(EPS), rel=1e-4)


def test_right_outboard_engine_out_yaws_nose_right():
    out = steady(PropulsionModel(PropulsionParameters(failed=(False, False, False, True))), [1] * 4)
    assert out.moment[2] == pytest.approx(45500 * LBF * 69.4 * FT * math.cos(EPS), rel=1e-4)


def test_engine_failing_in_flight_spins_down_with_the_spool_down_lag():
    params = PropulsionParameters(failed=(True, False, False, False), engine_failure_time=5.0)
    model = PropulsionModel(params)
    model.initialize([1] * 4, 0.0)
    for k in range(50):                                          # 0 .. 5 s: still running
        model.step(k * 0.1, 0.1, [1] * 4)
    assert model.spool[0] == pytest.approx(1.0)
    for k in range(50, 70):                                      # 2 s = one spool-down tau
        model.step(k * 0.1, 0.1, [1] * 4)
    assert model.spool[0] == pytest.approx(math.exp(-1.0), rel=1e-9)


def test_thrust_decreases_with_altitude_at_constant_mach():
    model = PropulsionModel()
    model.initialize([1] * 4)
    thrusts = []
    for h in np.arange(0.0, 14001.0, 1000.0):
        rho, a = isa(h)
        thrusts.append(model.outputs(0.5 * a, rho, a).thrust[0])
    assert np.all(np.diff(thrusts) < 0)


def test_lapse_matches_mattingly_closed_form_at_cruise():
    rho, a = isa(10668.0)                                        # 35,000 ft
    theta, delta = temperature_pressure_ratios(rho, a)
    assert theta == pytest.approx(218.81 / 288.15, rel=2e-3)    # ISA 35 kft table: T 218.8 K
    assert delta == pytest.approx(23842 / 101325, rel=3e-3)     # p 23.84 kPa
    ram = 1 + 0.2 * 0.85**2
    expected = delta * ram**3.5 * (1 - 0.49 * math.sqrt(0.85))  # theta0 = 0.86 < TR = 1
    assert thrust_lapse(0.85, theta, delta, 1.0) == pytest.approx(expected, rel=1e-12)
    assert 0.18 < expected < 0.25   # ~9,400 lbf per JT9D-7, of the order of cruise drag / 4


def test_lapse_is_one_at_sea_level_static_and_hot_day_loses_thrust():
    assert thrust_lapse(0.0, 1.0, 1.0, 1.0) == pytest.approx(1.0)
    hot = thrust_lapse(0.0, 303.15 / 288.15, 1.0, 1.0)          # ISA + 15 K, beyond flat rating
    assert hot == pytest.approx(1.0 - 3 * (303.15 / 288.15 - 1) / 1.5)
    assert hot < 1.0


def test_thrust_falls_with_mach_at_sea_level():
    model = PropulsionModel()
    model.initialize([1] * 4)
    t0 = model.outputs(0.0, RHO_SL, A_SL).thrust[0]
    t_takeoff = model.outputs(80.0, RHO_SL, A_SL).thrust[0]
    assert t_takeoff < t0
    # Mattingly at M 0.235: delta0 (1 - 0.49 sqrt M); ~80 % of static, typical of rotation speed
    assert 0.70 < t_takeoff / t0 < 0.85


@pytest.mark.parametrize("dt", [0.01, 0.1, 0.5])
def test_spool_up_reaches_63_2_percent_at_one_time_constant(dt):
    params = PropulsionParameters(spool_time_constant=2.5)
    model = PropulsionModel(params)
    model.initialize([0] * 4)
    idle = params.idle_fraction
    steps = round(2.5 / dt)
    for k in range(steps):
        model.step(k * dt, dt, [1] * 4)
    fraction = (model.spool[0] - idle) / (1.0 - idle)
    assert fraction == pytest.approx(1 - math.exp(-1), rel=1e-9)
    assert fraction == pytest.approx(0.632, abs=1e-3)


def test_spool_down_uses_its_own_time_constant():
    model = PropulsionModel(PropulsionParameters(spool_time_constant=5.0, spool_down_time_constant=1.0))
    model.initialize([1] * 4)
    for k in range(10):
        model.step(k * 0.1, 0.1, [0] * 4)
    idle = model.parameters.idle_fraction
    assert (model.spool[0] - idle) / (1 - idle) == pytest.approx(math.exp(-1), rel=1e-9)


@pytest.mark.parametrize("field, value", [("rated_thrust", -1.0), ("idle_fraction", 1.5),
                                          ("spool_time_constant", 0.0)])
def test_unphysical_parameters_are_rejected_by_name(field, value):
    with pytest.raises(ValueError, match="parameter '(rated_thrust|idle_fraction|spool_time_constant)'"):
        PropulsionModel(PropulsionParameters(**{field: value}))

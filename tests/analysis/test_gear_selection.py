"""Gear-ratio selection against the inertia match and the double integrator's minimum time.

Independent truths: a wheel at r = 0 is a double integrator in theta with inertia
I_eff = I0 + N^2 J_m (I0 + I1) / I1 (eq. 2 with the rotor) and torque bound N T_s, so its
minimum rest-to-rest time is 2 sqrt(I_eff |dtheta| / (N T_s)), smallest at
N* = sqrt(I_load / J_m) with I_load = I0 I1 / (I0 + I1).
"""

import math

import pytest

from drake_tail.analysis.gear_selection import inertia_match_ratio, select_gear_ratio
from drake_tail.drake.tracking import track_optimal
from drake_tail.drake.trajopt import optimize_maneuver
from drake_tail.model.actuator import Motor
from drake_tail.model.params import TemplateParams

WHEEL = TemplateParams.wheel(m1=2.0, rho=0.25, r=0.0)
DTHETA = math.radians(10.0)


def _bang_bang_time(N, motor):
    I0, I1 = WHEEL.I0, WHEEL.I1
    I_eff = I0 + N ** 2 * motor.rotor_inertia * (I0 + I1) / I1
    return 2.0 * math.sqrt(I_eff * DTHETA / (N * motor.stall_torque))


def test_pure_inertia_load_finds_the_inertia_match():
    """The speed limit never binds (free speed 1e7 rad/s): the best ratio is N* within 2 %
    (the search resolves it to ~1e-4), and the time is the double integrator's within 0.5 %
    (21 collocation knots round the torque switch)."""
    motor = Motor(stall_torque=1.0, free_speed=1e7, rotor_inertia=1e-4)
    n_star = math.sqrt(WHEEL.I0 * WHEEL.I1 / (WHEEL.I0 + WHEEL.I1) / 1e-4)
    assert inertia_match_ratio(WHEEL, motor) == pytest.approx(n_star, rel=1e-12)
    selection = select_gear_ratio(WHEEL, motor, dtheta=DTHETA)
    assert selection.best_gear_ratio == pytest.approx(n_star, rel=0.02)
    assert selection.best_time == pytest.approx(_bang_bang_time(n_star, motor), rel=5e-3)
    summary = selection.summary()
    assert set(summary) >= {"best_gear_ratio", "best_time", "gear_table", "units"}
    for row in summary["gear_table"]:
        assert row["min_time"] >= _bang_bang_time(row["gear_ratio"], motor) * (1 - 1e-9)


def test_speed_limit_moves_the_best_ratio_down():
    """A slow motor (free speed 300 rad/s at the shaft): the motor line binds, no plan beats the
    torque-only double integrator at its ratio, and the best ratio falls below N*."""
    motor = Motor(stall_torque=1.0, free_speed=300.0, rotor_inertia=1e-4)
    selection = select_gear_ratio(WHEEL, motor, dtheta=DTHETA)
    assert selection.best_gear_ratio < 0.9 * selection.inertia_match_ratio
    for row in selection.table:
        if row["feasible"]:
            assert row["min_time"] >= _bang_bang_time(row["gear_ratio"], motor) * (1 - 1e-9)
            assert row["peak_rotor_speed"] <= 300.0 * (1 + 1e-3)


def test_motor_plan_tracked_inside_the_envelope():
    """A min-time plan for a geared motor, flown on the plant with that motor's gearbox, rotor and
    envelope: the plan's conservative line keeps the request inside the envelope (nothing is
    clipped beyond CLIP_REPORT_RTOL = 1e-3 of the stall torque: the plan rides the line and the
    tracking error crosses it by ~1e-6) and the body lands on target."""
    motor = Motor(stall_torque=1.0, free_speed=600.0, rotor_inertia=1e-5, gear_ratio=15.0)
    p = TemplateParams.tail(m1=1.0, l=0.5, r=0.3, m0=12.0, I0=0.35)
    opt = optimize_maneuver(p, motor=motor, dtheta=DTHETA, num_knots=21, refine_knots=None)
    assert opt.feasible and opt.params.Jr == pytest.approx(225 * 1e-5)
    check = track_optimal(opt)
    run = check.maneuver
    assert not run.summary()["motor_envelope_exceeded"]
    assert run.summary()["peak_shaft_torque"] <= 1.0 * (1 + 1e-9)
    assert abs(check.final_body_angle_error) < 1e-3


def test_lowest_ratio_that_meets_a_required_time_with_its_margin():
    """The lowest ratio whose time meets (1 - margin) x the required time, against the double
    integrator's closed form: t(N)^2 N T_s = 4 dtheta (I0 + c N^2), c = J_m (I0 + I1) / I1, has
    its lower root N_low = (t^2 T_s - sqrt(t^4 T_s^2 - 64 dtheta^2 c I0)) / (8 dtheta c). Found
    within 3 % (the bisection's 1 % and the collocation's ~0.2 % time error on the steep
    branch); the table's ratios are all more than 1 % apart."""
    motor = Motor(stall_torque=1.0, free_speed=1e7, rotor_inertia=1e-4)
    n_star = inertia_match_ratio(WHEEL, motor)
    required, margin = 1.5 * _bang_bang_time(n_star, motor) / 0.9, 0.1
    target = (1 - margin) * required
    c = motor.rotor_inertia * (WHEEL.I0 + WHEEL.I1) / WHEEL.I1
    t2 = target ** 2
    n_low = (t2 - math.sqrt(t2 ** 2 - 64 * DTHETA ** 2 * c * WHEEL.I0)) / (8 * DTHETA * c)
    assert _bang_bang_time(n_low, motor) == pytest.approx(target, rel=1e-12)
    selection = select_gear_ratio(WHEEL, motor, dtheta=DTHETA, gear_ratios=[4, 8, 16, 32, 64],
                                  refine=False, required_time=required, margin=margin)
    req = selection.summary()["requirement"]
    assert req["met"] and req["bracketed"] and req["time_target"] == pytest.approx(target)
    assert req["lowest_gear_ratio"] == pytest.approx(n_low, rel=0.03)
    assert req["lowest_time"] <= target
    ratios = [row["gear_ratio"] for row in selection.table]
    assert req["lowest_gear_ratio"] in ratios and selection.best_gear_ratio in ratios
    assert all(b > a * 1.01 for a, b in zip(ratios, ratios[1:]))
    never = select_gear_ratio(WHEEL, motor, dtheta=DTHETA, gear_ratios=[8, 32], refine=False,
                              required_time=0.5 * _bang_bang_time(n_star, motor))
    assert never.requirement["met"] is False and math.isnan(never.requirement["lowest_gear_ratio"])

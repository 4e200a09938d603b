"""Tests of drake_tail.analysis.sizing: the candidate tables, the lightest design and the named
constraints of size_appendage (eqs. 12-15 at r = 0)."""

import math

import numpy as np
import pytest

from drake_tail.analysis.sizing import size_appendage, size_for_robot
from drake_tail.model.formulas import DesignError, tail_mass, tail_speed, wheel_speed
from drake_tail.model.robot import Robot
from drake_tail.model.robot_hardware import AppendageSpec, BodySpec, MotorSpec

DEG = math.pi / 180.0


# ---------------------------------------------------------------------- sizing
SIZE = dict(m0=40.0, I0=2.0, dtheta=10 * DEG, duration=0.2)


def test_size_tail_paper_design():
    res = size_appendage("tail", **SIZE, max_length=0.5, q_range=math.pi)
    assert res.feasible and not res.reasons
    best = res.best
    assert best.length == 0.5
    assert best.m1 == pytest.approx(tail_mass(10 * DEG, -math.pi, 0.5, 2.0, 40.0),
                                    rel=1e-14)
    assert best.torque == pytest.approx(34.906585, rel=1e-7)
    assert best.speed == pytest.approx(2 * math.pi / 0.2, rel=1e-12)       # 2 q_range / t
    assert best.speed == pytest.approx(tail_speed(best.torque, 0.2, 2.0, 40.0, best.m1,
                                                         0.5), rel=1e-12)
    assert best.power == pytest.approx(best.torque * best.speed, rel=1e-15)
    table = res.feasible_designs
    assert np.all(np.diff(table["m1"]) < 0)             # heavier when shorter
    assert np.all(table["m1"] >= best.m1 * (1 - 1e-12))  # the best is the lightest
    assert "0.4762 kg" in res.summary()


def test_size_tail_each_constraint_named():
    base = dict(**SIZE, max_length=0.5, q_range=math.pi)
    cases = [
        (dict(torque_limit=5.0), "torque limit 5 N m < required 34.91 N m (eq. 12)"),
        (dict(mass_budget=0.3), "m1 needed = 0.4762 kg"),
        (dict(speed_limit=20.0), "speed limit 20 rad/s < required 31.42 rad/s (eq. 15"),
        (dict(max_length=0.01), "too short"),
        (dict(q_range=0.1), "q_range = 0.1 rad <= |dtheta|"),
    ]
    for change, phrase in cases:
        res = size_appendage("tail", **{**base, **change})
        assert not res.feasible and res.best is None, change
        assert len(res.reasons) == 1, res.reasons
        assert phrase in res.reasons[0], res.reasons[0]
    # the speed-limit reason names the sweep that would meet it, and that sweep does
    res = size_appendage("tail", **{**base, "speed_limit": 20.0})
    assert "114.6 deg" in res.reasons[0]
    ok = size_appendage("tail", **{**base, "q_range": 20.0 * 0.2 / 2})
    assert ok.best.speed == pytest.approx(20.0, rel=1e-12)


def test_size_wheel_speed_limit_gives_lightest():
    res = size_appendage("wheel", **SIZE, max_length=0.25, speed_limit=30.0,
                                mass_budget=5.0)
    assert res.feasible
    best = res.best
    assert best.length == 0.25 and best.I1 == pytest.approx(best.m1 * 0.25 ** 2, rel=1e-14)
    # the speed limit is exactly met by eq. (13)
    assert wheel_speed(res.torque_signed, 0.2, 2.0, best.I1) == pytest.approx(30.0,
                                                                                     rel=1e-12)
    table = res.feasible_designs
    assert table["m1"].size > 0
    assert np.all(table["speed"] <= 30.0) and np.all(table["m1"] <= 5.0)
    assert np.all(table["m1"] >= best.m1 * (1 - 1e-12))
    # the paper's 2 kg, 0.25 m wheel needs 29.7 rad/s: feasible at 30 rad/s and heavier
    assert wheel_speed(34.906585, 0.2, 2.0, 2 * 0.25 ** 2) < 30.0 and best.m1 < 2.0


def test_size_wheel_each_constraint_named():
    base = dict(**SIZE, max_length=0.25, speed_limit=30.0)
    cases = [
        (dict(torque_limit=10.0), "torque limit 10 N m < required 34.91 N m"),
        (dict(mass_budget=1.0), "m1 needed = 1.977 kg"),
        (dict(speed_limit=1.5), "no wheel can meet it"),
    ]
    for change, phrase in cases:
        res = size_appendage("wheel", **{**base, **change})
        assert not res.feasible and res.best is None
        assert any(phrase in r for r in res.reasons), res.reasons
    with pytest.raises(DesignError, match="speed_limit or mass_budget"):
        size_appendage("wheel", **SIZE, max_length=0.25)
    with pytest.raises(DesignError, match="q_range"):
        size_appendage("tail", **SIZE, max_length=0.5)
    with pytest.raises(DesignError, match="dtheta"):
        size_appendage("tail", **{**SIZE, "dtheta": 0.0}, max_length=0.5, q_range=3.0)


def test_motor_line_becomes_the_speed_limit_at_the_switch():
    """With a motor the bang-bang torque tau = 4 I0 |dtheta| / t^2 (eq. 12) is at the hinge
    stall N T_s at most, and the hinge speed at the switch at most the line's
    (free / N) (1 - tau / (N T_s)): a wheel sized just inside that speed is feasible, the same
    request with a motor 5 % slower is not."""
    robot = Robot(body=BodySpec(12.0, 0.35),
                  appendage=AppendageSpec(type="wheel", m1=0.5, rho=0.2, r=0.0),
                  motor=MotorSpec(stall_torque=1.0, free_speed=600.0, rotor_inertia=1e-5,
                                  gear_ratio=15.0)).validate()
    dtheta, t = math.radians(15.0), 0.25
    res = size_for_robot(robot, appendage="wheel", dtheta=dtheta, duration=t, max_length=0.5,
                         mass_budget=1.0)
    tau = 4 * 0.35 * dtheta / t ** 2
    line = 40.0 * (1 - tau / 15.0)
    assert res.request["torque_limit"] == pytest.approx(15.0, rel=1e-14)
    assert res.request["speed_limit"] == pytest.approx(line, rel=1e-12)
    assert res.feasible and res.best.speed <= line * (1 + 1e-9)
    slow = robot.override({"motor.free_speed": 600.0 * 0.2})
    res = size_for_robot(slow, appendage="wheel", dtheta=dtheta, duration=t, max_length=0.5,
                         mass_budget=1.0)
    assert not res.feasible and any("speed" in reason for reason in res.reasons)

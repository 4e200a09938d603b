"""Flights with the user's robot: a real motor, the lift-off state, a maneuver window.

Independent truths: the hinge speed the ideal actuator needs (the motor's free speed is set
below or above it); the ballistic parabola z0 + vz t - g t^2 / 2 (the flight time given); a body
at rest with h0 = 0 stays at rest (eq. 3) once the maneuver window is over.
"""

import math

import numpy as np
import pytest

from drake_tail.drake.flight import simulate_flight
from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.io.robot_file import shipped_robot
from drake_tail.model.actuator import Motor
from drake_tail.model.flight_phase import FlightError
from drake_tail.model.params import paper_wheel


@pytest.fixture(scope="module")
def ideal_wheel_flight():
    return simulate_flight(params=paper_wheel()).summary()


@pytest.mark.parametrize("speed_factor", [0.5, 3.0])
def test_wheel_motor_too_slow_fails_with_the_motor_as_cause(ideal_wheel_flight, speed_factor):
    """The paper's wheel in the extended phase needs ~90 rad/s at the hinge (ideal actuator). A
    10:1 motor with three times the peak torque and a hinge free speed of half that speed fails
    with the motor among the causes; one with three times it succeeds."""
    needed_speed = ideal_wheel_flight["peak_hinge_rate"]
    needed_torque = ideal_wheel_flight["peak_torque"]
    assert ideal_wheel_flight["success"] and needed_speed > 50.0
    motor = Motor(stall_torque=3 * needed_torque / 10, free_speed=speed_factor * needed_speed * 10,
                  rotor_inertia=1e-6, gear_ratio=10.0)
    summary = simulate_flight(params=paper_wheel(), motor=motor).summary()
    if speed_factor < 1:
        assert not summary["success"]
        assert "motor" in summary["failure_causes"]
        assert summary["motor_envelope_exceeded"]
        assert summary["peak_hinge_rate"] <= speed_factor * needed_speed * (1 + 1e-6)
    else:
        assert summary["success"], summary["failure_causes"]
        assert not summary["motor_envelope_exceeded"]
        assert summary["peak_rotor_speed"] == pytest.approx(10 * summary["peak_hinge_rate"])


def test_flight_time_and_maneuver_window():
    """``time_of_flight`` sets vz so the parabola lands then (1e-12 s); a 10 deg correction in
    the first 60 % of the flight with h0 = 0 leaves the body at rest at the target afterwards
    (1e-6 rad, 1e-5 rad/s: the controller's tracking error of ~1e-9 decays at its bandwidth)."""
    wheel = paper_wheel()
    T, Tm = 0.25, 0.15
    result = simulate_flight(params=wheel, phase=None, time_of_flight=T, body_rate=0.0,
                             theta0=math.radians(10.0), touchdown_pitch=0.0, maneuver_time=Tm)
    s = result.scenario
    assert result.flight_time == pytest.approx(T, abs=1e-12)
    assert s.vz == pytest.approx(9.81 * T / 2, rel=1e-14)
    after = result.time >= Tm + 0.02
    assert np.max(np.abs(result.theta[after])) < 1e-6
    assert np.max(np.abs(result.thetadot[after])) < 1e-5
    summary = result.summary()
    assert summary["maneuver_time"] == Tm and summary["success"]
    assert set(summary["units"]) >= {"maneuver_time", "peak_rotor_speed", "energy"}


def test_bad_flight_inputs_name_the_field():
    with pytest.raises(FlightError) as err:
        FlightScenario(phase=None, body_rate=0.0, time_of_flight=0.2,
                       maneuver_time=0.3).resolved()
    assert err.value.field == "maneuver_time"
    with pytest.raises(FlightError) as err:
        FlightScenario(time_of_flight=0.2, vz=1.0).resolved()
    assert err.value.field == "time_of_flight"


def test_robot_file_flight_carries_motor_and_range():
    robot = shipped_robot("geared_tail")
    scenario = FlightScenario.from_robot(robot, phase=None, body_rate=0.0,
                                         time_of_flight=0.25).resolved()
    assert scenario.motor.gear_ratio == 15.0
    assert scenario.params.Jr == pytest.approx(15.0 ** 2 * 1e-5)
    assert scenario.controller_params.Jr == scenario.params.Jr
    assert scenario.q_max == pytest.approx(math.radians(100.0))

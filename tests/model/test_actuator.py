"""The motor envelope (drake_tail.model.actuator) against the DC-motor line written out by hand."""
import math

import numpy as np
import pytest

from drake_tail.model.actuator import (
    ActuatorError,
    Motor,
    clip_torque,
    electrical,
    exceeds_envelope,
    hinge_torque_bounds,
    shaft_torque_bounds,
)


def _hand_bounds(ts, wf, w):
    """The four-quadrant line with the braking torque capped at stall, one speed at a time."""
    if w >= 0:
        return -ts, min(ts, max(-ts, ts * (1 - w / wf)))
    return max(-ts, min(ts, -ts * (1 + w / wf))), ts


def test_shaft_bounds_match_the_line_in_all_four_quadrants():
    motor = Motor(stall_torque=2.0, free_speed=100.0)
    speeds = np.array([-250.0, -150.0, -100.0, -37.5, 0.0, 12.0, 99.0, 100.0, 180.0, 300.0])
    lower, upper = shaft_torque_bounds(motor, speeds)
    for w, lo, hi in zip(speeds, lower, upper):
        assert (lo, hi) == pytest.approx(_hand_bounds(2.0, 100.0, w), abs=1e-12)
    # at rest the full stall torque both ways; at half the free speed half of it forward
    assert shaft_torque_bounds(motor, 0.0) == pytest.approx((-2.0, 2.0))
    assert shaft_torque_bounds(motor, 50.0) == pytest.approx((-2.0, 1.0))


def test_gearbox_scales_torque_up_and_speed_down():
    motor = Motor(stall_torque=1.0, free_speed=600.0, gear_ratio=15.0, rotor_inertia=1e-5)
    assert motor.hinge_stall_torque == pytest.approx(15.0)
    assert motor.hinge_free_speed == pytest.approx(40.0)
    assert motor.reflected_inertia == pytest.approx(225e-5)
    # hinge at 20 rad/s = shaft at 300 rad/s = half the free speed: half the hinge stall torque
    assert hinge_torque_bounds(motor, 20.0) == pytest.approx((-15.0, 7.5))
    assert hinge_torque_bounds(motor, -20.0) == pytest.approx((-7.5, 15.0))


def test_clip_and_exceeds_agree():
    rng = np.random.default_rng(3)
    motor = Motor(stall_torque=1.5, free_speed=200.0, gear_ratio=4.0)
    tau = rng.uniform(-10, 10, 500)
    rate = rng.uniform(-80, 80, 500)
    applied = clip_torque(motor, tau, rate)
    lower, upper = hinge_torque_bounds(motor, rate)
    assert np.all(applied <= upper + 1e-12) and np.all(applied >= lower - 1e-12)
    inside = ~exceeds_envelope(motor, tau, rate)
    assert np.array_equal(applied[inside], tau[inside])
    assert np.all(applied[~inside] != tau[~inside])
    assert 50 < inside.sum() < 450  # both cases are exercised


def test_peak_current_caps_the_torque():
    motor = Motor(stall_torque=2.0, free_speed=100.0, torque_constant=0.1, peak_current=5.0)
    assert motor.torque_cap == pytest.approx(0.5)
    assert shaft_torque_bounds(motor, 0.0) == pytest.approx((-0.5, 0.5))
    assert shaft_torque_bounds(motor, 90.0) == pytest.approx((-0.5, 0.2))


def test_electrical_read_outs():
    motor = Motor(stall_torque=3.0, free_speed=300.0, gear_ratio=10.0, torque_constant=0.1,
                  resistance=0.5)
    out = electrical(motor, 20.0, 5.0)      # shaft: 2 N m at 50 rad/s
    assert out["current"] == pytest.approx(20.0)
    assert out["voltage"] == pytest.approx(0.5 * 20.0 + 0.1 * 50.0)
    assert out["power"] == pytest.approx(15.0 * 20.0)
    assert out["copper_loss"] == pytest.approx(0.5 * 400.0)
    with pytest.raises(ActuatorError, match="torque_constant"):
        electrical(Motor(), 1.0, 1.0)


@pytest.mark.parametrize("field, value", [("stall_torque", 0.0), ("free_speed", -1.0),
                                          ("gear_ratio", math.inf), ("rotor_inertia", -1e-6),
                                          ("peak_current", math.nan), ("resistance", "x")])
def test_bad_motor_values_name_the_field(field, value):
    with pytest.raises(ActuatorError, match=f"motor.{field}") as err:
        Motor(**{field: value})
    assert err.value.field == f"motor.{field}"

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


def test_the_rotor_coupling_drake_leaves_out_has_the_documented_size():
    """model/actuator.py's docstring: on geared_tail the rotor's body-hinge coupling N J_m
    (absent from Drake's reflected-inertia model) is 1/N of N^2 J_m and makes a 10 deg open-loop
    rotation at zero momentum 0.3 .. 0.75 % larger (0.49 % from q0 = -30 deg). Integrated here
    from the reduced model's M11, M12 (eq. 3), d theta = -M12/M11 dq, with M12 + N J_m and
    M11 + J_m, the sweep found by root finding; quad's tolerance 1e-10 is far below the 0.01 %
    printed."""
    from scipy.integrate import quad
    from scipy.optimize import brentq

    from drake_tail.io.robot_file import shipped_robot
    from drake_tail.model import dynamics
    robot = shipped_robot("geared_tail")
    p, motor = robot.params(), robot.motor_model()
    N, J = motor.gear_ratio, motor.rotor_inertia
    assert N * J == pytest.approx(N ** 2 * J / N)

    def rotation(q0, q1, d11=0.0, d12=0.0):
        return -quad(lambda q: (dynamics.m12(p, q) + d12) / (dynamics.m11(p, q) + d11), q0, q1,
                     epsabs=1e-12, epsrel=1e-10)[0]

    q = np.radians(np.linspace(-100.0, 100.0, 201))
    m12 = dynamics.m12(p, q)
    assert 0.0029 < N * J / np.max(m12) and N * J / np.min(m12) < 0.0053  # 0.29 .. 0.52 %
    changes = {}
    for q0_deg, sign in ((-30.0, -1), (-30.0, 1), (0.0, 1), (90.0, -1), (90.0, 1)):
        q0 = math.radians(q0_deg)
        sweep = brentq(lambda s, q0=q0, sign=sign: abs(rotation(q0, q0 + sign * s))
                       - math.radians(10.0), 1e-3, 2 * math.pi)
        plain = rotation(q0, q0 + sign * sweep)
        coupled = rotation(q0, q0 + sign * sweep, J, N * J)
        changes[(q0_deg, sign)] = 100.0 * (coupled / plain - 1.0)
    assert all(0.3 <= c <= 0.75 for c in changes.values()), changes
    assert changes[(-30.0, -1)] == pytest.approx(0.49, abs=0.005)

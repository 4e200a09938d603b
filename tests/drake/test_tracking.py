"""drake_tail.drake.tracking: an optimal plan run in closed loop on the URDF MultibodyPlant keeps
every limit."""

import math

import numpy as np

from drake_tail.drake.tracking import track_optimal
from drake_tail.drake.trajopt import optimize_maneuver
from drake_tail.model.limits import ActuatorLimits
from drake_tail.model.params import paper_tail

DTHETA = math.radians(10.0)
Q0 = math.pi / 2
FAST = dict(num_knots=31, refine_knots=None)


def test_every_limit_holds_on_the_plan_and_in_closed_loop():
    """All limits at once on the paper's tail: at the knots (to 1e-6), on a dense resampling of
    the plan (to 1e-3, :attr:`plan_check`) and in the closed-loop run on the URDF plant with the
    torque limit in the URDF: commanded torque, hinge speed and motor line within 1 % (measured
    3e-5, 2e-4, 3e-5), applied torque within the effort limit, the hinge range to 1e-2 rad, final
    body angle within 1e-6 rad of the target (measured 6e-9)."""
    limits = ActuatorLimits(torque_limit=5.0, speed_limit=8.0, hinge_stall_torque=8.0,
                            hinge_free_speed=15.0,
                            q_min=-math.pi / 2, q_max=math.pi / 2)
    p = paper_tail(0.4)
    opt = optimize_maneuver(p, dtheta=DTHETA, q0=Q0, limits=limits, **FAST)
    assert opt.feasible, opt.reason
    k = limits.hinge_stall_torque / limits.hinge_free_speed
    assert np.all(np.abs(opt.tau) <= 5.0 * (1 + 1e-6))
    assert np.all(np.abs(opt.qdot) <= 8.0 * (1 + 1e-6))
    assert np.all(np.abs(opt.tau) + k * np.abs(opt.qdot) <= 8.0 * (1 + 1e-6))
    assert np.all((opt.q >= -math.pi / 2 - 1e-6) & (opt.q <= math.pi / 2 + 1e-6))
    assert all(item["held"] for item in opt.plan_check.values()), opt.plan_check
    assert {"torque", "speed", "motor_line"} <= set(opt.active_limits)
    # Speed-limited arc: the plan is slower than with the torque limit alone.
    alone = optimize_maneuver(p, dtheta=DTHETA, q0=Q0, limits=ActuatorLimits(torque_limit=5.0),
                              **FAST)
    assert opt.duration > alone.duration * 1.01

    check = track_optimal(opt)
    assert check.limits_held, check.checks
    assert set(check.checks) == {"torque", "speed", "motor_line", "q_min", "q_max",
                                 "applied_torque"}
    run = check.maneuver
    assert np.max(np.abs(run.applied_torque)) <= 5.0 * (1 + 1e-9)
    assert np.max(np.abs(run.commanded_torque)) <= 5.0 * (1 + 1e-2)
    assert np.max(np.abs(run.qdot)) <= 8.0 * (1 + 1e-2)
    assert np.max(np.abs(run.applied_torque) + k * np.abs(run.qdot)) <= 8.0 * (1 + 1e-2)
    assert -math.pi / 2 - 1e-2 <= np.min(run.q) and np.max(run.q) <= math.pi / 2 + 1e-2
    assert abs(check.final_body_angle_error) < 1e-6
    assert abs(check.final_body_rate) < 1e-4

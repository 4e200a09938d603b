"""Attitude control: wheels3 on SO(3) against the closed-form torque of a quintic roll and to a
random attitude; tail2 reaching a 20 deg roll at zero momentum by a planned cone loop."""

import math

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix

from drake_tail.analysis.cone_planner import plan_cone_reorientation, reorient_with_tail
from drake_tail.drake.spatial_sim import simulate_reorientation
from drake_tail.model.params import ParameterError
from drake_tail.model.spatial_kinematics import rot_y
from drake_tail.model.spatial_params import paper_spatial_tail, paper_spatial_wheels
from drake_tail.model.trajectories import rest_to_rest_profile


def test_wheel_roll_torque_closed_form():
    """Quintic roll by D in T, wheels at the CoM: tau_x(t) = -(Ix + Iw) D s''(t/T) / T^2, peak
    (Ix + Iw) 10 D / (sqrt 3 T^2) (derivation in drake_tail.model.spatial_kinematics
    .wheel_roll_peak_torque); the y and z wheels stay idle."""
    params = paper_spatial_wheels(Ix=0.6, Iw=0.03, mw=2.0)
    D, T = math.radians(25.0), 0.4
    result = simulate_reorientation(params=params, target=(D, 0.0, 0.0), duration=T,
                                    log_period=T / 400)
    t = result.time
    _, _, dds = rest_to_rest_profile(t / T)
    expected = -(params.Ix + params.Iw) * D * dds / T ** 2
    peak = (params.Ix + params.Iw) * 10 * D / (math.sqrt(3) * T ** 2)
    assert np.max(np.abs(result.torque[:, 0] - expected)) <= 1e-6 * peak
    assert np.max(np.abs(result.torque[:, 1:])) <= 1e-6 * peak
    measured_peak = result.summary()["peak_torques"][0]
    assert peak * (1 - 1e-4) <= measured_peak <= peak * (1 + 1e-6)
    # the bare body inertia Ix alone would predict a peak 5 % low (Iw / Ix = 0.05)
    assert abs(measured_peak / (params.Ix * 10 * D / (math.sqrt(3) * T ** 2)) - 1) > 0.04
    assert result.summary()["final_attitude_error"] <= 1e-6


def test_wheels_reach_a_random_attitude():
    rng = np.random.default_rng(1415)
    target = RotationMatrix(RollPitchYaw(rng.uniform(-math.pi / 2, math.pi / 2, 3)))
    params = paper_spatial_wheels(wheel_offset=(0.05, -0.02, 0.03))
    result = simulate_reorientation(params=params, target=target, duration=0.6)
    summary = result.summary()
    assert summary["final_attitude_error"] <= 1e-6
    assert summary["momentum_drift"] <= 1e-9
    assert summary["feasible"]
    assert len(summary["peak_torques"]) == 3


def test_tail_rolls_20_deg_at_zero_momentum_tail_back_at_start():
    """Bound: attitude within 1e-6 rad of a pure 20 deg roll, tail direction within 1e-6 rad of
    its start, momentum drift below 1e-8 kg m^2/s."""
    target = (math.radians(20.0), 0.0, 0.0)
    plan, result = reorient_with_tail(params=paper_spatial_tail(), target=target, duration=1.0)
    summary = result.summary()
    assert plan.feasible and plan.residual < 1e-10
    assert summary["final_attitude_error"] <= 1e-6
    assert summary["final_tail_direction_error"] <= 1e-6
    assert summary["momentum_drift"] <= 1e-8
    assert summary["feasible"]
    np.testing.assert_allclose(summary["net_rotation_vector"], [math.radians(20), 0, 0],
                               atol=1e-6)


def test_unreachable_tail_target_is_reported_not_faked():
    """A pure 10 deg pitch is out of reach of the cone family within its bounds."""
    plan = plan_cone_reorientation(paper_spatial_tail(), rot_y(math.radians(10.0)), cycles=1)
    assert not plan.feasible and plan.residual > 1e-3
    assert "no cone plan" in plan.message


def test_tail_reorientation_needs_a_plan():
    with pytest.raises(ParameterError, match="cone_plan"):
        simulate_reorientation(params=paper_spatial_tail(), target=(0.1, 0, 0))

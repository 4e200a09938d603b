"""Closed-loop maneuvers on the URDF plant (paper V-VI) against independent truths."""
import math

import numpy as np
import pytest
from pydrake.systems.analysis import SimulatorConfig
from scipy.integrate import solve_ivp

from drake_tail.drake.controllers import ControllerConfigurationError
from drake_tail.drake.diagrams import default_simulator_config
from drake_tail.drake.maneuver import plan_maneuver, run_plan, simulate
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import TemplateParams, paper_tail, paper_wheel
from drake_tail.model.trajectories import rest_to_rest_profile
from drake_tail.viz.replay import MeshcatUnavailable, start_meshcat
from tests.conftest import random_params

DTHETA = math.radians(10)


@pytest.mark.parametrize("params", [paper_tail(), paper_wheel(), paper_tail(0.0), paper_wheel(0.0)],
                         ids=["tail_r0.4", "wheel_r0.4", "tail_r0", "wheel_r0"])
def test_body_angle_control_tracks_the_quintic(params):
    """Exact model, no limit: the feedback-linearized error stays at integrator level. Final
    error <= 1e-6 rad (the issue's bound; measured ~1e-15), momentum drift <= 1e-9 kg m^2/s."""
    result = simulate(params=params, dtheta=DTHETA, duration=0.2,
                      simulator_config=default_simulator_config())
    s = result.summary()
    assert abs(s["final_body_angle_error"]) <= 1e-6
    assert s["tracking_error"] <= 1e-6
    assert abs(s["final_body_rate"]) <= 1e-6
    assert abs(s["final_hinge_rate"]) <= 1e-5  # h0 = 0: the tail stops with the body (V.C)
    assert s["momentum_drift"] <= 1e-9
    assert not s["saturated"] and not s["singular"]
    assert s["body_rotation"] == pytest.approx(DTHETA, abs=1e-6)


def test_body_angle_control_random_designs(rng):
    for _ in range(4):
        p = random_params(rng)
        if p.has_body_angle_singularity:
            continue
        dtheta = rng.uniform(-0.3, 0.3)
        result = simulate(params=p, dtheta=dtheta, duration=rng.uniform(0.15, 0.5),
                          q0=rng.uniform(-1.0, 2.0), log_period=1e-3)
        assert abs(result.summary()["final_body_angle_error"]) <= 1e-6


def test_simulate_defaults_meet_their_stated_accuracy():
    """simulate()'s default integration (maneuver_simulator_config) keeps the body angle within
    1e-7 rad of the plan, as its docstring states, on the paper's designs and seeded random ones
    (10-30 deg in 0.1-0.2 s). With an exact model the closed loop follows the plan exactly in
    continuous time, so the tracking error is the integration error alone (measured <= 4.1e-8
    rad, final errors <= 1.1e-8 rad); the momentum about the CoM, Drake's read-out, drifts by
    <= 1e-4 kg m^2/s (measured <= 1.9e-5)."""
    rng = np.random.default_rng(7)
    designs = [paper_tail(), paper_wheel(), paper_tail(0.0), paper_wheel(0.0)]
    designs += [p for p in (random_params(rng) for _ in range(8))
                if not p.has_body_angle_singularity][:4]
    for p in designs:
        dtheta = math.radians(rng.uniform(10, 30)) * rng.choice([-1, 1])
        s = simulate(params=p, dtheta=dtheta, duration=rng.uniform(0.1, 0.2)).summary()
        assert s["tracking_error"] <= 1e-7
        assert abs(s["final_body_angle_error"]) <= 1e-7
        assert s["momentum_drift"] <= 1e-4


def _planned_motion_torque(p, dtheta, T, q0, times):
    """The inverse dynamics of the planned motion, from the reduced model alone: theta follows
    the rest-to-rest quintic; with h0 = 0, q follows from eq. (3) (integrated with scipy at
    rtol 1e-12); tau from the second line of eq. (2)."""
    def theta_derivs(t):
        s, ds, dds = rest_to_rest_profile(np.clip(t / T, 0, 1))
        return dtheta * s, dtheta * ds / T, dtheta * dds / T ** 2

    def rhs(t, y):
        _, thd, _ = theta_derivs(t)
        return [-p.M11(y[0]) / p.M12(y[0]) * thd]

    sol = solve_ivp(rhs, (0, times[-1]), [q0], method="DOP853", rtol=1e-12, atol=1e-12,
                    dense_output=True)
    q = sol.sol(times)[0]
    _, thd, thdd = theta_derivs(times)
    qd = -p.M11(q) / p.M12(q) * thd
    # qddot from differentiating qdot = -(M11/M12) thetadot analytically.
    mu, r, l = p.mu, p.r, p.l
    dM11, dM12 = -2 * mu * r * l * np.sin(q), -mu * r * l * np.sin(q)
    ratio_dq = (dM11 * p.M12(q) - p.M11(q) * dM12) / p.M12(q) ** 2
    qdd = -(ratio_dq * qd * thd + p.M11(q) / p.M12(q) * thdd)
    return p.M12(q) * thdd + p.M22 * qdd + mu * r * l * np.sin(q) * thd ** 2


@pytest.mark.parametrize("params", [paper_tail(), paper_wheel()], ids=["tail", "wheel"])
def test_torque_equals_inverse_dynamics_of_the_plan(params):
    """Started on the trajectory, the controller's torque is the plan's inverse dynamics
    (relative 1e-6 of the peak: the plant's integration error enters the state feedback)."""
    result = simulate(params=params, dtheta=DTHETA, duration=0.2, settle_time=0.0)
    reference = _planned_motion_torque(params, DTHETA, 0.2, math.radians(90), result.time)
    peak = np.max(np.abs(reference))
    assert np.max(np.abs(result.commanded_torque - reference)) <= 1e-6 * peak
    assert np.array_equal(result.commanded_torque, result.applied_torque)  # no limit: no clamp


def test_tail_angle_control_reaches_its_target():
    p = paper_tail()
    result = simulate(params=p, controller="tail-angle", hinge_sweep=-math.pi, duration=0.2)
    s = result.summary()
    assert abs(s["final_hinge_angle_error"]) <= 1e-6
    assert s["tracking_error"] <= 1e-6
    assert s["hinge_sweep"] == pytest.approx(-math.pi, abs=1e-6)
    # h0 = 0: the body rotation is the holonomic one of eq. (8), here by quadrature of eq. (3).
    grid = np.linspace(math.pi / 2, -math.pi / 2, 20001)
    f = -p.M12(grid) / p.M11(grid)
    expected = np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(grid))
    assert s["body_rotation"] == pytest.approx(expected, abs=1e-7)


def test_tail_angle_control_with_momentum():
    """h0 != 0: the G(q, h0^2) term of eq. (16) is needed to track q."""
    result = simulate(params=paper_tail(), controller="tail-angle", hinge_sweep=1.0,
                      simulator_config=default_simulator_config(),
                      body_rate=2.0, duration=0.3)
    s = result.summary()
    assert abs(s["final_hinge_angle_error"]) <= 1e-6
    assert s["momentum_drift"] <= 1e-9


@pytest.mark.parametrize("params", [paper_wheel(0.0), paper_tail(0.0)], ids=["wheel", "tail"])
def test_bang_bang_at_r0_rotates_by_eq12(params):
    """At r = 0, h0 = 0 the body obeys I0 thetaddot = -tau exactly, so tau = -4 I0 dtheta / T^2
    for T/2 and its opposite for T/2 rotate the body by exactly dtheta and leave it at rest."""
    result = simulate(params=params, controller="bang-bang", dtheta=DTHETA, duration=0.2,
                      simulator_config=default_simulator_config(),
                      settle_time=0.05)
    s = result.summary()
    assert s["body_rotation"] == pytest.approx(DTHETA, abs=1e-9)
    assert abs(s["final_body_rate"]) <= 1e-8
    assert s["peak_torque"] == pytest.approx(4 * params.I0 * DTHETA / 0.04, rel=1e-12)


def test_nonzero_momentum_body_settles_and_tail_drifts():
    """With h0 != 0 the body reaches its target and stops; the tail then turns at the rate of
    eq. (20) and its angle follows the implicit eq. (21) (checked as a residual, 1e-7)."""
    p = paper_tail()
    duration, settle = 0.2, 0.2
    result = simulate(params=p, dtheta=DTHETA, duration=duration, body_rate=1.0,
                      simulator_config=default_simulator_config(),
                      settle_time=settle)
    h0 = result.plan.h0
    assert h0 == pytest.approx(p.M11(math.pi / 2) * 1.0)
    after = result.time >= duration
    assert np.max(np.abs(result.theta[after] - DTHETA)) <= 1e-6
    q, qd, t = result.q[after], result.qdot[after], result.time[after]
    rate_eq20 = h0 / (p.I1 + p.mu * p.l ** 2 + p.mu * p.r * p.l * np.cos(q))
    assert np.max(np.abs(qd - rate_eq20)) <= 1e-6 * np.max(np.abs(rate_eq20))
    M22, k = p.M22, p.mu * p.r * p.l
    residual = (M22 * q + k * np.sin(q)) - (M22 * q[0] + k * np.sin(q[0])) - h0 * (t - t[0])
    assert np.max(np.abs(residual)) <= 1e-7
    assert abs(np.mean(qd)) > 0.5  # the tail really keeps turning


def test_torque_limit_saturates_and_is_reported():
    limit = 20.0  # the paper's tail maneuver needs ~41 N m
    result = simulate(params=paper_tail(), dtheta=DTHETA, duration=0.2, torque_limit=limit)
    s = result.summary()
    assert s["saturated"]
    assert np.max(np.abs(result.applied_torque)) <= limit * (1 + 1e-12)
    assert s["peak_commanded_torque"] > limit
    assert s["peak_torque"] == pytest.approx(limit)
    unsat = simulate(params=paper_tail(), dtheta=DTHETA, duration=0.2, torque_limit=60.0).summary()
    assert not unsat["saturated"] and abs(unsat["final_body_angle_error"]) < 1e-6


@pytest.mark.parametrize("sign", [1.1, 0.9])
def test_robust_to_ten_percent_model_error(sign):
    """Every controller parameter 10 % off: the PD on the linearized error still brings the
    body to its target. Bound: 2e-3 rad (1 % of the 10 deg maneuver) at T + T/2 (measured
    errors are ~1e-4 rad)."""
    p = paper_tail()
    wrong = TemplateParams.tail(m1=p.m1 * sign, l=p.l * sign, r=p.r * sign, I0=p.I0 * sign,
                                m0=p.m0 * sign)
    result = simulate(params=p, model_params=wrong, dtheta=DTHETA, duration=0.2, settle_time=0.1,
                      simulator_config=default_simulator_config())
    s = result.summary()
    assert abs(s["final_body_angle_error"]) < 2e-3
    assert s["momentum_drift"] < 1e-9  # the plant conserves momentum whatever the controller


def test_singular_design_is_refused_or_flagged():
    light = TemplateParams.tail(m1=0.5, l=0.1, r=0.4)  # M12 = 0 at |q| ~ 111 deg
    with pytest.raises(ControllerConfigurationError, match="singularity"):
        simulate(params=light, dtheta=math.radians(20), duration=0.2, q0=0.0)
    # A reachable maneuver is fine.
    ok = simulate(params=light, dtheta=-0.01, duration=0.2, q0=0.0, log_period=1e-3)
    assert abs(ok.summary()["final_body_angle_error"]) < 1e-6
    # Started next to the singularity with momentum (not refusable): no inf/NaN, flagged.
    q_s = light.singular_hinge_angles()[1]
    loose = SimulatorConfig(integration_scheme="runge_kutta3", accuracy=1e-4, max_step_size=1e-3)
    result = simulate(params=light, dtheta=0.05, duration=0.1, q0=q_s - 0.0005, body_rate=0.5,
                      log_period=1e-3, torque_limit=50.0, simulator_config=loose)
    assert np.all(np.isfinite(result.commanded_torque))
    assert result.summary()["singular"]


def test_bad_requests_name_the_field():
    with pytest.raises(ControllerConfigurationError, match="controller"):
        simulate(controller="pid")
    with pytest.raises(ControllerConfigurationError, match="duration"):
        simulate(duration=0.0)
    with pytest.raises(ControllerConfigurationError, match="dtheta"):
        simulate(dtheta=float("nan"))


def test_replay_is_a_side_view_of_a_robot_that_stays_in_frame():
    """Without gravity (the default) the system CoM stays where it started, and the recording
    opens with Meshcat's orthographic side camera (Set2dRenderMode)."""
    try:
        meshcat = start_meshcat()
    except MeshcatUnavailable as err:
        pytest.skip(f"Meshcat cannot start here: {err}")
    result = simulate(params=paper_tail(), meshcat=meshcat, log_period=1e-3,
                      simulator_config=default_simulator_config())
    assert np.max(np.abs(result.com - result.com[0])) < 1e-9
    with_gravity = simulate(params=paper_tail(), gravity=True, log_period=1e-3,
                            simulator_config=default_simulator_config())
    assert np.max(np.abs(with_gravity.theta - result.theta)) < 1e-9  # relative motion unchanged
    assert "OrthographicCamera" in meshcat.StaticHtml()


@pytest.mark.parametrize("field", ["theta0", "q0", "h0"])
def test_a_non_finite_initial_state_is_refused_by_name(field):
    """A plan given straight to run_plan (no CLI or plan checks) with a non-finite start: a
    named error, not Drake's process abort (MakeZRotation: isfinite(theta) failed)."""
    plan = plan_maneuver(paper_tail(), dtheta=0.1, duration=0.2, q0=1.5)
    setattr(plan, field, math.nan)
    with pytest.raises(DrakeTailError, match=r"(theta|q|thetadot) = nan"):
        run_plan(paper_tail(), plan, t_final=0.25)

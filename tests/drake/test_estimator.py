"""The estimator in the loop (drake_tail.drake.estimator): the low-pass filter's step response
against its closed form, the Kalman gain against scipy's DARE, the Kalman filter's recursion
against a hand-written one, and the batch engine against the Diagram per sample."""

import math

import numpy as np
import pytest
import scipy.linalg
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_tail.analysis.monte_carlo import monte_carlo
from drake_tail.drake.estimator import (
    Estimator,
    add_estimator,
    initialize_estimator,
    kalman_gain,
    kalman_model,
    unit_torque_response,
)
from drake_tail.drake.flight import simulate_flight
from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.io.robot_file import load_robot, shipped_robot
from drake_tail.model import dynamics
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.robot_design import EstimatorSpec

INDICES = [0, 1, 2, 3, 4, 5, 6, 7]


def test_lowpass_step_response_is_one_minus_exp():
    """A unit step from 0 through the wired filter: y(t) = 1 - exp(-2 pi fc t) (closed form of
    z' = (u - z) / tau, tau = 1 / (2 pi fc)); Drake's RK3 at 1e-10 accuracy, checked to 1e-7."""
    fc = 20.0
    builder = DiagramBuilder()
    step = builder.AddSystem(ConstantVectorSource(np.ones(8)))
    port, handles = add_estimator(builder, step.get_output_port(), None,
                                  Estimator("lowpass", cutoff_hz=fc), control_period=None,
                                  noise_std=(0, 0, 0, 0), state_indices=INDICES, state_size=8)
    logger = LogVectorOutput(port, builder, 1e-3)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-10)
    initialize_estimator(handles, simulator.get_mutable_context(), np.zeros(8))
    simulator.AdvanceTo(0.05)
    log = logger.FindLog(simulator.get_context())
    t, y = log.sample_times(), log.data()
    expected = 1.0 - np.exp(-2 * math.pi * fc * t)
    assert np.max(np.abs(y - expected)) < 1e-7
    assert y[0, -1] == pytest.approx(1 - math.exp(-2 * math.pi), abs=1e-7)  # 2 pi fc t = 2 pi


@pytest.mark.parametrize("noise_std, process_std, rtol", [
    ((0.005, 0.005, 0.1, 0.1), 200.0, 1e-6), ((0.02, 0.01, 0.5, 0.3), 50.0, 1e-6),
    # badly conditioned raw problems (Drake's DARE on them lost every digit: the gain is
    # computed in scaled coordinates); scipy agrees with a 2e4-step Riccati iteration to 1e-10
    ((0.005, 0.005, 0.1, 0.1), 1e4, 1e-6), ((1e-6, 1e-6, 1e-6, 1e-6), 10.0, 1e-6),
    ((1e-4, 1e-4, 1e-4, 1e-4), 200.0, 1e-6)])
def test_kalman_gain_is_the_dare_gain(noise_std, process_std, rtol):
    """Drake's gain against scipy's solve_discrete_are: L = A P C' (C P C' + V)^-1 with P the
    stabilizing DARE solution for (A', C', W, V); also the gain's structure (the model is two
    decoupled double integrators: no gain from theta's channels to q's)."""
    T = 1e-3
    L = kalman_gain(T, noise_std, process_std)
    A, _ = kalman_model(T, (0.0, 0.0))
    G = np.vstack([0.5 * T ** 2 * np.eye(2), T * np.eye(2)])
    W = process_std ** 2 * G @ G.T
    V = np.diag(np.square(noise_std))
    P = scipy.linalg.solve_discrete_are(A.T, np.eye(4), W, V)
    expected = A @ P @ np.linalg.inv(P + V)
    assert np.allclose(L, expected, rtol=rtol, atol=1e-9 * np.max(np.abs(expected)))
    assert np.allclose(L[np.ix_([0, 2], [1, 3])], 0.0, atol=1e-12)
    assert np.max(np.abs(np.linalg.eigvals(A - L))) < 1.0  # a stable estimator


def test_kalman_model_is_the_held_torque_response_of_eq_2():
    """B against an independent integration: eq. (2) at rest at q0 with a constant unit torque
    over one period (accelerations constant to first order: the rates stay ~T)."""
    robot = shipped_robot("tail_12kg")
    params, q0, T = robot.params(), math.radians(-30), 1e-3
    b = unit_torque_response(params, q0)
    M = dynamics.mass_matrix(params, q0)
    assert np.allclose(b, np.linalg.solve(M, [0.0, 1.0]), rtol=1e-12)
    _, B = kalman_model(T, b)
    assert np.allclose(B.ravel(), [0.5 * T * T * b[0], 0.5 * T * T * b[1], T * b[0], T * b[1]])


def test_kalman_filter_in_the_diagram_follows_its_recursion():
    """A constant measurement and a constant torque into the wired filter: its state after k
    updates equals the hand-run recursion x <- A x + B u + L (y - x)."""
    T, estimator = 1e-3, Estimator("kalman", process_std=100.0, unit_response=(-2.0, 8.0))
    builder = DiagramBuilder()
    y = np.array([0.0, 0.0, 0.3, -0.1, 0.0, 0.0, 1.0, 2.0])
    measured = builder.AddSystem(ConstantVectorSource(y))
    torque = builder.AddSystem(ConstantVectorSource([0.5]))
    std = (0.01, 0.01, 0.2, 0.2)
    port, handles = add_estimator(builder, measured.get_output_port(), torque.get_output_port(),
                                  estimator, control_period=T, noise_std=std,
                                  state_indices=INDICES, state_size=8)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    initialize_estimator(handles, simulator.get_mutable_context(), np.zeros(8))
    simulator.AdvanceTo(4.5 * T)  # updates at 0, T, 2T, 3T, 4T
    A, B = kalman_model(T, estimator.unit_response)
    L = kalman_gain(T, std, 100.0)
    x, yy = np.zeros(4), y[[2, 3, 6, 7]]
    for _ in range(5):
        x = A @ x + B.ravel() * 0.5 + L @ (yy - x)
    context = port.get_system().GetMyContextFromRoot(simulator.get_context())
    estimate = port.Eval(context)[[2, 3, 6, 7]]  # what the controller reads
    assert np.allclose(estimate, x, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("spec, delay", [(EstimatorSpec("lowpass", cutoff_hz=40.0), 0.0),
                                         (EstimatorSpec("lowpass", cutoff_hz=40.0), 0.002),
                                         (EstimatorSpec("kalman", process_std=300.0), 0.002)])
def test_batch_engine_matches_the_diagram_with_the_estimator_on(spec, delay):
    """montecarlo's verify machinery with the estimator on: every re-flown sample's touchdown
    pitch and hinge angle within 1e-6 rad of the batch engine's (RK4 at 0.25 ms against Drake's
    RK3 at 1e-10; measured ~1e-10 rad low-pass, ~1e-14 rad Kalman), the same verdicts."""
    robot = shipped_robot("tail_12kg")
    result = monte_carlo(
        samples=4, seed=5, appendages=("tail",), designs={"tail": robot.params()},
        noise_levels=(0.005,), motor=robot.motor_model(), q_min=-math.radians(100),
        q_max=math.radians(100), control_rate=1000.0, delay=delay, phase=None, body_rate=0.0,
        time_of_flight=0.12, theta0=math.radians(-8), q0=math.radians(-30), estimator=spec,
        verify=2, progress=False, processes=1)
    v = result.verification
    assert v["samples"] == 2 and v["failed"] == 0
    assert v["max_pitch_difference"] <= 1e-6
    assert v["max_hinge_difference"] <= 1e-6
    assert v["verdict_mismatches"] == 0
    assert all(row["estimator_type"] == spec.type for row in result.rows)


def test_estimator_changes_the_flight():
    """The filter is in the loop: the same noisy flight (the 12 kg robot correcting 15 deg)
    asks for far less torque with it on (11.9 N m without, 3.7 low-pass 30 Hz, 7.7 Kalman)."""
    robot = shipped_robot("tail_12kg")
    common = dict(control_rate=1000.0, noise=0.005, seed=3, phase=None, body_rate=0.0,
                  time_of_flight=0.25, q0=math.radians(-30), theta0=math.radians(-15),
                  delay=0.002)
    results = {}
    for kind in ("none", "lowpass", "kalman"):
        s = FlightScenario.from_robot(robot, estimator=EstimatorSpec(kind, cutoff_hz=30.0),
                                      **common)
        results[kind] = simulate_flight(s).peak_torque
    assert results["lowpass"] < 0.8 * results["none"]
    assert results["kalman"] < 0.8 * results["none"]


def test_robot_file_estimator_section():
    robot = load_robot(data="body: {m0: 12.0, I0: 0.35}\n"
                            "appendage: {type: tail, m1: 1.0, l: 0.5, I1: 0.0, r: 0.3}\n"
                            "estimator: {type: kalman, process_std: 150.0}\n")
    assert robot.estimator == EstimatorSpec("kalman", 50.0, 150.0)
    assert FlightScenario.from_robot(robot).estimator.type == "kalman"
    with pytest.raises(DrakeTailError) as err:
        load_robot(data="body: {m0: 12.0, I0: 0.35}\n"
                        "appendage: {type: tail, m1: 1.0, l: 0.5, r: 0.3}\n"
                        "estimator: {type: median}\n")
    assert err.value.field == "estimator.type"
    with pytest.raises(DrakeTailError) as err:
        load_robot(data="body: {m0: 12.0, I0: 0.35}\n"
                        "appendage: {type: tail, m1: 1.0, l: 0.5, r: 0.3}\n"
                        "estimator: {type: lowpass, cutoff_hz: -3}\n")
    assert err.value.field == "estimator.cutoff_hz"
    with pytest.raises(DrakeTailError) as err:  # discrete: needs sampled control
        FlightScenario.from_robot(robot, control_rate=None).resolved()
    assert err.value.field == "estimator.type"

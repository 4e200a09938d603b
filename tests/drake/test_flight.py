"""The flight phase with gravity and touchdown (drake_tail.drake.flight) against independent truths:
the parabola, conservation of angular momentum (eqs. 3, 20), the reduced model integrated with
scipy, and the sampled loop's convergence with the control rate."""
import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from drake_tail.analysis.monte_carlo import (
    perturbed_params,
)
from drake_tail.drake.flight import DIVERGED_RATE, simulate_flight
from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.model.flight_phase import (
    GRAVITY,
    PHASES,
    FlightError,
    ballistic_com,
    flight_time,
)
from drake_tail.model.params import TemplateParams, paper_tail, paper_wheel
from drake_tail.model.trajectories import quintic_coefficients

APPENDAGES = {"tail": paper_tail(), "wheel": paper_wheel()}


@pytest.fixture(scope="module")
def perfect():
    """Continuous control, perfect model, no noise: both phases, both appendages."""
    return {(phase, name): simulate_flight(phase=phase, params=params)
            for phase in PHASES for name, params in APPENDAGES.items()}


@pytest.mark.parametrize("key", [("extended", "tail"), ("gathered", "wheel")])
def test_com_follows_the_parabola_and_lands_at_touchdown_height(perfect, key):
    """Logged CoM = p0 + v0 t - g t^2/2 e_z within 1e-6 m (measured ~1e-15 m); at the
    touchdown time the CoM is back at the lift-off height (1e-6 m) moving at (vx, -vz)."""
    r = perfect[key]
    s = r.scenario
    assert r.touchdown_time == r.flight_time == PHASES[key[0]].duration
    p0 = r.liftoff_com
    assert p0 == pytest.approx([0.0, s.com_height], abs=1e-12)
    assert r.liftoff_com_velocity == pytest.approx([s.vx, s.vz], abs=1e-12)
    assert np.max(np.abs(r.com - ballistic_com(r.time, p0, [s.vx, s.vz]))) <= 1e-6
    assert r.time[-1] == r.flight_time
    assert abs(r.touchdown_state["com_z"] - s.touchdown_height) <= 1e-6
    assert r.touchdown_state["com_zdot"] == pytest.approx(-s.vz, abs=1e-6)
    assert r.touchdown_state["com_x"] == pytest.approx(s.vx * r.flight_time, abs=1e-6)


def test_lower_touchdown_height_and_witness_detection():
    """Touchdown 0.1 m below lift-off: the parabola's time; the witness function on CoM z finds
    the same instant (1e-9 s; measured ~1e-15 s) and the CoM is at that height (1e-6 m)."""
    exact = simulate_flight(touchdown_height=0.4, control_rate=1000.0)
    t_expected = flight_time(GRAVITY * 0.04, z0=0.5, z_td=0.4)
    assert exact.flight_time == exact.touchdown_time == t_expected
    assert abs(exact.touchdown_state["com_z"] - 0.4) <= 1e-6
    witness = simulate_flight(touchdown_height=0.4, control_rate=1000.0,
                              touchdown_detection="witness")
    assert abs(witness.touchdown_time - t_expected) <= 1e-9
    assert abs(witness.touchdown_state["com_z"] - 0.4) <= 1e-6
    assert witness.touchdown_pitch_error == pytest.approx(exact.touchdown_pitch_error, abs=1e-8)


# --------------------------------------------------------------------------- attitude


@pytest.mark.parametrize("key", [(p, a) for p in PHASES for a in APPENDAGES])
def test_perfect_model_lands_at_the_lift_off_pitch_at_rest(perfect, key):
    """|touchdown pitch error| <= 1e-6 rad and body rate <= 1e-5 rad/s (measured ~1e-15); the
    momentum h0 = M11(q0) omega is conserved (drift <= 1e-9), so with the body at rest the
    appendage carries it all: qdot_td = h0 / M12(q_td) (eq. 20) within 1e-6 relative."""
    r = perfect[key]
    s, td, p = r.scenario, r.touchdown_state, r.scenario.params
    assert abs(r.touchdown_pitch_error) <= 1e-6
    assert abs(td["thetadot"]) <= 1e-5
    assert r.h0 == pytest.approx(float(p.M11(s.q0)) * PHASES[key[0]].body_rate, rel=1e-12)
    assert np.max(np.abs(r.momentum - r.h0)) <= 1e-9
    assert td["qdot"] == pytest.approx(r.h0 / float(p.M12(td["q"])), rel=1e-6)
    assert r.hinge_in_range and r.success()
    s_dict = r.summary()
    assert s_dict["natural_rotation"] == pytest.approx(PHASES[key[0]].dtheta, abs=2e-3)


def _reduced_model_hinge(params, phase, q0, times):
    """q(t) from the momentum constraint (eq. 3) with theta on the planned quintic (theta0 = 0,
    start rate omega, back to 0 at rest at dt), integrated by scipy (rtol 1e-12)."""
    c = quintic_coefficients(0.0, 0.0, phase.duration, start_rate=phase.body_rate)
    rate = np.polynomial.Polynomial(c).deriv()
    h0 = float(params.M11(q0)) * phase.body_rate

    def rhs(t, y):
        return [(h0 - params.M11(y[0]) * rate(t)) / params.M12(y[0])]

    sol = solve_ivp(rhs, (0.0, phase.duration), [q0], method="DOP853", rtol=1e-12, atol=1e-12,
                    dense_output=True)
    return sol.sol(times)[0]


def test_hinge_path_matches_the_reduced_model(perfect):
    """The plant's hinge angle = the reduced model's (scipy) within 1e-6 rad; for the wheel
    (l = 0, M11, M12 constant) eq. (3) integrates in closed form: q_td = q0 + h0 dt / I1."""
    for phase_name in PHASES:
        r = perfect[(phase_name, "tail")]
        expected = _reduced_model_hinge(r.scenario.params, PHASES[phase_name], r.scenario.q0,
                                        r.time)
        assert np.max(np.abs(r.q - expected)) <= 1e-6
        w = perfect[(phase_name, "wheel")]
        assert w.touchdown_state["q"] == pytest.approx(
            w.scenario.q0 + w.h0 * w.flight_time / w.scenario.params.I1, abs=1e-6)


def test_tail_out_of_range_is_reported(perfect):
    """The extended phase's tail sweeps from +90 deg to q_td = -73.3 deg (the reduced model says
    so independently): in range for [-100, 100] deg, out of range for [-60, 100] deg. A gathered
    flight started straight down has to sweep beyond +100 deg."""
    r = perfect[("extended", "tail")]
    q_td = _reduced_model_hinge(r.scenario.params, PHASES["extended"], math.pi / 2,
                                np.array([0.08]))[0]
    assert math.radians(-100) < q_td < math.radians(-60)
    assert r.hinge_in_range and r.summary()["hinge_in_range"]
    narrow = simulate_flight(q_min=math.radians(-60))
    assert not narrow.hinge_in_range and not narrow.summary()["hinge_in_range"]
    assert narrow.hinge_min == pytest.approx(q_td, abs=1e-6)
    assert not narrow.success() and abs(narrow.touchdown_pitch_error) <= 1e-6
    wrong_side = simulate_flight(phase="gathered", q0=math.pi / 2, control_rate=1000.0)
    assert wrong_side.hinge_max > math.radians(100) and not wrong_side.hinge_in_range
    # A wheel has no range.
    assert simulate_flight(params=paper_wheel(), control_rate=1000.0).scenario.q_max == math.inf


# --------------------------------------------------------------------------- control loop


@pytest.mark.parametrize("phase", list(PHASES))
def test_sampled_control_error_is_first_order_in_the_period(phase):
    """Zero-order-held torque at 500 Hz / 1 kHz: the touchdown error is first order in the period
    Ts (measured: extended tail -0.100 rad/s * Ts, gathered tail 0.036 rad/s * Ts, wheels
    smaller); bound |error| <= 0.2 rad/s * Ts (2x margin), halving Ts halves it (ratio in
    [1.6, 2.4]), and it is not zero (the hold is in the loop)."""
    errors = {}
    for rate in (500.0, 1000.0):
        r = simulate_flight(phase=phase, control_rate=rate)
        errors[rate] = r.touchdown_pitch_error
        assert 1e-6 < abs(errors[rate]) <= 0.2 / rate
    assert 1.6 <= errors[500.0] / errors[1000.0] <= 2.4


def test_zero_order_hold_holds_the_torque():
    """At 500 Hz the applied torque is constant on each 2 ms period and changes from one to the
    next; its first value is the continuous controller's torque at lift-off (1e-9 N m). (A log
    sample at a sampling instant t_k shows the torque held up to t_k: Drake publishes before the
    update at t_k.)"""
    sampled = simulate_flight(control_rate=500.0, log_period=1e-4)
    continuous = simulate_flight(log_period=1e-4)
    assert sampled.applied_torque[0] == pytest.approx(continuous.applied_torque[0], abs=1e-9)
    phase = sampled.time / 2e-3
    away = np.abs(phase - np.round(phase)) > 1e-6  # not at a sampling instant
    k = np.floor(phase).astype(int)
    held = []
    for period in range(40):
        values = sampled.applied_torque[away & (k == period)]
        assert values.size >= 18 and np.all(values == values[0])
        held.append(values[0])
    assert np.all(np.diff(held) != 0)


def test_noise_is_seeded_and_bitwise_reproducible():
    kwargs = dict(control_rate=1000.0, noise=0.005)
    a = simulate_flight(seed=7, **kwargs)
    b = simulate_flight(seed=7, **kwargs)
    c = simulate_flight(seed=8, **kwargs)
    quiet = simulate_flight(control_rate=1000.0)
    for name in ("theta", "q", "qdot", "applied_torque", "com"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
    assert a.touchdown_pitch_error == b.touchdown_pitch_error
    assert a.touchdown_pitch_error != c.touchdown_pitch_error
    assert not np.array_equal(a.applied_torque, quiet.applied_torque)
    # The loop tracks the noisy measurement: the touchdown error is of the noise's size.
    assert 1e-5 < abs(a.touchdown_pitch_error) < 5 * 0.005
    # The noise does not touch the plant's physics: momentum and CoM stay exact.
    assert np.max(np.abs(a.momentum - a.h0)) <= 1e-9


def test_delay_torque_limit_and_model_error():
    base = simulate_flight(control_rate=1000.0)
    delayed = simulate_flight(control_rate=1000.0, delay=0.002)
    assert abs(delayed.touchdown_pitch_error) > 3 * abs(base.touchdown_pitch_error)
    # The delayed loop starts from the lift-off measurement: same first torque.
    assert delayed.applied_torque[0] == base.applied_torque[0]
    limited = simulate_flight(control_rate=1000.0, torque_limit=100.0)
    assert limited.saturated and limited.summary()["saturated"]
    assert np.max(np.abs(limited.applied_torque)) <= 100.0 * (1 + 1e-12)
    assert np.max(np.abs(limited.commanded_torque)) > 100.0
    assert abs(limited.touchdown_pitch_error) > 10 * abs(base.touchdown_pitch_error)
    # A 10 % wrong model and a 10 % wrong lift-off rate: feedback still lands within 1e-3 rad.
    wrong = simulate_flight(control_rate=1000.0, liftoff_rate_error=0.1,
                            controller_params=perturbed_params(paper_tail(), e_m1=0.1,
                                                               e_size=-0.1, e_I0=0.1, e_r=0.1))
    assert wrong.scenario.controller_params.l == pytest.approx(0.45)
    assert wrong.h0 == pytest.approx(float(paper_tail().M11(math.pi / 2)) * -3.05 * 1.1)
    assert 1e-6 < abs(wrong.touchdown_pitch_error - base.touchdown_pitch_error) < 1e-3


def test_bad_scenarios_are_refused():
    cases = [(dict(delay=0.001), "control rate"), (dict(control_rate=1000.0, delay=0.0015),
                                                   "whole number"),
             (dict(q0=2.0), "outside the hinge range"), (dict(noise=-1.0), "noise"),
             (dict(phase="bogus"), "phase"), (dict(phase=None), "body_rate"),
             (dict(touchdown_height=1.0), "apex"), (dict(control_rate=0.0), "control_rate"),
             (dict(seed=-1), "seed"), (dict(controller_params=paper_wheel()), "appendage")]
    for kwargs, match in cases:
        with pytest.raises(FlightError, match=match):
            FlightScenario(**kwargs).resolved()


def test_a_diverging_loop_ends_with_a_named_error():
    """An unstable sampled loop (a light tail at 250 Hz with 8 ms of delay and 0.02 rad of noise)
    runs away: its hinge rate passes DIVERGED_RATE within 0.05 s. The flight stops there with a
    FlightError saying so (it used to integrate for minutes with ever smaller steps)."""
    p = TemplateParams(appendage="tail", m0=7.975, I0=1.603, m1=0.6075, I1=0.0, r=0.1564,
                       l=0.2497)
    scenario = FlightScenario(params=p, control_rate=250.0, delay=0.008, noise=0.02, seed=11)
    with pytest.raises(FlightError, match=r"diverged: \|(qdot|thetadot)\| = .* > 10000 rad/s"):
        simulate_flight(scenario)
    stable = simulate_flight(dataclasses.replace(scenario, noise=0.0, delay=0.0))
    assert np.max(np.abs(stable.qdot)) < DIVERGED_RATE

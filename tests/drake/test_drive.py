"""drake_tail.drake.drive on the URDF MultibodyPlant: eqs. (8)-(11) and the drift of eq. (21)
with the hinge driven or the body held, and path (in)dependence (III.D)."""

import math

import numpy as np
import pytest

from drake_tail.drake.drive import drive_hinge, hold_body
from drake_tail.model.closed_forms import (
    body_angle,
    body_angle_rheonomic,
    body_angle_zero_momentum,
    drift_hinge_angle,
    drift_interval,
    drift_is_monotone,
    drift_rate,
    drift_singular_time,
)
from drake_tail.model.params import TemplateParams, paper_tail, paper_wheel
from drake_tail.model.trajectories import quintic, quintic_through


# ------------------------------------------------------------------ (9)-(11) and (21) on the plant
@pytest.mark.parametrize("params, h0", [(paper_tail(r=0.0), 1.3), (paper_wheel(), -0.9),
                                        (paper_wheel(r=0.0), 2.0)],
                         ids=["eq9 tail r=0", "eq10 wheel", "eq11 wheel r=0"])
def test_rheonomic_closed_forms_match_plant(params, h0):
    # Drive the hinge of the MultibodyPlant through a detour; theta(t) must follow
    # M11 (theta - theta0) + M12 (q - q0) = h0 t with the simulated q(t). RK methods conserve this
    # linear invariant exactly, so the agreement is at rounding level (measured 1e-14); 1e-9 is the
    # tolerance. Against the *desired* q(t) the hinge tracking error (~4e-10 at accuracy 1e-10)
    # enters: 1e-8.
    T = 1.0
    traj = quintic_through([-0.5, 2.6, 1.1], T)
    ts = np.linspace(0.0, T, 9)
    res = drive_hinge(params, traj, h0=h0, theta0=0.2, sample_times=ts)
    assert res.q_error < 1e-8
    np.testing.assert_allclose(res.h, h0, atol=1e-9)  # Drake's momentum about the CoM
    closed = body_angle_rheonomic(params, res.q, res.t, h0, q0=-0.5, theta0=0.2)
    assert np.max(np.abs(res.theta - closed)) < 1e-9
    q_des = np.array([traj.value(t)[0, 0] for t in ts])
    assert np.max(np.abs(res.theta - body_angle(params, q_des, h0=h0, t=ts, q0=-0.5,
                                                  theta0=0.2))) < 1e-8


def test_eq8_matches_plant_sweep():
    # A 1.5-turn sweep on the plant with h0 = 0 lands on eq. (8) (tracking error ~1e-9).
    p = TemplateParams.tail(m1=3.0, l=0.6, I1=0.05, r=0.5)
    traj = quintic(-1.0, -1.0 + 3 * math.pi, 1.0)
    ts = np.linspace(0, 1.0, 6)
    res = drive_hinge(p, traj, h0=0.0, theta0=0.1, sample_times=ts)
    closed = body_angle_zero_momentum(p, res.q, q0=-1.0, theta0=0.1)
    assert np.max(np.abs(res.theta - closed)) < 1e-8


@pytest.mark.parametrize("params, h0", [(paper_tail(), 0.3), (TemplateParams.tail(I1=0.05), 1.0),
                                        (paper_wheel(), 1.5)],
                         ids=["paper tail", "tail I1", "wheel"])
def test_drift_eq21_matches_plant_with_body_held(params, h0):
    # Body held at rest by the eq. (18) computed torque; the hinge must drift as eq. (21).
    # Tolerance 1e-6 rad over up to 6 rad of drift: RK5 at accuracy 1e-10 leaves ~3e-8 (measured).
    assert drift_is_monotone(params)
    ts = np.linspace(0.0, 1.0, 11)
    res = hold_body(params, h0=h0, duration=1.0, q0=0.2, theta0=0.1, sample_times=ts)
    np.testing.assert_allclose(res.theta, 0.1, atol=1e-9)
    np.testing.assert_allclose(res.thetadot, 0.0, atol=1e-9)
    assert np.max(np.abs(res.q - drift_hinge_angle(params, ts, h0, q0=0.2))) < 1e-6
    np.testing.assert_allclose(res.qdot, drift_rate(params, res.q, h0), rtol=1e-7)


def test_drift_non_monotone_case_on_plant_and_beyond_singularity():
    # I1 + mu l^2 < mu r l: M12 vanishes at cos q = -M22/(mu r l); the held-body drift reaches it in
    # finite time and stops there (NaN after).
    p = TemplateParams.tail(m1=2.0, l=0.3, r=0.8, I1=0.0)
    h0, q0 = 0.5, 0.2
    assert not drift_is_monotone(p)
    lo, hi = drift_interval(p, q0)
    assert hi == pytest.approx(p.singular_hinge_angles()[1], rel=1e-15) and lo == -hi
    t_s = drift_singular_time(p, h0, q0)
    assert 0 < t_s < math.inf
    assert drift_hinge_angle(p, t_s, h0, q0=q0) == pytest.approx(hi, abs=1e-9)
    assert math.isnan(drift_hinge_angle(p, 1.01 * t_s, h0, q0=q0))
    assert abs(drift_rate(p, hi, h0)) > 1e12
    # Eq. (21) residual on the solvable part.
    ts = np.linspace(-0.9 * t_s, 0.99 * t_s, 15)
    qs = drift_hinge_angle(p, ts, h0, q0=q0)
    f = lambda q: p.M22 * q + p.mu * p.r * p.l * np.sin(q)  # noqa: E731
    np.testing.assert_allclose(f(qs), f(q0) + h0 * ts, atol=1e-12)
    assert np.all(np.diff(qs) > 0)
    # Starting where M12 < 0 the drift runs the other way (qdot = h0/M12 < 0).
    assert drift_hinge_angle(p, 0.05, h0, q0=3.0) < 3.0
    with pytest.raises(ValueError):
        drift_interval(p, hi)
    # On the plant up to 80 % of the singular time (D* grows as M12 -> 0; tolerance 1e-6 as above).
    ts = np.linspace(0.0, 0.8 * t_s, 5)
    res = hold_body(p, h0=h0, duration=ts[-1], q0=q0, sample_times=ts)
    assert np.max(np.abs(res.q - drift_hinge_angle(p, ts, h0, q0=q0))) < 1e-6


# ------------------------------------------------------------------------- path dependence (III.D)
def _two_histories(params, h0, qa=-0.6, qb=0.8, via=2.5, T=1.0):
    straight = drive_hinge(params, quintic(qa, qb, T), h0=h0, theta0=0.1)
    detour = drive_hinge(params, quintic_through([qa, via, qb], T), h0=h0, theta0=0.1)
    for res in (straight, detour):
        # The hinge really followed its history (computed torque; measured error ~4e-10) and
        # Drake's angular momentum about the CoM stayed h0 (conserved to ~1e-10).
        assert res.q_error < 1e-8
        np.testing.assert_allclose(res.h, h0, atol=1e-8)
        assert res.q[-1] == pytest.approx(qb, abs=1e-8)
        assert res.t[-1] == pytest.approx(T)
    return straight, detour


def test_path_dependence_nonholonomic():
    # h0, r, l != 0: the same end points and duration, different final body angles. Measured
    # difference 0.046 rad for the paper tail with h0 = 1.5; integrator noise is ~1e-10.
    straight, detour = _two_histories(paper_tail(), 1.5)
    assert abs(straight.theta_final - detour.theta_final) > 1e-2


@pytest.mark.parametrize("params, h0", [(paper_tail(), 0.0), (paper_wheel(), 0.0),
                                        (paper_tail(r=0.0), 1.5), (paper_wheel(), 1.5),
                                        (paper_wheel(r=0.0), 1.5)],
                         ids=["tail h0=0", "wheel h0=0", "tail r=0", "wheel l=0", "wheel r=l=0"])
def test_path_independence_holonomic(params, h0):
    # Holonomic: the final angle depends only on the end points and the elapsed time. Tolerance
    # 1e-8: the hinge tracking error (~4e-10 at accuracy 1e-10) times M12/M11 < 1, measured 2e-10.
    straight, detour = _two_histories(params, h0)
    assert abs(straight.theta_final - detour.theta_final) < 1e-8
    expected = body_angle(params, 0.8, h0=h0, t=1.0, q0=-0.6, theta0=0.1)
    assert straight.theta_final == pytest.approx(expected, abs=1e-8)

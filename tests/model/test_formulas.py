"""Tests of drake_tail.model.formulas: eqs. (12)-(15) and the eq. (8) body angle.

Every formula is checked against an independent derivation: a numerical integration of the
reduced model (drake_tail.model.dynamics.accelerations, i.e. eq. 2) with scipy's DOP853, or a
quadrature of the momentum constraint. Random draws are seeded. Tolerances are stated where they
are used.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from drake_tail.model import closed_forms, dynamics
from drake_tail.model.formulas import (
    DesignError,
    bang_bang_torque,
    body_angle_change,
    tail_mass,
    tail_speed,
    wheel_speed,
)
from drake_tail.model.params import TemplateParams
from drake_tail.model.sampling import random_designs

DEG = math.pi / 180.0
PAPER = dict(m0=40.0, I0=2.0)          # the paper's body (VI.A)
# DOP853 at rtol 1e-11 / atol 1e-12 reproduces these smooth maneuvers to ~1e-9 relative, so
# formula checks against it use 1e-7: far below any modelling error (a wrong factor 1/2, a
# wrong mu or sign would be >= 1e-2) yet well above the integrator's own error.
INTEGRATION_RTOL = 1e-7


# ---------------------------------------------------------------------- helpers
def _integrate_bang_bang(params, tau, duration):
    """Integrate eq. (2) (dynamics.accelerations) from rest: +tau on [0, t/2], -tau on [t/2, t].

    Returns (theta(t) - theta0, thetadot(t), q(t) - q0, qdot(t/2), max |qdot| on a fine grid)."""
    def rhs(sign):
        def f(t, x):
            _, q, thd, qd = x
            thdd, qdd = dynamics.accelerations(params, q, thd, qd, sign * tau)
            return [thd, qd, float(thdd), float(qdd)]
        return f

    x0 = [0.0, 0.3, 0.0, 0.0]
    half = duration / 2.0
    a = solve_ivp(rhs(1.0), (0.0, half), x0, method="DOP853", rtol=1e-11, atol=1e-12,
                  dense_output=True)
    b = solve_ivp(rhs(-1.0), (half, duration), a.y[:, -1], method="DOP853", rtol=1e-11,
                  atol=1e-12, dense_output=True)
    ts = np.linspace(0.0, half, 2001)
    qd_max = max(np.abs(a.sol(ts)[3]).max(), np.abs(b.sol(ts + half)[3]).max())
    end = b.y[:, -1]
    return end[0] - x0[0], end[2], end[1] - x0[1], a.y[3, -1], qd_max


# ---------------------------------------------------------------------- eq. (12)-(15)
def test_bang_bang_torque_value_and_sign():
    tau = bang_bang_torque(2.0, 10 * DEG, 0.2)
    assert tau == pytest.approx(-4 * 2.0 * 10 * DEG / 0.04, rel=1e-15)
    assert abs(tau) == pytest.approx(34.906585, rel=1e-7)        # the paper's maneuver
    assert bang_bang_torque(2.0, -10 * DEG, 0.2) == pytest.approx(-tau)   # nose-down > 0
    np.testing.assert_allclose(bang_bang_torque(2.0, np.array([0.1, -0.2]), 0.5),
                               [-3.2, 6.4], rtol=1e-14)


@pytest.mark.parametrize("dtheta", [10 * DEG, -25 * DEG])
@pytest.mark.parametrize("m1, rho", [(2.0, 0.25), (0.7, 0.12)])
def test_eq12_eq13_against_integrated_wheel(dtheta, m1, rho):
    """Eq. (12) turns the body by exactly dtheta and stops it; eq. (13) is the peak wheel
    speed, reached at t/2 (r = 0, integration of eq. 2)."""
    params = TemplateParams.wheel(m1=m1, rho=rho, r=0.0, **PAPER)
    T = 0.2
    tau = bang_bang_torque(params.I0, dtheta, T)
    dth, thd_end, _, qd_half, qd_max = _integrate_bang_bang(params, tau, T)
    assert dth == pytest.approx(dtheta, rel=INTEGRATION_RTOL)
    assert abs(thd_end) < 1e-8 * abs(dtheta) / T                 # ends at rest
    speed = wheel_speed(tau, T, params.I0, params.I1)
    assert abs(qd_half) == pytest.approx(speed, rel=INTEGRATION_RTOL)
    assert qd_max == pytest.approx(speed, rel=INTEGRATION_RTOL)   # the peak is at t/2
    assert np.sign(qd_half) == np.sign(tau)                      # the wheel spins with +tau


@pytest.mark.parametrize("dtheta, dq, l", [(10 * DEG, -math.pi, 0.5), (-20 * DEG, 2.5, 0.3),
                                           (5 * DEG, -1.0, 0.8)])
def test_eq14_eq15_against_integrated_tail(dtheta, dq, l):
    """A point-mass tail sized by eq. (14) sweeps exactly dq while the body turns dtheta under the
    eq. (12) torque, and its peak hinge speed is eq. (15) (r = 0, integration of eq. 2)."""
    T = 0.25
    m1 = tail_mass(dtheta, dq, l, PAPER["I0"], PAPER["m0"])
    params = TemplateParams.tail(m1=m1, l=l, I1=0.0, r=0.0, **PAPER)
    tau = bang_bang_torque(params.I0, dtheta, T)
    dth, _, sweep, qd_half, qd_max = _integrate_bang_bang(params, tau, T)
    assert dth == pytest.approx(dtheta, rel=INTEGRATION_RTOL)
    assert sweep == pytest.approx(dq, rel=INTEGRATION_RTOL)
    speed = tail_speed(tau, T, params.I0, params.m0, m1, l)
    assert qd_max == pytest.approx(speed, rel=INTEGRATION_RTOL)
    assert abs(qd_half) == pytest.approx(speed, rel=INTEGRATION_RTOL)


def test_eq14_paper_example_and_closed_form_eq8():
    """docs/errata.md item 8: dtheta = 10 deg, l = 0.5, I0 = 2, m0 = 40, dq = -180 deg -> 0.476 kg;
    the closed form eq. (8) at r = 0 maps that sweep back to dtheta (to round-off)."""
    m1 = tail_mass(10 * DEG, -math.pi, 0.5, 2.0, 40.0)
    assert m1 == pytest.approx(0.476, abs=5e-4)
    assert m1 == pytest.approx(10 / 21, rel=1e-12)     # mu l^2 = I0 dth/(pi - dth) exactly
    rng = np.random.default_rng(14)
    for _ in range(20):
        dth = rng.uniform(-0.5, 0.5)
        dq = -np.sign(dth) * rng.uniform(abs(dth) * 1.5, 2 * math.pi)
        l, I0, m0 = rng.uniform(0.2, 1.0), rng.uniform(0.5, 5.0), rng.uniform(10, 80)
        try:
            m1 = tail_mass(dth, dq, l, I0, m0)
        except DesignError:
            continue                                            # too short a tail for this sweep
        q0 = rng.uniform(-math.pi, math.pi)
        back = body_angle_change(q0, q0 + dq, m0=m0, I0=I0, m1=m1, I1=0.0, r=0.0, l=l)
        assert back == pytest.approx(dth, rel=1e-12)


@pytest.mark.parametrize("args, why", [
    ((0.0, -1.0, 0.5, 2.0, 40.0), "no rotation"),
    ((0.2, 1.0, 0.5, 2.0, 40.0), "same sense"),
    ((0.2, -0.1, 0.5, 2.0, 40.0), "must sweep more"),
    ((0.2, -math.pi, 0.01, 2.0, 40.0), "too short"),
])
def test_tail_mass_no_solution_says_why(args, why):
    with pytest.raises(DesignError, match=why):
        tail_mass(*args)


def test_speed_formulas_validate_inputs():
    with pytest.raises(DesignError, match="I1"):
        wheel_speed(10.0, 0.2, 2.0, 0.0)
    with pytest.raises(DesignError, match="duration"):
        tail_speed(10.0, -0.2, 2.0, 40.0, 0.5, 0.5)
    # tail_speed at r = 0 equals the wheel formula with I1 -> mu l^2 (same decoupled equation)
    mu = 40 * 0.5 / 40.5
    assert tail_speed(-7.0, 0.3, 2.0, 40.0, 0.5, 0.5) == pytest.approx(
        wheel_speed(7.0, 0.3, 2.0, mu * 0.25), rel=1e-14)


def test_eq8_closed_form_against_quadrature():
    """body_angle_change (eq. 8, continued through q = pi) against a quadrature of the h0 = 0
    constraint dtheta/dq = -M12/M11, r > 0, paths up to two turns (quad tolerance 1e-12)."""
    rng = np.random.default_rng(8)
    for _ in range(15):
        m0, I0 = rng.uniform(10, 80), rng.uniform(0.5, 5)
        m1, l, r, I1 = rng.uniform(0.2, 4), rng.uniform(0.1, 1), rng.uniform(0, 0.6), \
            rng.uniform(0, 0.05)
        q0, q = rng.uniform(-4, 4, size=2) * math.pi / 2 * rng.choice([1, 2])
        p = TemplateParams(appendage="tail", m0=m0, I0=I0, m1=m1, I1=I1, r=r, l=l)
        ref = quad(lambda x, p=p: -p.M12(x) / p.M11(x), q0, q, epsabs=1e-13, epsrel=1e-12,
                   limit=200)[0]
        got = body_angle_change(q0, q, m0=m0, I0=I0, m1=m1, I1=I1, r=r, l=l)
        assert got == pytest.approx(ref, rel=1e-10, abs=1e-12)


def test_body_angle_change_is_holonomy_eq8():
    """body_angle_change is closed_forms.body_angle_zero_momentum on arrays of designs."""
    d = random_designs(5, seed=9, appendage="tail")
    q = np.linspace(-7.0, 9.0, 17)[:, None]
    got = body_angle_change(0.3, q, **{k: v for k, v in d.items() if k != "rho"})
    assert got.shape == (17, 5)
    for i in range(5):
        p = TemplateParams(appendage="tail", **{k: float(v[i]) for k, v in d.items()})
        np.testing.assert_array_equal(got[:, i], closed_forms.body_angle_zero_momentum(
            p, q[:, 0], q0=0.3))

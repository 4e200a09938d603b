"""drake_tail.model.closed_forms: eq. (8) against high-accuracy integration over many turns, its
degenerate linear cases, eqs. (9)-(11) dispatch and the drift of eq. (21)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from drake_tail.model.closed_forms import (
    NonholonomicError,
    body_angle,
    body_angle_eq8_principal,
    body_angle_rheonomic,
    body_angle_zero_momentum,
    drift_hinge_angle,
    drift_singular_time,
    eq8_coefficients,
)
from drake_tail.model.params import TemplateParams, paper_tail, paper_wheel
from tests.random_tails import random_designs


# --------------------------------------------------------------------------------- closed form (8)
def test_eq8_matches_high_accuracy_integration_over_multiple_turns():
    # Reference: DOP853 with rtol 1e-12 (atol 1e-14) of dtheta/dq = -M12/M11 over sweeps of up to
    # +-2 turns. Tolerance 1e-9: the reference's global error over 4 pi is ~1e-11 (measured worst
    # 1.2e-11), the closed form is exact to rounding.
    rng = np.random.default_rng(2024)
    designs = random_designs(7, 12)
    crossed = 0
    for p in designs:
        q0 = rng.uniform(-math.pi, math.pi)
        q1 = q0 + rng.uniform(-4 * math.pi, 4 * math.pi)
        qs = np.linspace(q0, q1, 41)
        sol = solve_ivp(lambda q, th, p=p: -p.M12(q) / p.M11(q), (q0, q1), [0.3], method="DOP853",
                        rtol=1e-12, atol=1e-14, t_eval=qs)
        assert sol.success
        closed = body_angle_zero_momentum(p, qs, q0=q0, theta0=0.3)
        assert np.max(np.abs(closed - sol.y[0])) < 1e-9
        # The printed principal-branch form is off by multiples of (A/C) pi once the sweep leaves
        # (-pi, pi) (and r l != 0); the unwrapped one is not.
        printed = body_angle_eq8_principal(p, qs, q0=q0, theta0=0.3)
        if p.r * p.l > 0 and np.any(np.abs(qs) > math.pi + 0.1):
            crossed += 1
            assert np.max(np.abs(printed - sol.y[0])) > 1e-3
    assert crossed >= 5
    # Inside (-pi, pi) both forms agree.
    p = paper_tail()
    qs = np.linspace(-3.1, 3.1, 25)
    np.testing.assert_allclose(body_angle_eq8_principal(p, qs, q0=0.2),
                               body_angle_zero_momentum(p, qs, q0=0.2), atol=1e-13)


def test_eq8_at_exact_multiples_of_pi_and_scalar_output():
    p = paper_tail()
    qs = np.array([-3 * math.pi, -math.pi, math.pi, 3 * math.pi, 4 * math.pi])
    sol = solve_ivp(lambda q, th: -p.M12(q) / p.M11(q), (0.0, 4 * math.pi), [0.0],
                    method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
    sol_neg = solve_ivp(lambda q, th: -p.M12(q) / p.M11(q), (0.0, -3 * math.pi), [0.0],
                        method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
    for q in qs:
        ref = sol.sol(q)[0] if q >= 0 else sol_neg.sol(q)[0]
        value = body_angle_zero_momentum(p, q)
        assert isinstance(value, float)
        assert value == pytest.approx(ref, abs=1e-9)


@pytest.mark.parametrize("params", [paper_tail(r=0.0), paper_wheel(), paper_wheel(r=0.0),
                                    TemplateParams.tail(l=0.0, I1=0.2)],
                         ids=["tail r=0", "wheel l=0", "wheel r=l=0", "tail l=0"])
def test_eq8_degenerates_to_linear_when_r_or_l_is_zero(params):
    A, B, C = eq8_coefficients(params)
    assert B == pytest.approx(C, rel=1e-15)
    qs = np.linspace(-9.0, 9.0, 19)
    ratio = params.M12(0.0) / params.M11(0.0)
    np.testing.assert_allclose(body_angle_zero_momentum(params, qs, q0=0.5, theta0=-0.2),
                               -0.2 - ratio * (qs - 0.5), atol=1e-13)
    # and it is eqs. (9)-(11) with h0 = 0.
    np.testing.assert_allclose(body_angle_rheonomic(params, qs, 0.0, 0.0, q0=0.5, theta0=-0.2),
                               -0.2 - ratio * (qs - 0.5), atol=1e-13)


def test_closed_form_dispatch():
    p = paper_tail()
    assert body_angle(p, 1.0, q0=0.2) == body_angle_zero_momentum(p, 1.0, q0=0.2)
    with pytest.raises(NonholonomicError):
        body_angle(p, 1.0, h0=0.5, t=1.0)
    with pytest.raises(NonholonomicError):
        body_angle_rheonomic(p, 1.0, 1.0, 0.5)
    with pytest.raises(ValueError, match="time"):
        body_angle(paper_wheel(), 1.0, h0=0.5)
    w = paper_wheel()
    assert body_angle(w, 1.0, h0=0.5, t=2.0) == pytest.approx(
        (0.5 * 2.0 - w.I1 * 1.0) / (w.I0 + w.I1 + w.mu * w.r ** 2), rel=1e-15)


def test_drift_monotone_root_finding_long_times():
    p = paper_tail()
    ts = np.array([-30.0, -1.0, 0.0, 2.5, 40.0])
    qs = drift_hinge_angle(p, ts, 0.8, q0=-0.4)
    f = lambda q: p.M22 * q + p.mu * p.r * p.l * np.sin(q)  # noqa: E731
    np.testing.assert_allclose(f(qs), f(-0.4) + 0.8 * ts, atol=1e-11)
    assert drift_singular_time(p, 0.8, -0.4) == math.inf
    # r = 0: linear drift.
    w = paper_wheel(r=0.0)
    assert drift_hinge_angle(w, 2.0, 0.5, q0=0.1) == pytest.approx(0.1 + 0.5 * 2.0 / w.I1)

"""Tests of drake_tail.analysis.design: eqs. (12)-(15), sizing, and the vectorized screening.

Every formula is checked against an independent derivation: a numerical integration of the
reduced model (drake_tail.model.dynamics.accelerations, i.e. eq. 2) with scipy's DOP853, or a quadrature
of the momentum constraint. Random draws are seeded. Tolerances are stated where they are used.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import minimize_scalar

from drake_tail.analysis import design
from drake_tail.analysis.design import DesignError
from drake_tail.model import dynamics
from drake_tail.model.params import TemplateParams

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


def _params(design_dict, i=None):
    d = {k: (v if i is None else v[i]) for k, v in design_dict.items()}
    appendage = "wheel" if d["l"] == 0.0 else "tail"
    return TemplateParams(appendage=appendage, m0=d["m0"], I0=d["I0"], m1=d["m1"], I1=d["I1"],
                          r=d["r"], l=d["l"], rho=d.get("rho", 0.0))


def _quintic(t, dtheta, T):
    u = t / T
    return (dtheta * (10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5),
            dtheta / T * 30 * u ** 2 * (1 - u) ** 2,
            dtheta / T ** 2 * 60 * u * (1 - u) * (1 - 2 * u))


def _reference_maneuver(params, dtheta, T, q0=math.pi / 2):
    """Independent reference for screen_designs: integrate the forward dynamics (eq. 2,
    dynamics.accelerations) driven by the body-angle inverse dynamics (eq. 18,
    dynamics.body_angle_inverse_dynamics) of the quintic, with scipy DOP853 (rtol 1e-11), and
    take the peaks of |tau|, |qdot|, |tau qdot| from the dense output (grid of 4001 points, the
    three highest local maxima polished with a bounded scalar minimizer)."""
    def torque(t, x):
        _, q, thd, qd = x
        thdd_d = _quintic(t, dtheta, T)[2]
        return float(dynamics.body_angle_inverse_dynamics(params, q, thd, qd, thdd_d))

    def f(t, x):
        tau = torque(t, x)
        thdd, qdd = dynamics.accelerations(params, x[1], x[2], x[3], tau)
        return [x[2], x[3], float(thdd), float(qdd)]

    sol = solve_ivp(f, (0.0, T), [0.0, q0, 0.0, 0.0], method="DOP853", rtol=1e-11, atol=1e-12,
                    dense_output=True)
    assert sol.success

    def signals(t):
        x = sol.sol(t)
        tau = torque(t, x)
        return np.array([abs(tau), abs(x[3]), abs(tau * x[3])])

    ts = np.linspace(0.0, T, 4001)
    ys = np.array([signals(t) for t in ts])               # (n_t, 3)
    peaks = []
    for k in range(3):
        y = ys[:, k]
        im = np.flatnonzero((y[1:-1] >= y[:-2]) & (y[1:-1] > y[2:])) + 1
        best = 0.0
        for i in im[np.argsort(y[im])[::-1][:3]]:
            res = minimize_scalar(lambda t: -signals(t)[k], bounds=(ts[i - 1], ts[i + 1]),
                                  method="bounded", options={"xatol": 1e-13 * T})
            best = max(best, -res.fun, y[i])
        peaks.append(best)
    theta_end = sol.y[0, -1]
    return dict(peak_torque=peaks[0], peak_speed=peaks[1], peak_power=peaks[2],
                sweep=sol.y[1, -1] - q0, theta_end=theta_end)


# ---------------------------------------------------------------------- eq. (12)-(15)
def test_bang_bang_torque_value_and_sign():
    tau = design.bang_bang_torque(2.0, 10 * DEG, 0.2)
    assert tau == pytest.approx(-4 * 2.0 * 10 * DEG / 0.04, rel=1e-15)
    assert abs(tau) == pytest.approx(34.906585, rel=1e-7)        # the paper's maneuver
    assert design.bang_bang_torque(2.0, -10 * DEG, 0.2) == pytest.approx(-tau)   # nose-down > 0
    np.testing.assert_allclose(design.bang_bang_torque(2.0, np.array([0.1, -0.2]), 0.5),
                               [-3.2, 6.4], rtol=1e-14)


@pytest.mark.parametrize("dtheta", [10 * DEG, -25 * DEG])
@pytest.mark.parametrize("m1, rho", [(2.0, 0.25), (0.7, 0.12)])
def test_eq12_eq13_against_integrated_wheel(dtheta, m1, rho):
    """Eq. (12) turns the body by exactly dtheta and stops it; eq. (13) is the peak wheel
    speed, reached at t/2 (r = 0, integration of eq. 2)."""
    params = TemplateParams.wheel(m1=m1, rho=rho, r=0.0, **PAPER)
    T = 0.2
    tau = design.bang_bang_torque(params.I0, dtheta, T)
    dth, thd_end, _, qd_half, qd_max = _integrate_bang_bang(params, tau, T)
    assert dth == pytest.approx(dtheta, rel=INTEGRATION_RTOL)
    assert abs(thd_end) < 1e-8 * abs(dtheta) / T                 # ends at rest
    speed = design.wheel_speed(tau, T, params.I0, params.I1)
    assert abs(qd_half) == pytest.approx(speed, rel=INTEGRATION_RTOL)
    assert qd_max == pytest.approx(speed, rel=INTEGRATION_RTOL)   # the peak is at t/2
    assert np.sign(qd_half) == np.sign(tau)                      # the wheel spins with +tau


@pytest.mark.parametrize("dtheta, dq, l", [(10 * DEG, -math.pi, 0.5), (-20 * DEG, 2.5, 0.3),
                                           (5 * DEG, -1.0, 0.8)])
def test_eq14_eq15_against_integrated_tail(dtheta, dq, l):
    """A point-mass tail sized by eq. (14) sweeps exactly dq while the body turns dtheta under the
    eq. (12) torque, and its peak hinge speed is eq. (15) (r = 0, integration of eq. 2)."""
    T = 0.25
    m1 = design.tail_mass(dtheta, dq, l, PAPER["I0"], PAPER["m0"])
    params = TemplateParams.tail(m1=m1, l=l, I1=0.0, r=0.0, **PAPER)
    tau = design.bang_bang_torque(params.I0, dtheta, T)
    dth, _, sweep, qd_half, qd_max = _integrate_bang_bang(params, tau, T)
    assert dth == pytest.approx(dtheta, rel=INTEGRATION_RTOL)
    assert sweep == pytest.approx(dq, rel=INTEGRATION_RTOL)
    speed = design.tail_speed(tau, T, params.I0, params.m0, m1, l)
    assert qd_max == pytest.approx(speed, rel=INTEGRATION_RTOL)
    assert abs(qd_half) == pytest.approx(speed, rel=INTEGRATION_RTOL)


def test_eq14_paper_example_and_closed_form_eq8():
    """ERRATA item 8: dtheta = 10 deg, l = 0.5, I0 = 2, m0 = 40, dq = -180 deg -> 0.476 kg; and
    the closed form eq. (8) at r = 0 maps that sweep back to dtheta (to round-off)."""
    m1 = design.tail_mass(10 * DEG, -math.pi, 0.5, 2.0, 40.0)
    assert m1 == pytest.approx(0.476, abs=5e-4)
    assert m1 == pytest.approx(10 / 21, rel=1e-12)     # mu l^2 = I0 dth/(pi - dth) exactly
    rng = np.random.default_rng(14)
    for _ in range(20):
        dth = rng.uniform(-0.5, 0.5)
        dq = -np.sign(dth) * rng.uniform(abs(dth) * 1.5, 2 * math.pi)
        l, I0, m0 = rng.uniform(0.2, 1.0), rng.uniform(0.5, 5.0), rng.uniform(10, 80)
        try:
            m1 = design.tail_mass(dth, dq, l, I0, m0)
        except DesignError:
            continue                                            # too short a tail for this sweep
        q0 = rng.uniform(-math.pi, math.pi)
        back = design.body_angle_change(q0, q0 + dq, m0=m0, I0=I0, m1=m1, I1=0.0, r=0.0, l=l)
        assert back == pytest.approx(dth, rel=1e-12)


@pytest.mark.parametrize("args, why", [
    ((0.0, -1.0, 0.5, 2.0, 40.0), "no rotation"),
    ((0.2, 1.0, 0.5, 2.0, 40.0), "same sense"),
    ((0.2, -0.1, 0.5, 2.0, 40.0), "must sweep more"),
    ((0.2, -math.pi, 0.01, 2.0, 40.0), "too short"),
])
def test_tail_mass_no_solution_says_why(args, why):
    with pytest.raises(DesignError, match=why):
        design.tail_mass(*args)


def test_speed_formulas_validate_inputs():
    with pytest.raises(DesignError, match="I1"):
        design.wheel_speed(10.0, 0.2, 2.0, 0.0)
    with pytest.raises(DesignError, match="duration"):
        design.tail_speed(10.0, -0.2, 2.0, 40.0, 0.5, 0.5)
    # tail_speed at r = 0 equals the wheel formula with I1 -> mu l^2 (same decoupled equation)
    mu = 40 * 0.5 / 40.5
    assert design.tail_speed(-7.0, 0.3, 2.0, 40.0, 0.5, 0.5) == pytest.approx(
        design.wheel_speed(7.0, 0.3, 2.0, mu * 0.25), rel=1e-14)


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
        ref = quad(lambda x: -p.M12(x) / p.M11(x), q0, q, epsabs=1e-13, epsrel=1e-12,
                   limit=200)[0]
        got = design.body_angle_change(q0, q, m0=m0, I0=I0, m1=m1, I1=I1, r=r, l=l)
        assert got == pytest.approx(ref, rel=1e-10, abs=1e-12)


# ---------------------------------------------------------------------- sizing
SIZE = dict(m0=40.0, I0=2.0, dtheta=10 * DEG, duration=0.2)


def test_size_tail_paper_design():
    res = design.size_appendage("tail", **SIZE, max_length=0.5, q_range=math.pi)
    assert res.feasible and not res.reasons
    best = res.best
    assert best.length == 0.5
    assert best.m1 == pytest.approx(design.tail_mass(10 * DEG, -math.pi, 0.5, 2.0, 40.0),
                                    rel=1e-14)
    assert best.torque == pytest.approx(34.906585, rel=1e-7)
    assert best.speed == pytest.approx(2 * math.pi / 0.2, rel=1e-12)       # 2 q_range / t
    assert best.speed == pytest.approx(design.tail_speed(best.torque, 0.2, 2.0, 40.0, best.m1,
                                                         0.5), rel=1e-12)
    assert best.power == pytest.approx(best.torque * best.speed, rel=1e-15)
    table = res.feasible_designs
    assert np.all(np.diff(table["m1"]) < 0)             # heavier when shorter
    assert np.all(table["m1"] >= best.m1 * (1 - 1e-12))  # the best is the lightest
    assert "0.4762 kg" in res.summary()


def test_size_tail_each_constraint_named():
    base = dict(**SIZE, max_length=0.5, q_range=math.pi)
    cases = [
        (dict(torque_limit=5.0), "torque limit 5 N m < required 34.91 N m (eq. 12)"),
        (dict(mass_budget=0.3), "m1 needed = 0.4762 kg"),
        (dict(speed_limit=20.0), "speed limit 20 rad/s < required 31.42 rad/s (eq. 15"),
        (dict(max_length=0.01), "too short"),
        (dict(q_range=0.1), "q_range = 0.1 rad <= |dtheta|"),
    ]
    for change, phrase in cases:
        res = design.size_appendage("tail", **{**base, **change})
        assert not res.feasible and res.best is None, change
        assert len(res.reasons) == 1, res.reasons
        assert phrase in res.reasons[0], res.reasons[0]
    # the speed-limit reason names the sweep that would meet it, and that sweep does
    res = design.size_appendage("tail", **{**base, "speed_limit": 20.0})
    assert "114.6 deg" in res.reasons[0]
    ok = design.size_appendage("tail", **{**base, "q_range": 20.0 * 0.2 / 2})
    assert ok.best.speed == pytest.approx(20.0, rel=1e-12)


def test_size_wheel_speed_limit_gives_lightest():
    res = design.size_appendage("wheel", **SIZE, max_length=0.25, speed_limit=30.0,
                                mass_budget=5.0)
    assert res.feasible
    best = res.best
    assert best.length == 0.25 and best.I1 == pytest.approx(best.m1 * 0.25 ** 2, rel=1e-14)
    # the speed limit is exactly met by eq. (13)
    assert design.wheel_speed(res.torque_signed, 0.2, 2.0, best.I1) == pytest.approx(30.0,
                                                                                     rel=1e-12)
    table = res.feasible_designs
    assert table["m1"].size > 0
    assert np.all(table["speed"] <= 30.0) and np.all(table["m1"] <= 5.0)
    assert np.all(table["m1"] >= best.m1 * (1 - 1e-12))
    # the paper's 2 kg, 0.25 m wheel needs 29.7 rad/s: feasible at 30 rad/s and heavier
    assert design.wheel_speed(34.906585, 0.2, 2.0, 2 * 0.25 ** 2) < 30.0 and best.m1 < 2.0


def test_size_wheel_each_constraint_named():
    base = dict(**SIZE, max_length=0.25, speed_limit=30.0)
    cases = [
        (dict(torque_limit=10.0), "torque limit 10 N m < required 34.91 N m"),
        (dict(mass_budget=1.0), "m1 needed = 1.977 kg"),
        (dict(speed_limit=1.5), "no wheel can meet it"),
    ]
    for change, phrase in cases:
        res = design.size_appendage("wheel", **{**base, **change})
        assert not res.feasible and res.best is None
        assert any(phrase in r for r in res.reasons), res.reasons
    with pytest.raises(DesignError, match="speed_limit or mass_budget"):
        design.size_appendage("wheel", **SIZE, max_length=0.25)
    with pytest.raises(DesignError, match="q_range"):
        design.size_appendage("tail", **SIZE, max_length=0.5)
    with pytest.raises(DesignError, match="dtheta"):
        design.size_appendage("tail", **{**SIZE, "dtheta": 0.0}, max_length=0.5, q_range=3.0)


# ---------------------------------------------------------------------- screening
def test_screen_r0_matches_closed_form():
    """At r = 0 (tail and wheel) and for a wheel at r > 0 the ideal-tracking maneuver is linear:
    q - q0 = -(M11/M22)(theta - theta0) and tau = -(I0 + mu r^2) thetaddot, so the peaks are
    |tau| = (I0 + mu r^2)|dtheta|/T^2 * 10/sqrt(3) and |qdot| = (M11/M22) 15/8 |dtheta|/T.
    The screening must reproduce them to round-off-level accuracy (1e-9)."""
    m0, I0, T = 40.0, 2.0, 0.3
    m1 = np.array([0.5, 2.0, 2.0, 1.2])
    I1 = np.array([0.0, 0.125, 0.125, 0.01])
    r = np.array([0.0, 0.0, 0.4, 0.0])
    l = np.array([0.5, 0.0, 0.0, 0.7])
    dth = np.array([10, -15, 20, -5]) * DEG
    res = design.screen_designs(m0=m0, I0=I0, m1=m1, I1=I1, r=r, l=l, dtheta=dth, duration=T)
    mu = m0 * m1 / (m0 + m1)
    M22 = I1 + mu * l ** 2
    M11 = I0 + I1 + mu * (l ** 2 + r ** 2)
    np.testing.assert_allclose(res.peak_torque,
                               (I0 + mu * r ** 2) * np.abs(dth) / T ** 2 * 10 / math.sqrt(3),
                               rtol=1e-9)
    np.testing.assert_allclose(res.peak_speed, M11 / M22 * 15 / 8 * np.abs(dth) / T, rtol=1e-9)
    np.testing.assert_allclose(res.sweep, -M11 / M22 * dth, rtol=1e-12)
    # power ~ |s'(u) s''(u)|, whose maximum is found numerically here
    ssp = minimize_scalar(lambda u: -30 * u ** 2 * (1 - u) ** 2 * 60 * u * (1 - u) * (1 - 2 * u),
                          bounds=(0, 0.5), method="bounded", options={"xatol": 1e-12})
    np.testing.assert_allclose(res.peak_power, (I0 + mu * r ** 2) * M11 / M22 * dth ** 2
                               / T ** 3 * -ssp.fun, rtol=1e-9)
    assert not res.singular.any() and res.resolved.all()


def _reference_designs():
    """12 seeded designs: 4 tails at r = 0, 4 tails at r > 0 (one hinged beyond its CoM, l < r),
    4 wheels at r > 0; random maneuvers, flipped in sense where the first draw is singular."""
    rng = np.random.default_rng(20240611)
    tails = design.random_designs(40, seed=11, appendage="tail")
    wheels = design.random_designs(4, seed=12, appendage="wheel")
    row = lambda d, i: {k: float(v[i]) for k, v in d.items()}    # noqa: E731
    rows = [dict(row(tails, i), r=0.0) for i in range(4)]
    offset = [i for i in range(4, 40) if tails["r"][i] > 0.05]
    rows += [row(tails, i) for i in [i for i in offset if tails["l"][i] < tails["r"][i]][:1]]
    rows += [row(tails, i) for i in [i for i in offset if tails["l"][i] >= tails["r"][i]][:3]]
    rows += [row(wheels, i) for i in range(4)]
    dth = rng.uniform(5, 25, len(rows)) * DEG * rng.choice([-1.0, 1.0], len(rows))
    T = rng.uniform(0.15, 0.4, len(rows))
    cols = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    singular = design.screen_designs(**cols, dtheta=dth, duration=T).singular
    return rows, np.where(singular, -dth, dth), T


def test_screen_against_scipy_reference():
    """screen_designs vs an independent integration of eq. (2) under the inverse-dynamics torque
    (module docstring of _reference_maneuver), 12 seeded designs, tolerance 0.1 % (the
    requirement). The observed agreement is ~1e-8 and is printed with -s."""
    rows, dth, T = _reference_designs()
    cols = {k: np.array([row[k] for row in rows]) for k in rows[0]}
    res = design.screen_designs(**cols, dtheta=dth, duration=T)
    assert not res.singular.any()
    assert (cols["r"] == 0).sum() >= 4 and (cols["l"] == 0).sum() >= 4
    assert ((cols["r"] > cols["l"]) & (cols["l"] > 0)).any()       # a tail hinged beyond its CoM
    worst = 0.0
    for i, row in enumerate(rows):
        ref = _reference_maneuver(_params(row), dth[i], T[i])
        assert ref["theta_end"] == pytest.approx(dth[i], rel=1e-7)    # the reference tracked
        for key in ("peak_torque", "peak_speed", "peak_power", "sweep"):
            got = float(getattr(res, key)[i])
            err = abs(got / ref[key] - 1.0)
            worst = max(worst, err)
            assert err < 1e-3, (i, key, got, ref[key])
    print(f"\nscreen_designs vs scipy DOP853 reference: worst relative error {worst:.2e}")


def test_screen_singularity_and_reach():
    """A tail hinged beyond its CoM (l < r) has M12(q_s) = 0 at cos q_s = -M22/(mu r l); nose-down
    from q0 = pi/2 drives q toward q_s, where theta(q) has an extremum. The reachable rotation is
    the quadrature of M12/M11 from q0 to q_s; beyond it the design is flagged singular."""
    kw = dict(m0=40.0, I0=2.0, m1=2.0, I1=0.0, r=0.5, l=0.2)
    p = TemplateParams.tail(**kw)
    q_s = p.singular_hinge_angles()[1]
    reach = quad(lambda q: p.M12(q) / p.M11(q), math.pi / 2, q_s, epsabs=1e-15, epsrel=1e-13)[0]
    res = design.screen_designs(**kw, dtheta=-np.array([0.9, 0.999, 1.001]) * reach, duration=0.2)
    np.testing.assert_allclose(res.reach, reach, rtol=1e-10)
    assert list(res.singular) == [False, False, True]
    assert np.isnan(res.peak_torque[2]) and np.isfinite(res.peak_torque[:2]).all()
    assert res.m12_min[1] < 0.05 and res.resolved[:2].all()
    # nose-up moves q the other way, toward -q_s (through q = 0): its own reach
    reach_up = quad(lambda q: -p.M12(q) / p.M11(q), math.pi / 2, -q_s, epsabs=1e-15,
                    epsrel=1e-13)[0]
    up = design.screen_designs(**kw, dtheta=np.array([0.99, 1.01]) * reach_up, duration=0.2)
    np.testing.assert_allclose(up.reach, reach_up, rtol=1e-10)
    assert list(up.singular) == [False, True] and (up.sweep[0] < 0)


def test_screen_near_singular_refines_and_matches_reference():
    """A design passing close to M12 = 0 has sharp peaks: the grid is refined (grid > n_steps)
    and the peaks still agree with the scipy reference (0.1 %)."""
    kw = dict(m0=40.0, I0=2.0, m1=2.0, I1=0.0, r=0.5, l=0.2)
    p = TemplateParams.tail(**kw)
    q_s = p.singular_hinge_angles()[1]
    reach = quad(lambda q: p.M12(q) / p.M11(q), math.pi / 2, q_s, epsabs=1e-15, epsrel=1e-13)[0]
    dth, T = -0.9999 * reach, 0.2
    res = design.screen_designs(**kw, dtheta=dth, duration=T, n_steps=200)
    assert res.grid > 200 and res.resolved
    ref = _reference_maneuver(p, dth, T)
    for key in ("peak_torque", "peak_speed", "peak_power", "sweep"):
        assert float(getattr(res, key)) == pytest.approx(ref[key], rel=1e-3), key


def test_screen_broadcast_validation_and_rest():
    res = design.screen_designs(m0=40.0, I0=2.0, m1=np.array([[0.5], [1.0]]), I1=0.0, r=0.4,
                                l=np.array([0.3, 0.5, 0.7]), dtheta=10 * DEG, duration=0.2)
    assert res.peak_torque.shape == (2, 3) and res.singular.shape == (2, 3)
    rest = design.screen_designs(m0=40.0, I0=2.0, m1=0.5, I1=0.0, r=0.4, l=0.5, dtheta=0.0,
                                 duration=0.2)
    assert rest.peak_torque == 0 and rest.sweep == 0 and rest.resolved
    with pytest.raises(DesignError, match=r"m1\[1\] = -1"):
        design.screen_designs(m0=40.0, I0=2.0, m1=np.array([0.5, -1.0]), I1=0.0, r=0.4, l=0.5,
                              dtheta=0.1, duration=0.2)
    with pytest.raises(DesignError, match="no inertia about its hinge"):
        design.screen_designs(m0=40.0, I0=2.0, m1=0.5, I1=0.0, r=0.4, l=0.0, dtheta=0.1,
                              duration=0.2)


def test_random_designs_reproducible_and_in_range():
    a = design.random_designs(500, seed=3, appendage="tail")
    b = design.random_designs(500, seed=3, appendage="tail")
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    assert not np.array_equal(a["m1"], design.random_designs(500, seed=4)["m1"])
    assert (a["l"] >= 0.1).all() and (a["l"] <= 1.0).all() and (a["r"] <= 0.6).all()
    assert (a["I1"] <= a["m1"] * a["l"] ** 2 / 3 + 1e-15).all()
    w = design.random_designs(300, seed=3, appendage="wheel")
    assert (w["l"] == 0).all()
    np.testing.assert_allclose(w["I1"], w["m1"] * w["rho"] ** 2, rtol=1e-15)
    mixed = design.random_designs(101, seed=5, appendage="mixed")
    assert mixed["m0"].size == 101 and (mixed["l"] == 0).sum() == 51
    res = design.screen_designs(**mixed, dtheta=10 * DEG, duration=0.2)
    ok = ~res.singular
    assert ok.sum() > 80 and np.isfinite(res.peak_power[ok]).all()
    with pytest.raises(DesignError, match="appendage"):
        design.random_designs(5, appendage="fin")


def test_screen_picks_the_highest_of_close_lobes():
    """A light tail hinged behind the CoM that swings through about 10 turns: |tau| has a lobe per
    turn and the two highest differ by only 0.03 %, less than the sampling error of the grid.
    The screening must refine the close second lobe as well and keep the higher one, so it is held
    to 1e-6 here: far below the 2.8e-4 error of picking the wrong lobe, and well above the
    ~1e-9 accuracy of the scipy reference."""
    d = design.random_designs(2000, seed=1, appendage="tail")
    row = {k: float(v[1069]) for k, v in d.items()}
    dth, T = -30 * DEG, 0.2
    res = design.screen_designs(**row, dtheta=dth, duration=T)
    ref = _reference_maneuver(_params(row), dth, T)
    assert abs(res.sweep) > 16 * math.pi
    for key in ("peak_torque", "peak_speed", "peak_power", "sweep"):
        assert float(getattr(res, key)) == pytest.approx(ref[key], rel=1e-6), key

"""Tests of drake_tail.analysis.screening: the vectorized ideal-tracking screening against closed
forms, an independent scipy integration of eq. (2) and closed-loop simulate() runs. Seeded;
tolerances stated where used. ``pytest -s`` prints the measured numbers.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import minimize_scalar

from drake_tail.analysis.screening import screen_designs
from drake_tail.drake.maneuver import simulate
from drake_tail.model import closed_forms, dynamics
from drake_tail.model.formulas import DesignError
from drake_tail.model.params import TemplateParams
from drake_tail.model.sampling import random_designs

DEG = math.pi / 180.0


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
            res = minimize_scalar(lambda t, k=k: -signals(t)[k], bounds=(ts[i - 1], ts[i + 1]),
                                  method="bounded", options={"xatol": 1e-13 * T})
            best = max(best, -res.fun, y[i])
        peaks.append(best)
    theta_end = sol.y[0, -1]
    return dict(peak_torque=peaks[0], peak_speed=peaks[1], peak_power=peaks[2],
                sweep=sol.y[1, -1] - q0, theta_end=theta_end)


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
    res = screen_designs(m0=m0, I0=I0, m1=m1, I1=I1, r=r, l=l, dtheta=dth, duration=T)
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
    tails = random_designs(40, seed=11, appendage="tail")
    wheels = random_designs(4, seed=12, appendage="wheel")
    row = lambda d, i: {k: float(v[i]) for k, v in d.items()}    # noqa: E731
    rows = [dict(row(tails, i), r=0.0) for i in range(4)]
    offset = [i for i in range(4, 40) if tails["r"][i] > 0.05]
    rows += [row(tails, i) for i in [i for i in offset if tails["l"][i] < tails["r"][i]][:1]]
    rows += [row(tails, i) for i in [i for i in offset if tails["l"][i] >= tails["r"][i]][:3]]
    rows += [row(wheels, i) for i in range(4)]
    dth = rng.uniform(5, 25, len(rows)) * DEG * rng.choice([-1.0, 1.0], len(rows))
    T = rng.uniform(0.15, 0.4, len(rows))
    cols = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    singular = screen_designs(**cols, dtheta=dth, duration=T).singular
    return rows, np.where(singular, -dth, dth), T


def test_screen_against_scipy_reference():
    """screen_designs vs an independent integration of eq. (2) under the inverse-dynamics torque
    (module docstring of _reference_maneuver), 12 seeded designs, tolerance 0.1 % (the
    requirement). The observed agreement is ~1e-8 and is printed with -s."""
    rows, dth, T = _reference_designs()
    cols = {k: np.array([row[k] for row in rows]) for k in rows[0]}
    res = screen_designs(**cols, dtheta=dth, duration=T)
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
    res = screen_designs(**kw, dtheta=-np.array([0.9, 0.999, 1.001]) * reach, duration=0.2)
    np.testing.assert_allclose(res.reach, reach, rtol=1e-10)
    assert list(res.singular) == [False, False, True]
    assert np.isnan(res.peak_torque[2]) and np.isfinite(res.peak_torque[:2]).all()
    assert res.m12_min[1] < 0.05 and res.resolved[:2].all()
    # nose-up moves q the other way, toward -q_s (through q = 0): its own reach
    reach_up = quad(lambda q: -p.M12(q) / p.M11(q), math.pi / 2, -q_s, epsabs=1e-15,
                    epsrel=1e-13)[0]
    up = screen_designs(**kw, dtheta=np.array([0.99, 1.01]) * reach_up, duration=0.2)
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
    res = screen_designs(**kw, dtheta=dth, duration=T, n_steps=200)
    assert res.grid > 200 and res.resolved
    ref = _reference_maneuver(p, dth, T)
    for key in ("peak_torque", "peak_speed", "peak_power", "sweep"):
        assert float(getattr(res, key)) == pytest.approx(ref[key], rel=1e-3), key


def test_screen_broadcast_validation_and_rest():
    res = screen_designs(m0=40.0, I0=2.0, m1=np.array([[0.5], [1.0]]), I1=0.0, r=0.4,
                                l=np.array([0.3, 0.5, 0.7]), dtheta=10 * DEG, duration=0.2)
    assert res.peak_torque.shape == (2, 3) and res.singular.shape == (2, 3)
    rest = screen_designs(m0=40.0, I0=2.0, m1=0.5, I1=0.0, r=0.4, l=0.5, dtheta=0.0,
                                 duration=0.2)
    assert rest.peak_torque == 0 and rest.sweep == 0 and rest.resolved
    with pytest.raises(DesignError, match=r"m1\[1\] = -1"):
        screen_designs(m0=40.0, I0=2.0, m1=np.array([0.5, -1.0]), I1=0.0, r=0.4, l=0.5,
                              dtheta=0.1, duration=0.2)
    with pytest.raises(DesignError, match="no inertia about its hinge"):
        screen_designs(m0=40.0, I0=2.0, m1=0.5, I1=0.0, r=0.4, l=0.0, dtheta=0.1,
                              duration=0.2)


def test_screen_picks_the_highest_of_close_lobes():
    """A light tail hinged behind the CoM that swings through about 10 turns: |tau| has a lobe per
    turn and the two highest differ by only 0.03 %, less than the sampling error of the grid.
    The screening must refine the close second lobe as well and keep the higher one, so it is held
    to 1e-6 here: far below the 2.8e-4 error of picking the wrong lobe, and well above the
    ~1e-9 accuracy of the scipy reference."""
    d = random_designs(2000, seed=1, appendage="tail")
    row = {k: float(v[1069]) for k, v in d.items()}
    dth, T = -30 * DEG, 0.2
    res = screen_designs(**row, dtheta=dth, duration=T)
    ref = _reference_maneuver(_params(row), dth, T)
    assert abs(res.sweep) > 16 * math.pi
    for key in ("peak_torque", "peak_speed", "peak_power", "sweep"):
        assert float(getattr(res, key)) == pytest.approx(ref[key], rel=1e-6), key


# ------------------------------------------------------------------------ screening vs simulate
def _screened_random_designs():
    """3 tails and 3 wheels from random_designs (bodies, hinge offsets, inertias all random),
    random maneuvers; the singular / unresolved ones (screen_designs flags them) skipped."""
    rng = np.random.default_rng(606)
    chosen = []
    for appendage, seed in (("tail", 61), ("wheel", 62)):
        d = random_designs(12, seed=seed, appendage=appendage)
        dth = rng.uniform(5, 20, 12) * DEG * rng.choice([-1.0, 1.0], 12)
        T = rng.uniform(0.15, 0.35, 12)
        res = screen_designs(**d, dtheta=dth, duration=T)
        ok = [i for i in range(12) if not res.singular[i] and res.resolved[i]][:3]
        assert len(ok) == 3
        for i in ok:
            params = TemplateParams(appendage=appendage, **{k: float(v[i]) for k, v in d.items()})
            chosen.append((params, float(dth[i]), float(T[i]),
                           {k: float(getattr(res, k)[i]) for k in ("peak_torque", "peak_speed",
                                                                   "peak_power", "sweep")}))
    return chosen


def test_screening_matches_simulate():
    """screen_designs (ideal tracking, exact peaks) vs simulate() (Drake, body-angle control,
    logged every T/2000): peak torque, peak speed, peak power and sweep within 0.5 % (the
    requirement; measured worst ~1e-5, printed with -s). The screening's end point also
    satisfies eq. (8) of closed_forms.body_angle_zero_momentum (1e-10 rad)."""
    worst = 0.0
    for params, dth, T, screened in _screened_random_designs():
        s = simulate(params=params, controller="body-angle", dtheta=dth, duration=T,
                     settle_time=0.0, log_period=T / 2000).summary()
        assert not s["singular"]
        assert s["body_rotation"] == pytest.approx(dth, rel=1e-8)
        for key, sim_key in (("peak_torque", "peak_torque"), ("peak_speed", "peak_hinge_rate"),
                             ("peak_power", "peak_power"), ("sweep", "hinge_sweep")):
            err = abs(s[sim_key] / screened[key] - 1.0)
            worst = max(worst, err)
            assert err < 5e-3, (params, key, s[sim_key], screened[key])
        q0 = math.pi / 2
        assert closed_forms.body_angle_zero_momentum(params, q0 + screened["sweep"], q0) \
            == pytest.approx(dth, abs=1e-10)
    print(f"\nscreen_designs vs simulate(): worst relative difference {worst:.2e}")

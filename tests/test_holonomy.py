"""Tests of drake_tail.symbolic.holonomy: symbolic derivation (eqs. 1-6), classification (III.C-E), the URDF
mass matrix, the closed forms (8)-(11), the drift (20)-(21) and path (in)dependence (III.D) on the
MultibodyPlant."""

import math

import numpy as np
import pytest

pydrake_symbolic = pytest.importorskip("pydrake.symbolic")
from scipy.integrate import solve_ivp  # noqa: E402

from drake_tail.model.params import TemplateParams, paper_tail, paper_wheel  # noqa: E402
from drake_tail.symbolic import holonomy as H  # noqa: E402

sym = pydrake_symbolic


def random_designs(seed, n):
    """``n`` seeded random tails (with some exact r = 0 / l = 0 geometries mixed in)."""
    rng = np.random.default_rng(seed)
    designs = []
    for i in range(n):
        r = 0.0 if i % 7 == 3 else rng.uniform(0.0, 1.5)
        l = 0.0 if i % 7 == 5 else rng.uniform(0.0, 1.5)
        I1 = rng.uniform(0.01, 1.0) if l == 0.0 else rng.uniform(0.0, 1.0)
        designs.append(TemplateParams.tail(m0=rng.uniform(1, 100), m1=rng.uniform(0.1, 20),
                                           I0=rng.uniform(0.05, 5), I1=I1, r=r, l=l))
    return designs


# ----------------------------------------------------------------------------- symbolic derivation
def test_derivation_proves_printed_formulas_exactly():
    # Each entry is (derived - printed).Expand().EqualTo(0): exact, no tolerance.
    checks = H.verify_derivation()
    assert checks == {name: True for name in ("effective_mass", "lagrangian_eq1", "eom_eq2",
                                              "momentum_eq3", "pfaffian_eq4", "integrability_eq6")}
    dv = H.derive()
    s = dv.symbols
    # The Lagrangian came from the kinematics and no longer contains theta (theta is cyclic).
    assert not dv.lagrangian.GetVariables().include(s.theta)
    # The same exact test rejects the paper's typos: eq. (2) as printed ("sin q qdot qdot^2") and
    # eq. (7) without the factor 2 mu.
    k = s.mu * s.r * s.l * sym.sin(s.q)
    typo = H.printed_eom(s)[0] + k * s.qdot ** 2 - k * s.qdot * s.qdot ** 2
    assert not (dv.eom[0] - typo).Expand().EqualTo(0.0)
    assert not (dv.integrability - s.h0 * s.r * s.l * sym.sin(s.q)).Expand().EqualTo(0.0)


def test_mass_matrix_of_derivation_matches_dynamics_module():
    # Cross-check with the numpy reduced model at a few points (float evaluation: 1e-13 relative).
    from drake_tail.model import dynamics
    dv = H.derive()
    s = dv.symbols
    for p in (paper_tail(), paper_wheel(), TemplateParams.tail(I1=0.3, r=0.7, l=0.2)):
        for q in (-2.0, 0.3, 4.0):
            env = {s.mu: p.mu, s.I0: p.I0, s.I1: p.I1, s.r: p.r, s.l: p.l, s.q: q}
            M = sym.Evaluate(dv.mass_matrix, env)
            np.testing.assert_allclose(M, dynamics.mass_matrix(p, q), rtol=1e-13, atol=1e-15)


def test_condition_is_2_mu_h0_r_l_sin_q_symbolic_and_numeric():
    dv = H.derive()
    s = dv.symbols
    expected = 2 * s.mu * s.h0 * s.r * s.l * sym.sin(s.q)
    # Symbolic parameters: exact identity.
    assert (H.integrability_condition() - expected).Expand().EqualTo(0.0)
    # Numeric parameters: the substituted condition equals the substituted 2 mu h0 r l sin q
    # exactly (same symbolic substitution) and its coefficient is the float 2 mu h0 r l (1e-15).
    rng = np.random.default_rng(5)
    for p in random_designs(11, 8):
        h0 = float(rng.uniform(-3, 3))
        env = {s.mu: p.mu, s.h0: h0, s.r: p.r, s.l: p.l}
        cond = H.integrability_condition(p, h0)
        assert (cond - expected.Substitute(env)).Expand().EqualTo(0.0)
        assert cond.GetVariables().size() <= 1  # only q is left
        for q in (0.4, 2.2):
            value = cond.Evaluate({s.q: q})
            assert value == pytest.approx(2 * p.mu * h0 * p.r * p.l * math.sin(q),
                                          rel=1e-14, abs=1e-300)
    # h0 left symbolic, design numeric.
    cond = H.integrability_condition(paper_tail(), None)
    assert cond.GetVariables().include(s.h0)
    assert (cond - expected.Substitute({s.mu: paper_tail().mu, s.r: 0.4, s.l: 0.5})
            ).Expand().EqualTo(0.0)


# The paper's III.C table (and III.E): (design, h0) -> (holonomic, time_invariant, closed form).
TABLE = [
    ("tail, h0 = 0", paper_tail(), 0.0, True, True, "eq. (8)", "zero_momentum"),
    ("wheel, h0 = 0", paper_wheel(), 0.0, True, True, "eq. (8)", "zero_momentum"),
    ("tail at CoM, h0 = 0", paper_tail(r=0.0), 0.0, True, True, "eq. (8)", "zero_momentum"),
    ("heavy tail, h0 = 0", TemplateParams.tail(m1=5, l=1.2, I1=0.2, r=0.9), 0.0, True, True,
     "eq. (8)", "zero_momentum"),
    ("tail at CoM, h0 != 0", paper_tail(r=0.0), 1.3, True, False, "eq. (9)", "hinge_at_body_com"),
    ("wheel off CoM, h0 != 0", paper_wheel(), -0.7, True, False, "eq. (10)", "com_on_hinge"),
    ("wheel at CoM, h0 != 0", paper_wheel(r=0.0), 2.0, True, False, "eq. (11)", "both_at_com"),
    ("tail off CoM, h0 != 0", paper_tail(), 1.3, False, None, None, "nonholonomic"),
    ("tail off CoM, h0 < 0", paper_tail(), -0.01, False, None, None, "nonholonomic"),
    # 2 mu h0 r l underflows to 0.0 in floats; the factor-wise exact test still says nonzero.
    ("tiny h0 and r", TemplateParams.tail(r=1e-200), 1e-200, False, None, None, "nonholonomic"),
]


@pytest.mark.parametrize("name, params, h0, holonomic, time_invariant, closed_form, case", TABLE,
                         ids=[row[0] for row in TABLE])
def test_classification_matches_paper_table(name, params, h0, holonomic, time_invariant,
                                            closed_form, case):
    cls = H.classify(params, h0)
    assert cls.holonomic is holonomic
    assert cls.time_invariant is time_invariant
    assert cls.closed_form == closed_form
    assert cls.case == case
    assert "sin(q)" in cls.condition
    assert (cls.condition_value == "0") == holonomic
    if not holonomic:
        assert "nonholonomic" in cls.reason and "path" in cls.reason
    elif time_invariant:
        assert "h0 = 0" in cls.reason and "scleronomic" in cls.reason
    else:
        assert "rheonomic" in cls.reason and closed_form in cls.reason


def test_is_identically_zero():
    q, a = sym.Variable("q"), sym.Variable("a")
    assert H.is_identically_zero(a * sym.sin(q), {a: 0.0})
    assert not H.is_identically_zero(a * sym.sin(q), {a: 1e-300})
    assert H.is_identically_zero(sym.sin(q) - sym.sin(q) + 0 * a)
    assert not H.is_identically_zero(sym.sin(q) ** 2 + a, {a: -1.0})


# ----------------------------------------------------------------------- mass matrix from the URDF
def test_urdf_mass_matrix_matches_lagrangian():
    # Sampled check (Drake cannot prove trig identities, and the planar joint's axis rotation
    # carries 6e-17 residues of cos(pi/2)): max relative difference over seeded random points.
    # Measured ~4e-16; 1e-12 leaves room for rounding in large expressions yet catches any wrong
    # term (a wrong sign or a missing mu r l cos q is a relative error > 1e-3).
    assert H.compare_urdf_mass_matrix(None, samples=25, seed=3) < 1e-12  # symbolic parameters
    for p in (paper_tail(), paper_wheel(), paper_wheel(r=0.0), *random_designs(4, 3)):
        assert H.compare_urdf_mass_matrix(p, samples=10, seed=1) < 1e-12
    # All (theta, q) at once: coefficients of the difference in the sin^2 + cos^2 = 1 normal form
    # (measured ~1e-16, the float residues above).
    assert H.urdf_mass_matrix_residual(paper_tail()) < 1e-12
    assert H.urdf_mass_matrix_residual(paper_wheel()) < 1e-12
    # The URDF matrix is theta-independent only after the Schur complement; it must differ from
    # another design's matrix (the comparison can fail).
    M, var = H.urdf_mass_matrix(paper_tail())
    other = TemplateParams.tail(r=0.41)
    from drake_tail.model import dynamics
    env = {var["theta"]: 0.7, var["q"]: 0.2, var["x"]: 0.0, var["z"]: 0.0}
    assert np.max(np.abs(sym.Evaluate(M, env) - dynamics.mass_matrix(other, 0.2))) > 1e-3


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
        sol = solve_ivp(lambda q, th: -p.M12(q) / p.M11(q), (q0, q1), [0.3], method="DOP853",
                        rtol=1e-12, atol=1e-14, t_eval=qs)
        assert sol.success
        closed = H.body_angle_zero_momentum(p, qs, q0=q0, theta0=0.3)
        assert np.max(np.abs(closed - sol.y[0])) < 1e-9
        # The printed principal-branch form is off by multiples of (A/C) pi once the sweep leaves
        # (-pi, pi) (and r l != 0); the unwrapped one is not.
        printed = H.body_angle_eq8_principal(p, qs, q0=q0, theta0=0.3)
        if p.r * p.l > 0 and np.any(np.abs(qs) > math.pi + 0.1):
            crossed += 1
            assert np.max(np.abs(printed - sol.y[0])) > 1e-3
    assert crossed >= 5
    # Inside (-pi, pi) both forms agree.
    p = paper_tail()
    qs = np.linspace(-3.1, 3.1, 25)
    np.testing.assert_allclose(H.body_angle_eq8_principal(p, qs, q0=0.2),
                               H.body_angle_zero_momentum(p, qs, q0=0.2), atol=1e-13)


def test_eq8_at_exact_multiples_of_pi_and_scalar_output():
    p = paper_tail()
    qs = np.array([-3 * math.pi, -math.pi, math.pi, 3 * math.pi, 4 * math.pi])
    sol = solve_ivp(lambda q, th: -p.M12(q) / p.M11(q), (0.0, 4 * math.pi), [0.0],
                    method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
    sol_neg = solve_ivp(lambda q, th: -p.M12(q) / p.M11(q), (0.0, -3 * math.pi), [0.0],
                        method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
    for q in qs:
        ref = sol.sol(q)[0] if q >= 0 else sol_neg.sol(q)[0]
        value = H.body_angle_zero_momentum(p, q)
        assert isinstance(value, float)
        assert value == pytest.approx(ref, abs=1e-9)


@pytest.mark.parametrize("params", [paper_tail(r=0.0), paper_wheel(), paper_wheel(r=0.0),
                                    TemplateParams.tail(l=0.0, I1=0.2)],
                         ids=["tail r=0", "wheel l=0", "wheel r=l=0", "tail l=0"])
def test_eq8_degenerates_to_linear_when_r_or_l_is_zero(params):
    A, B, C = H.eq8_coefficients(params)
    assert B == pytest.approx(C, rel=1e-15)
    qs = np.linspace(-9.0, 9.0, 19)
    ratio = params.M12(0.0) / params.M11(0.0)
    np.testing.assert_allclose(H.body_angle_zero_momentum(params, qs, q0=0.5, theta0=-0.2),
                               -0.2 - ratio * (qs - 0.5), atol=1e-13)
    # and it is eqs. (9)-(11) with h0 = 0.
    np.testing.assert_allclose(H.body_angle_rheonomic(params, qs, 0.0, 0.0, q0=0.5, theta0=-0.2),
                               -0.2 - ratio * (qs - 0.5), atol=1e-13)


def test_closed_form_dispatch():
    p = paper_tail()
    assert H.body_angle(p, 1.0, q0=0.2) == H.body_angle_zero_momentum(p, 1.0, q0=0.2)
    with pytest.raises(H.NonholonomicError):
        H.body_angle(p, 1.0, h0=0.5, t=1.0)
    with pytest.raises(H.NonholonomicError):
        H.body_angle_rheonomic(p, 1.0, 1.0, 0.5)
    with pytest.raises(ValueError, match="time"):
        H.body_angle(paper_wheel(), 1.0, h0=0.5)
    w = paper_wheel()
    assert H.body_angle(w, 1.0, h0=0.5, t=2.0) == pytest.approx(
        (0.5 * 2.0 - w.I1 * 1.0) / (w.I0 + w.I1 + w.mu * w.r ** 2), rel=1e-15)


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
    traj = H.via_hinge_trajectory(-0.5, 2.6, 1.1, T)
    ts = np.linspace(0.0, T, 9)
    res = H.drive_hinge(params, traj, h0=h0, theta0=0.2, sample_times=ts)
    assert res.q_error < 1e-8
    np.testing.assert_allclose(res.h, h0, atol=1e-9)  # Drake's momentum about the CoM
    closed = H.body_angle_rheonomic(params, res.q, res.t, h0, q0=-0.5, theta0=0.2)
    assert np.max(np.abs(res.theta - closed)) < 1e-9
    q_des = np.array([traj.value(t)[0, 0] for t in ts])
    assert np.max(np.abs(res.theta - H.body_angle(params, q_des, h0=h0, t=ts, q0=-0.5,
                                                  theta0=0.2))) < 1e-8


def test_eq8_matches_plant_sweep():
    # A 1.5-turn sweep on the plant with h0 = 0 lands on eq. (8) (tracking error ~1e-9).
    p = TemplateParams.tail(m1=3.0, l=0.6, I1=0.05, r=0.5)
    traj = H.quintic_hinge_trajectory(-1.0, -1.0 + 3 * math.pi, 1.0)
    ts = np.linspace(0, 1.0, 6)
    res = H.drive_hinge(p, traj, h0=0.0, theta0=0.1, sample_times=ts)
    closed = H.body_angle_zero_momentum(p, res.q, q0=-1.0, theta0=0.1)
    assert np.max(np.abs(res.theta - closed)) < 1e-8


@pytest.mark.parametrize("params, h0", [(paper_tail(), 0.3), (TemplateParams.tail(I1=0.05), 1.0),
                                        (paper_wheel(), 1.5)],
                         ids=["paper tail", "tail I1", "wheel"])
def test_drift_eq21_matches_plant_with_body_held(params, h0):
    # Body held at rest by the eq. (18) computed torque; the hinge must drift as eq. (21).
    # Tolerance 1e-6 rad over up to 6 rad of drift: RK5 at accuracy 1e-10 leaves ~3e-8 (measured).
    assert H.drift_is_monotone(params)
    ts = np.linspace(0.0, 1.0, 11)
    res = H.hold_body(params, h0=h0, duration=1.0, q0=0.2, theta0=0.1, sample_times=ts)
    np.testing.assert_allclose(res.theta, 0.1, atol=1e-9)
    np.testing.assert_allclose(res.thetadot, 0.0, atol=1e-9)
    assert np.max(np.abs(res.q - H.drift_hinge_angle(params, ts, h0, q0=0.2))) < 1e-6
    np.testing.assert_allclose(res.qdot, H.drift_rate(params, res.q, h0), rtol=1e-7)


def test_drift_non_monotone_case_on_plant_and_beyond_singularity():
    # I1 + mu l^2 < mu r l: M12 vanishes at cos q = -M22/(mu r l); the held-body drift reaches it in
    # finite time and stops there (NaN after).
    p = TemplateParams.tail(m1=2.0, l=0.3, r=0.8, I1=0.0)
    h0, q0 = 0.5, 0.2
    assert not H.drift_is_monotone(p)
    lo, hi = H.drift_interval(p, q0)
    assert hi == pytest.approx(p.singular_hinge_angles()[1], rel=1e-15) and lo == -hi
    t_s = H.drift_singular_time(p, h0, q0)
    assert 0 < t_s < math.inf
    assert H.drift_hinge_angle(p, t_s, h0, q0=q0) == pytest.approx(hi, abs=1e-9)
    assert math.isnan(H.drift_hinge_angle(p, 1.01 * t_s, h0, q0=q0))
    assert abs(H.drift_rate(p, hi, h0)) > 1e12
    # Eq. (21) residual on the solvable part.
    ts = np.linspace(-0.9 * t_s, 0.99 * t_s, 15)
    qs = H.drift_hinge_angle(p, ts, h0, q0=q0)
    f = lambda q: p.M22 * q + p.mu * p.r * p.l * np.sin(q)  # noqa: E731
    np.testing.assert_allclose(f(qs), f(q0) + h0 * ts, atol=1e-12)
    assert np.all(np.diff(qs) > 0)
    # Starting where M12 < 0 the drift runs the other way (qdot = h0/M12 < 0).
    assert H.drift_hinge_angle(p, 0.05, h0, q0=3.0) < 3.0
    with pytest.raises(ValueError):
        H.drift_interval(p, hi)
    # On the plant up to 80 % of the singular time (D* grows as M12 -> 0; tolerance 1e-6 as above).
    ts = np.linspace(0.0, 0.8 * t_s, 5)
    res = H.hold_body(p, h0=h0, duration=ts[-1], q0=q0, sample_times=ts)
    assert np.max(np.abs(res.q - H.drift_hinge_angle(p, ts, h0, q0=q0))) < 1e-6


def test_drift_monotone_root_finding_long_times():
    p = paper_tail()
    ts = np.array([-30.0, -1.0, 0.0, 2.5, 40.0])
    qs = H.drift_hinge_angle(p, ts, 0.8, q0=-0.4)
    f = lambda q: p.M22 * q + p.mu * p.r * p.l * np.sin(q)  # noqa: E731
    np.testing.assert_allclose(f(qs), f(-0.4) + 0.8 * ts, atol=1e-11)
    assert H.drift_singular_time(p, 0.8, -0.4) == math.inf
    # r = 0: linear drift.
    w = paper_wheel(r=0.0)
    assert H.drift_hinge_angle(w, 2.0, 0.5, q0=0.1) == pytest.approx(0.1 + 0.5 * 2.0 / w.I1)


# ------------------------------------------------------------------------- path dependence (III.D)
def _two_histories(params, h0, qa=-0.6, qb=0.8, via=2.5, T=1.0):
    straight = H.drive_hinge(params, H.quintic_hinge_trajectory(qa, qb, T), h0=h0, theta0=0.1)
    detour = H.drive_hinge(params, H.via_hinge_trajectory(qa, via, qb, T), h0=h0, theta0=0.1)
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
    expected = H.body_angle(params, 0.8, h0=h0, t=1.0, q0=-0.6, theta0=0.1)
    assert straight.theta_final == pytest.approx(expected, abs=1e-8)


# ------------------------------------------------------------------------------------------ report
def test_holonomy_report_fields():
    p = paper_tail()
    rep = H.holonomy_report(p, 0.0, q_from=math.pi / 2, q_to=-math.pi / 2)
    assert rep["holonomic"] is True and rep["time_invariant"] is True
    assert rep["body_rotation"] == pytest.approx(
        H.body_angle_zero_momentum(p, -math.pi / 2, q0=math.pi / 2), rel=1e-15)
    assert rep["parameters"]["mu"] == pytest.approx(p.mu) and rep["parameters"]["h0"] == 0.0
    rep = H.holonomy_report(p, 1.0, q_from=0.0, q_to=1.0)
    assert rep["holonomic"] is False and rep["time_invariant"] is None
    assert rep["body_rotation"] is None and "path" in rep["body_rotation_note"]
    rep = H.holonomy_report(paper_wheel(), 1.0, q_from=0.0, q_to=1.0)
    assert rep["time_invariant"] is False and rep["body_rotation"] is None
    assert "elapsed time" in rep["body_rotation_note"]
    # shape part + drift rate * dt is eq. (10).
    dt = 0.37
    assert rep["body_rotation_shape_part"] + rep["body_drift_rate"] * dt == pytest.approx(
        H.body_angle_rheonomic(paper_wheel(), 1.0, dt, 1.0), rel=1e-14)
    assert "body_rotation" not in H.holonomy_report(p, 0.0)
    with pytest.raises(ValueError):
        H.holonomy_report(p, 0.0, q_from=1.0)

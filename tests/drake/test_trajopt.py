"""drake_tail.drake.trajopt: trajectory optimization under actuator limits.

Independent truths: the double integrator at r = 0 (I0 thetaddot = -tau: bang-bang minimum time
T = 2 sqrt(I0 dtheta / tau_max), minimum energy 12 I0^2 dtheta^2 / T^3 with a linear torque, the
quintic's 120/7 I0^2 dtheta^2 / T^3), the phase-plane minimum time of the one-dof Routhian
reduction at h0 = 0 for r != 0 (computed here with scipy from M11, M12, M22 only), the holonomic
reach of a hinge range (eq. 8 integrated with scipy), momentum conservation (eq. 20), and the URDF
MultibodyPlant in closed loop. Few knots keep the file fast (about 20 s on 2 cores).
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from drake_tail.drake.trajopt import hinge_range_reach, optimize_maneuver, template_system
from drake_tail.model import dynamics
from drake_tail.model.limits import ActuatorLimits, OptimalControlError
from drake_tail.model.paper_plans import (
    bang_bang_min_duration,
    quintic_ideal_tracking,
    quintic_min_duration,
)
from drake_tail.model.params import paper_tail, paper_wheel

DTHETA = math.radians(10.0)
Q0 = math.pi / 2
FAST = dict(num_knots=31, refine_knots=None)


def _eq8(p, q0, q):
    """Body rotation from q0 to q at h0 = 0 (eq. 8), by scipy quadrature."""
    return quad(lambda s: -p.M12(s) / p.M11(s), q0, q, epsabs=1e-13, epsrel=1e-12)[0]


def _phase_plane_min_time(p, dtheta, q0, tau_max):
    """Minimum time of the h0 = 0 maneuver: on the holonomic path the system is one-dof,
    D(q) qddot + D'(q) qdot^2 / 2 = tau with D = M22 - M12^2 / M11, i.e. d(D qdot^2 / 2)/dq = tau:
    full torque to the midpoint in q, full reverse torque after it, so
    T = sum over both halves of integral sqrt(D / (2 tau_max |q - q_end|)) dq."""
    q_f = brentq(lambda q: _eq8(p, q0, q) - dtheta, q0 - 2 * math.pi, q0)
    q_m = 0.5 * (q0 + q_f)

    def D(q):
        return p.M22 - p.M12(q) ** 2 / p.M11(q)

    def half(a, b):  # integral from a (at rest) to b, substituting q = a + (b - a) s^2
        L = b - a
        return quad(lambda s: math.sqrt(D(a + L * s * s) / (2 * tau_max * abs(L))) * 2 * abs(L),
                    0.0, 1.0, epsabs=1e-13, epsrel=1e-12)[0]

    return half(q0, q_m) + half(q_f, q_m), q_f


# ------------------------------------------------------------------------------- the model
def test_template_system_matches_reduced_model_and_converts_to_autodiff(rng):
    p = paper_tail(0.4)
    system = template_system(p)
    context = system.CreateDefaultContext()
    for _ in range(5):
        x = rng.uniform(-3, 3, 4)
        tau = rng.uniform(-10, 10)
        context.SetContinuousState(x)
        system.get_input_port(0).FixValue(context, [tau])
        xdot = system.EvalTimeDerivatives(context).CopyToVector()
        thetaddot, qddot = dynamics.accelerations(p, x[1], x[2], x[3], tau)
        np.testing.assert_allclose(xdot, [x[2], x[3], thetaddot, qddot], rtol=1e-12, atol=1e-12)
    assert system.ToAutoDiffXd() is not None


# ------------------------------------------------------------------------------- min time
def test_min_time_wheel_at_r0_is_the_bang_bang_optimum():
    """At r = 0, I0 thetaddot = -tau exactly: T* = 2 sqrt(I0 dtheta / tau_max), torque -tau_max
    then +tau_max. Measured error 7e-4 at 31 knots (it falls as 1/knots^2); tolerance 1 %."""
    p, tau_max = paper_wheel(0.0), 5.0
    opt = optimize_maneuver(p, dtheta=DTHETA, q0=Q0, limits=ActuatorLimits(torque_limit=tau_max),
                            **FAST)
    assert opt.feasible, opt.reason
    T_star = 2 * math.sqrt(p.I0 * DTHETA / tau_max)
    assert opt.duration == pytest.approx(T_star, rel=1e-2)
    assert opt.duration >= T_star * (1 - 1e-6)  # the discrete plan cannot beat the optimum
    first, last = opt.tau[: len(opt.tau) // 2 - 1], opt.tau[len(opt.tau) // 2 + 2:]
    np.testing.assert_allclose(first, -tau_max, rtol=1e-5)
    np.testing.assert_allclose(last, tau_max, rtol=1e-5)
    assert opt.active_limits == ["torque"]
    assert opt.theta[-1] == pytest.approx(DTHETA, abs=1e-12)
    assert abs(opt.thetadot[-1]) < 1e-12 and abs(opt.final_hinge_rate) < 1e-9
    assert opt.solver in ("SNOPT", "Ipopt") and opt.status == "kSolutionFound"


def test_min_time_tail_at_r04_matches_phase_plane_solution():
    """r != 0: the one-dof phase-plane optimum (computed here independently). Measured 6e-5 with
    the 31 -> 41 knot refinement; tolerance 0.2 %. The final hinge angle is the holonomic one."""
    p, tau_max = paper_tail(0.4), 5.0
    T_star, q_f = _phase_plane_min_time(p, DTHETA, Q0, tau_max)
    opt = optimize_maneuver(p, dtheta=DTHETA, q0=Q0, limits=ActuatorLimits(torque_limit=tau_max),
                            num_knots=31, refine_knots=41)
    assert opt.feasible and opt.num_knots == 41
    assert opt.duration == pytest.approx(T_star, rel=2e-3)
    assert opt.q[-1] == pytest.approx(q_f, abs=1e-4)
    assert abs(opt.final_hinge_rate) < 1e-4  # h0 = 0: the hinge ends at rest (eq. 20)
    assert opt.momentum_error < 1e-5 and not opt.warnings
    # 19 % faster than the paper's r = 0 bang-bang estimate (the hinge force helps, VI.A.b).
    assert opt.duration < 0.85 * bang_bang_min_duration(p, dtheta=DTHETA,
                                                        limits=ActuatorLimits(torque_limit=5.0))


@pytest.mark.parametrize("design, limits", [
    (paper_wheel(0.0), ActuatorLimits(torque_limit=5.0)),
    (paper_wheel(0.0), ActuatorLimits(torque_limit=5.0, speed_limit=9.0)),
    (paper_wheel(0.4), ActuatorLimits(torque_limit=5.0, speed_limit=9.0)),
    (paper_tail(0.4), ActuatorLimits(torque_limit=3.0)),
    (paper_tail(0.4), ActuatorLimits(hinge_stall_torque=8.0, hinge_free_speed=15.0)),
])
def test_min_time_never_exceeds_the_papers_plans(design, limits):
    """The quintic (ideal tracking) at its shortest admissible duration is a feasible plan, so
    the optimum is not longer (margin 1e-6); at r = 0 the bang-bang of eq. (12) (its duration
    raised until the speed limit holds) is feasible too, so the optimum is not longer either
    (margin 2e-3: the discretization error at 31 knots)."""
    opt = optimize_maneuver(design, dtheta=DTHETA, q0=Q0, limits=limits, **FAST)
    assert opt.feasible, opt.reason
    t_quintic = quintic_min_duration(design, dtheta=DTHETA, q0=Q0, limits=limits)
    assert opt.duration <= t_quintic * (1 + 1e-6)
    if design.r == 0.0:
        t_bang = bang_bang_min_duration(design, dtheta=DTHETA, limits=limits, q0=Q0)
        assert opt.duration <= t_bang * (1 + 2e-3)


# ------------------------------------------------------------------------------- min energy
def test_min_energy_wheel_at_r0_closed_form_and_below_quintic():
    """Rest-to-rest double integrator: minimum integral tau^2 = 12 I0^2 dtheta^2 / T^3 (linear
    torque), the quintic needs 120/7 I0^2 dtheta^2 / T^3. Energy tolerances 1e-4 (measured
    4e-6 for the optimum)."""
    p, T = paper_wheel(0.0), 0.2
    opt = optimize_maneuver(p, objective="min-energy", dtheta=DTHETA, duration=T, q0=Q0, **FAST)
    assert opt.feasible and opt.duration == pytest.approx(T, rel=1e-12)
    assert opt.energy == pytest.approx(12 * p.I0 ** 2 * DTHETA ** 2 / T ** 3, rel=1e-4)
    # The optimal torque is linear, -I0 thetaddot = -(6 I0 dtheta / T^2) (1 - 2 t / T); the
    # discrete optimum bends at the end knots by up to 1.9 % of the peak (trapezoidal cost).
    exact = -6 * p.I0 * DTHETA / T ** 2 * (1 - 2 * opt.time / T)
    np.testing.assert_allclose(opt.tau, exact, atol=2.5e-2 * np.max(np.abs(exact)))
    np.testing.assert_allclose(opt.tau[2:-2], exact[2:-2], atol=5e-3 * np.max(np.abs(exact)))
    quintic = quintic_ideal_tracking(p, dtheta=DTHETA, duration=T, q0=Q0, samples=4001)
    assert quintic.energy == pytest.approx(120 / 7 * p.I0 ** 2 * DTHETA ** 2 / T ** 3, rel=1e-4)


@pytest.mark.parametrize("design", [paper_tail(0.4), paper_wheel(0.4)])
def test_min_energy_not_above_the_quintic_of_the_same_duration(design):
    """The quintic (ideal tracking) of the same duration is a feasible plan: the optimum's
    integral tau^2 is not larger (margin 1e-4 for the quintic's quadrature)."""
    T = 0.2
    opt = optimize_maneuver(design, objective="min-energy", dtheta=DTHETA, duration=T, q0=Q0,
                            **FAST)
    quintic = quintic_ideal_tracking(design, dtheta=DTHETA, duration=T, q0=Q0, samples=4001)
    assert opt.feasible
    assert opt.energy <= quintic.energy * (1 + 1e-4)
    assert opt.positive_work > 0


# ------------------------------------------------------------------------------- limits
def test_hinge_range_that_cannot_give_the_sweep_is_infeasible():
    """Range [-90, 90] deg from q0 = 90 deg at h0 = 0: at most eq. 8 integrated to -90 deg of
    body rotation (scipy here, to 1e-6 rad); 40 deg is reported infeasible before any solve,
    and 95 % of the reach is feasible, the hinge ending at its holonomic angle (1e-4 rad)."""
    p = paper_tail(0.4)
    limits = ActuatorLimits(torque_limit=5.0, q_min=-math.pi / 2, q_max=math.pi / 2)
    reach = _eq8(p, Q0, -math.pi / 2)
    lo, hi = hinge_range_reach(p, Q0, -math.pi / 2, math.pi / 2)
    assert hi == pytest.approx(reach, abs=1e-6) and lo == pytest.approx(0.0, abs=1e-12)
    opt = optimize_maneuver(p, dtheta=math.radians(40.0), q0=Q0, limits=limits, **FAST)
    assert not opt.feasible
    assert opt.reason.startswith("infeasible: the hinge range")
    assert f"at most {reach:.6g} rad" in opt.reason and "asked 0.698132 rad" in opt.reason
    assert opt.solve_time == 0.0 and opt.stages == []
    # The other way: the hinge starts at its upper stop and cannot give a nose-down rotation.
    down = optimize_maneuver(p, dtheta=-DTHETA, q0=Q0, limits=limits, **FAST)
    assert not down.feasible and "at most 0 rad" in down.reason
    ok = optimize_maneuver(p, dtheta=0.95 * reach, q0=Q0, limits=limits, **FAST)
    assert ok.feasible and ok.q.min() >= -math.pi / 2 - 1e-6
    q_f = brentq(lambda q: _eq8(p, Q0, q) - 0.95 * reach, -math.pi / 2, Q0)  # holonomic end
    assert ok.q[-1] == pytest.approx(q_f, abs=1e-4)


def test_solver_failure_is_reported_infeasible():
    """Min-energy in 0.05 s under 5 N m: even the bang-bang needs 0.53 s (eq. 12)."""
    opt = optimize_maneuver(paper_tail(0.4), objective="min-energy", dtheta=DTHETA,
                            duration=0.05, q0=Q0, limits=ActuatorLimits(torque_limit=5.0),
                            num_knots=21, refine_knots=None)
    assert not opt.feasible and opt.reason.startswith("infeasible: the optimizer")
    assert opt.summary()["duration"] is None


def test_nonzero_momentum_final_hinge_rate_follows_eq20():
    """h0 != 0: the body ends at rest, the appendage keeps turning at h0 / M12(q_f) (eq. 20, to
    1e-6 relative; exact for the wheel, whose collocation conserves h to 1e-15)."""
    p = paper_wheel(0.4)
    limits = ActuatorLimits(torque_limit=5.0)
    opt = optimize_maneuver(p, dtheta=DTHETA, q0=Q0, body_rate=0.3, limits=limits, **FAST)
    assert opt.feasible and opt.h0 == pytest.approx(p.M11(Q0) * 0.3)
    assert opt.thetadot[-1] == pytest.approx(0.0, abs=1e-12)
    assert opt.final_hinge_rate == pytest.approx(opt.h0 / p.M12(opt.q[-1]), rel=1e-6)
    assert opt.duration <= quintic_min_duration(p, dtheta=DTHETA, q0=Q0, limits=limits,
                                                body_rate=0.3) * (1 + 1e-6)


def test_bad_requests_raise():
    p = paper_tail(0.4)
    with pytest.raises(OptimalControlError, match="min-time needs a torque limit"):
        optimize_maneuver(p, limits=ActuatorLimits(speed_limit=10.0))
    with pytest.raises(OptimalControlError, match="min-energy needs a duration"):
        optimize_maneuver(p, objective="min-energy")
    with pytest.raises(OptimalControlError, match="hinge_stall_torque and hinge_free_speed"):
        ActuatorLimits(hinge_stall_torque=5.0)
    with pytest.raises(OptimalControlError, match="torque_limit = -1"):
        ActuatorLimits(torque_limit=-1.0)
    with pytest.raises(OptimalControlError, match="q_min < q_max"):
        ActuatorLimits(q_min=1.0, q_max=0.5)

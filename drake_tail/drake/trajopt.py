"""Beyond the paper: optimal maneuvers under real actuator limits.

The paper plans its maneuvers with a quintic (V.A/V.B) or a bang-bang torque (eq. 12) and sizes the
motor afterwards. Here the motor's limits come first and Drake's trajectory optimization
(:class:`pydrake.planning.DirectCollocation`, solved with SNOPT when the wheel ships it, else IPOPT)
finds the best maneuver they allow:

* ``"min-time"``: the shortest rest-to-rest body rotation ``dtheta``;
* ``"min-energy"``: the least ``integral tau^2 dt`` for a given duration.

**Model.** The optimizer works on the reduced model of :mod:`drake_tail.model.dynamics` in the CoM
frame, state ``[theta, q, thetadot, qdot]``, input the hinge torque ``tau`` (``M(q) [thetaddot,
qddot] + bias = [0, tau]``, docs/errata.md items 1-2), as a
:class:`~pydrake.systems.primitives.SymbolicVectorSystem`
(it converts to AutoDiffXd for the collocation gradients). The URDF MultibodyPlant has two more
coordinates (the body CoM's x, z), but the uniform gravity field moves only the system CoM, which
separates from the relative motion (paper III.A): the reduced model *is* the plant's attitude
dynamics, and :func:`drake_tail.drake.tracking.track_optimal` checks the plan on the plant.

**The user's robot.** ``optimize_maneuver(params, motor=...)`` (or ``robot=...``) plans with the
motor's reflected inertia in the model (``params.Jr = N^2 J_m``) and, unless ``limits`` are
given, the motor's limits at its gear ratio
(:meth:`~drake_tail.model.limits.ActuatorLimits.from_motor`) and the robot's hinge range.

**Limits** (:class:`drake_tail.model.limits.ActuatorLimits`): ``|tau| <= torque_limit``,
``|qdot| <= speed_limit``, the DC motor line ``|tau| <= stall_torque (1 - |qdot| / free_speed)``
(the four linear constraints ``+-tau +- (stall_torque / free_speed) qdot <= stall_torque`` at
every knot) and the hinge range ``q_min <= q <= q_max``. The input is a first-order hold, so the
torque bound holds between knots too; speed, motor line and range are imposed at the knots and at
the Hermite-Simpson collocation points between them (at the knots alone the optimizer can keep
qdot on its bound at the knots and 2 % over it in between, with a chattering torque), and all
limits are checked again on a dense resampling of the plan (:attr:`OptimalManeuver.plan_check`).

**Boundary conditions.** Start at ``theta0, q0``, body rate ``body_rate`` and the hinge at rest
(``h0 = M11(q0) body_rate``); end at ``theta0 + dtheta`` with ``thetadot = 0``. The final hinge
rate is *not* constrained: momentum conservation (eq. 3, eq. 20) makes it ``h0 / M12(q_f)``, i.e.
zero for h0 = 0 (the hinge ends at rest too; the collocation gives ~1e-6 rad/s) and non-zero
otherwise (the tail keeps turning after the maneuver, paper V.C; a hinge range is eventually left,
only the maneuver itself is constrained). Constraining it as well would duplicate that invariant:
the discrete problem then has two nearly dependent end constraints (exactly dependent when the
dynamics are linear, r l = 0), and SNOPT converged slowly to a visibly worse, oscillating torque
(tail at r = 0.4: T 1.6 % too long at 41 knots, no convergence at 61).

**Infeasible requests** are detected before solving where physics decides (h0 = 0: the holonomic
relation ``dtheta / dq = -M12 / M11`` (eq. 8) bounds the body rotation a hinge range can give) and
otherwise reported from the solver's status (:attr:`OptimalManeuver.reason`).

The paper's plans under the same limits (the duration guess and the initial guess here) are in
:mod:`drake_tail.model.paper_plans`, the comparison study in
:mod:`drake_tail.analysis.maneuver_times`. Angles in rad, SI units; sign convention of
:mod:`drake_tail.model.dynamics` (a nose-up rotation at ``r = 0`` needs a negative torque,
``I0 thetaddot = -tau``).
"""

import dataclasses
import math
import time as _time

import numpy as np
from pydrake.planning import DirectCollocation
from pydrake.polynomial import Polynomial
from pydrake.solvers import IpoptSolver, SnoptSolver, SolverOptions
from pydrake.symbolic import Expression, Variable
from pydrake.systems.primitives import SymbolicVectorSystem
from pydrake.trajectories import PiecewisePolynomial

from drake_tail.drake.plant import params_with_motor
from drake_tail.drake.trajopt_result import OptimalManeuver
from drake_tail.model import dynamics
from drake_tail.model.actuator import Motor
from drake_tail.model.closed_forms import body_angle_zero_momentum
from drake_tail.model.limits import LIMIT_NAMES, ActuatorLimits, OptimalControlError
from drake_tail.model.paper_plans import (
    bang_bang_min_duration,
    quintic_ideal_tracking,
    quintic_min_duration,
)
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot import Robot
from drake_tail.model.robot_hardware import HingeRange
from drake_tail.model.trajectories import quintic_coefficients

__all__ = ["OBJECTIVES", "template_system", "hinge_range_reach", "optimize_maneuver",
           "theta_trajectory"]

OBJECTIVES = ("min-time", "min-energy")


def template_system(params: TemplateParams):
    """The reduced model as a Drake system (a ``SymbolicVectorSystem``, scalar-convertible to
    AutoDiffXd): state ``[theta, q, thetadot, qdot]``, input ``[tau]``; the dynamics are
    :func:`drake_tail.model.dynamics.accelerations` evaluated on pydrake.symbolic expressions."""
    x = [Variable(name) for name in ("theta", "q", "thetadot", "qdot")]
    u = Variable("tau")
    with np.errstate(invalid="ignore"):  # numpy's object loops raise spurious FP flags
        thetaddot, qddot = dynamics.accelerations(params, Expression(x[1]), Expression(x[2]),
                                                  Expression(x[3]), Expression(u))
    system = SymbolicVectorSystem(state=x, input=[u], dynamics=[x[2], x[3], thetaddot, qddot])
    system.set_name("reduced_template")
    return system


def _state_derivative(params, x, tau):
    x = np.asarray(x, float)
    thetaddot, qddot = dynamics.accelerations(params, x[..., 1], x[..., 2], x[..., 3], tau)
    return np.stack([x[..., 2], x[..., 3], thetaddot, qddot], -1)


def hinge_range_reach(params: TemplateParams, q0: float, q_min: "float | None",
                      q_max: "float | None", *, samples: int = 4001) -> tuple:
    """The body rotations ``(lo, hi)`` [rad] reachable at h0 = 0 with the hinge kept inside
    ``[q_min, q_max]`` (``None``: no stop on that side), from the holonomic relation
    ``dtheta / dq = -M12(q) / M11(q)`` (eq. 8) integrated over the range. Infinite where a free
    side lets the appendage turn round and round (each turn adds the same rotation)."""
    def cumulative(a, b):  # theta(q) - theta(a) on a grid from a to b
        return body_angle_zero_momentum(params, np.linspace(a, b, samples), a)

    turn = float(cumulative(0.0, 2 * math.pi)[-1])  # rotation per full hinge turn
    hi_q = q_max if q_max is not None else q0 + 2 * math.pi
    lo_q = q_min if q_min is not None else q0 - 2 * math.pi
    values = np.concatenate([cumulative(q0, hi_q), cumulative(q0, lo_q)])
    lo, hi = float(values.min()), float(values.max())
    unbounded = abs(turn) > 1e-12
    if unbounded and q_max is None:  # q -> +inf adds `turn` per turn
        lo, hi = (lo, math.inf) if turn > 0 else (-math.inf, hi)
    if unbounded and q_min is None:  # q -> -inf subtracts `turn` per turn
        lo, hi = (-math.inf, hi) if turn > 0 else (lo, math.inf)
    return lo, hi


def _hinge_range_reason(params, q0, dtheta, h0, limits) -> "str | None":
    """Why the hinge range makes the request impossible (None when it may be possible)."""
    q_min, q_max = limits.q_min, limits.q_max
    if q_min is not None and q0 < q_min or q_max is not None and q0 > q_max:
        return (f"infeasible: the initial hinge angle q0 = {math.degrees(q0):.4g} deg lies outside "
                f"the hinge range [{_deg(q_min)}, {_deg(q_max)}] deg")
    if h0 != 0.0 or (q_min is None and q_max is None):
        return None
    lo, hi = hinge_range_reach(params, q0, q_min, q_max)
    tol = 1e-9 * max(1.0, abs(dtheta))
    if lo - tol <= dtheta <= hi + tol:
        return None
    most = (hi if dtheta > 0 else lo) + 0.0  # + 0.0: no "-0"
    return (f"infeasible: the hinge range [{_deg(q_min)}, {_deg(q_max)}] deg from q0 = "
            f"{math.degrees(q0):.4g} deg allows at most {most:.6g} rad "
            f"({math.degrees(most):.4g} deg) of body rotation at h0 = 0 (eq. 8, dtheta/dq = "
            f"-M12/M11; reachable {lo + 0.0:.6g} .. {hi + 0.0:.6g} rad), asked {dtheta:.6g} rad "
            f"({math.degrees(dtheta):.4g} deg)")


def _deg(value):
    return "none" if value is None else f"{math.degrees(value):.4g}"


def _pick_solver(name):
    candidates = {"snopt": SnoptSolver, "ipopt": IpoptSolver}
    if name is not None:
        if name.lower() not in candidates:
            raise OptimalControlError(f"solver = {name!r}: accepted 'snopt', 'ipopt' or None",
                                      field="solver")
        solver = candidates[name.lower()]()
        if not (solver.available() and solver.enabled()):
            raise OptimalControlError(f"solver {name!r} is not available in this Drake build",
                                      field="solver")
        return solver
    for cls in (SnoptSolver, IpoptSolver):
        solver = cls()
        if solver.available() and solver.enabled():
            return solver
    raise OptimalControlError("neither SNOPT nor IPOPT is available in this Drake build",
                              field="solver")


def _solver_options(solver):
    options = SolverOptions()
    sid = solver.solver_id()
    if sid.name() == "SNOPT":
        options.SetOption(sid, "Major optimality tolerance", 1e-8)
        options.SetOption(sid, "Major iterations limit", 3000)
    else:
        options.SetOption(sid, "tol", 1e-9)
        options.SetOption(sid, "constr_viol_tol", 1e-9)
        options.SetOption(sid, "print_level", 0)
        options.SetOption(sid, "max_iter", 3000)
    return options


def _guess(params, *, dtheta, theta0, q0, body_rate, duration):
    """Initial guess: the quintic plan at ``duration`` (ideal tracking), or a straight line."""
    try:
        run = quintic_ideal_tracking(params, dtheta=dtheta, duration=duration, q0=q0,
                                     theta0=theta0, body_rate=body_rate, samples=201)
        x = np.vstack([run.theta, run.q, run.thetadot, run.qdot])
        return (PiecewisePolynomial.FirstOrderHold(run.time, run.tau[None, :]),
                PiecewisePolynomial.FirstOrderHold(run.time, x))
    except OptimalControlError:
        dq = -dtheta * params.M11(q0) / max(abs(params.M12(q0)), 1e-9)
        x = np.array([[theta0, theta0 + dtheta], [q0, q0 + dq], [body_rate, 0.0], [0.0, 0.0]])
        return PiecewisePolynomial(), PiecewisePolynomial.FirstOrderHold([0.0, duration], x)


def _add_midpoint_limits(dc, params, limits, num_knots):
    """The state limits also at each interval's collocation point (Hermite-Simpson midpoint
    ``x_c = (x_k + x_k+1) / 2 + h (f_k - f_k+1) / 8``, input ``(u_k + u_k+1) / 2``), where
    DirectCollocation enforces the dynamics; without them the optimizer can keep qdot on the
    bound at the knots and over it in between (with a chattering torque)."""
    if limits.speed_limit is None and not limits.has_motor_line and limits.q_min is None \
            and limits.q_max is None:
        return
    prog = dc.prog()

    def qddot(k):
        x, u = dc.state(k), dc.input(k)
        with np.errstate(invalid="ignore"):  # numpy's object loops raise spurious FP flags
            return dynamics.accelerations(params, Expression(x[1]), Expression(x[2]),
                                          Expression(x[3]), Expression(u[0]))[1]

    acc = [qddot(k) for k in range(num_knots)]
    for k in range(num_knots - 1):
        h = dc.time_step(k)[0]
        xa, xb = dc.state(k), dc.state(k + 1)
        qdot_c = 0.5 * (xa[3] + xb[3]) + h / 8.0 * (acc[k] - acc[k + 1])
        q_c = 0.5 * (xa[1] + xb[1]) + h / 8.0 * (xa[3] - xb[3])
        u_c = 0.5 * (dc.input(k)[0] + dc.input(k + 1)[0])
        if limits.speed_limit is not None:
            prog.AddConstraint(qdot_c <= limits.speed_limit)
            prog.AddConstraint(-qdot_c <= limits.speed_limit)
        if limits.has_motor_line:
            S = limits.hinge_stall_torque
            slope = S / limits.hinge_free_speed
            for su in (1.0, -1.0):
                for sq in (1.0, -1.0):
                    prog.AddConstraint(su * u_c + sq * slope * qdot_c <= S)
        if limits.q_min is not None:
            prog.AddConstraint(q_c >= limits.q_min)
        if limits.q_max is not None:
            prog.AddConstraint(q_c <= limits.q_max)


def _solve_stage(system, context, params, *, objective, num_knots, duration_bounds, step_range,
                 x0, theta_f, limits, guess, solver, options):
    h_lo, h_hi = step_range
    dc = DirectCollocation(system, context, num_knots, h_lo, h_hi)
    prog = dc.prog()
    dc.AddEqualTimeIntervalsConstraints()
    dc.AddDurationBounds(*duration_bounds)
    prog.AddBoundingBoxConstraint(x0, x0, dc.initial_state())
    xf = dc.final_state()
    prog.AddBoundingBoxConstraint(theta_f, theta_f, xf[0])
    prog.AddBoundingBoxConstraint(0.0, 0.0, xf[2])
    # The final hinge rate stays free: momentum conservation makes it h0 / M12(q_f) (0 for
    # h0 = 0); constraining it too would duplicate an invariant of the dynamics (see the module
    # docstring).
    u, x = dc.input()[0], dc.state()
    if limits.torque_limit is not None:
        dc.AddConstraintToAllKnotPoints(u <= limits.torque_limit)
        dc.AddConstraintToAllKnotPoints(-u <= limits.torque_limit)
    if limits.speed_limit is not None:
        dc.AddConstraintToAllKnotPoints(x[3] <= limits.speed_limit)
        dc.AddConstraintToAllKnotPoints(-x[3] <= limits.speed_limit)
    if limits.has_motor_line:
        k, S = limits.hinge_stall_torque / limits.hinge_free_speed, limits.hinge_stall_torque
        for su in (1.0, -1.0):
            for sq in (1.0, -1.0):
                dc.AddConstraintToAllKnotPoints(su * u + sq * k * x[3] <= S)
    if limits.q_min is not None:
        dc.AddConstraintToAllKnotPoints(x[1] >= limits.q_min)
    if limits.q_max is not None:
        dc.AddConstraintToAllKnotPoints(x[1] <= limits.q_max)
    _add_midpoint_limits(dc, params, limits, num_knots)
    if objective == "min-time":
        dc.AddFinalCost(dc.time()[0])
        # A vanishing regularization picks one optimum where the torque is not bang-bang.
        dc.AddRunningCost(1e-9 * u ** 2 / max(limits.torque_bound or 1.0, 1.0) ** 2)
    else:
        dc.AddRunningCost(u ** 2)
    dc.SetInitialTrajectory(*guess)
    start = _time.perf_counter()
    result = solver.Solve(prog, None, options)
    elapsed = _time.perf_counter() - start
    return dc, result, elapsed


def optimize_maneuver(params: "TemplateParams | None" = None, *, objective: str = "min-time",
                      dtheta: float = math.radians(10.0), duration: "float | None" = None,
                      q0: float = math.pi / 2, theta0: float = 0.0, body_rate: float = 0.0,
                      limits: "ActuatorLimits | None" = None, num_knots: int = 41,
                      refine_knots: "int | None" = 61, solver: "str | None" = None,
                      active_tolerance: float = 1e-3, robot: "Robot | None" = None,
                      motor: "Motor | None" = None,
                      hinge: "HingeRange | None" = None) -> OptimalManeuver:
    """Optimize a body rotation under actuator limits with Drake's DirectCollocation.

    Args:
        params: the design (default: the robot's).
        robot: the user's robot: its design, motor and hinge range (``params``, ``motor`` and
            ``hinge`` override them).
        motor: the hinge motor: ``params.Jr`` becomes its reflected inertia and, without
            ``limits``, the limits are its line at its gear ratio.
        hinge: the hinge range imposed when ``limits`` are derived from the motor.
        objective: ``"min-time"`` (needs a torque limit or a motor line) or ``"min-energy"``
            (minimize integral tau^2 dt over a fixed ``duration``).
        dtheta: body rotation [rad]; theta0: initial pitch [rad].
        duration: maneuver time [s] for min-energy (ignored by min-time).
        q0: initial hinge angle [rad] (hinge at rest); body_rate: initial pitch rate [rad/s]
            (sets h0 = M11(q0) body_rate).
        limits: :class:`~drake_tail.model.limits.ActuatorLimits` (default: none).
        num_knots: knots of the first solve (equal time steps), >= 5.
            The speed, motor-line and hinge-range limits are imposed at the knots and at the
            Hermite-Simpson collocation points between them.
        refine_knots: knots of a second solve started from the first one's solution (``None``:
            no refinement); its result is used when it converges. The time steps are equal:
            free time steps, which would let knots gather at the torque switches, do not
            converge reliably on motor-line problems.
        solver: ``"snopt"``, ``"ipopt"`` or None (SNOPT if the wheel ships it, else IPOPT).
        active_tolerance: relative tolerance for :attr:`OptimalManeuver.active_limits` (the hinge
            range: this many rad).

    Returns:
        :class:`OptimalManeuver` (``feasible = False`` with ``reason`` when impossible).

    Raises:
        OptimalControlError: the request cannot be posed (unknown objective, min-time without a
            torque limit or motor line, min-energy without a duration, bad knots or limits).
    """
    if robot is not None:
        params = params if params is not None else robot.params()
        motor = motor if motor is not None else robot.motor_model()
        hinge = hinge if hinge is not None else robot.hinge_range()
    if params is None:
        raise OptimalControlError("params: give a design or a robot", field="params")
    params = params_with_motor(params, motor)
    params.validate()
    if limits is None and motor is not None:
        h = hinge or HingeRange()
        limits = ActuatorLimits.from_motor(motor, q_min=h.q_min, q_max=h.q_max)
    limits = (limits or ActuatorLimits()).validate()
    if objective not in OBJECTIVES:
        raise OptimalControlError(f"objective = {objective!r}: accepted {', '.join(OBJECTIVES)}",
                                  field="objective")
    for name, value in (("dtheta", dtheta), ("q0", q0), ("theta0", theta0),
                        ("body_rate", body_rate)):
        if not math.isfinite(value):
            raise OptimalControlError(f"{name} = {value}: must be finite", field=name)
    if int(num_knots) != num_knots or num_knots < 5:
        raise OptimalControlError(f"num_knots = {num_knots}: accepted integers >= 5",
                                  field="num_knots")
    if refine_knots is not None and (int(refine_knots) != refine_knots or refine_knots < 5):
        raise OptimalControlError(f"refine_knots = {refine_knots}: accepted integers >= 5 or None",
                                  field="refine_knots")
    if objective == "min-time":
        if limits.torque_bound is None:
            raise OptimalControlError(
                "min-time needs a torque limit or a motor line (stall torque and free speed): "
                "without one the optimal maneuver is instantaneous", field="torque_limit")
    else:
        if duration is None or not (math.isfinite(duration) and duration > 0):
            raise OptimalControlError(f"duration = {duration}: min-energy needs a duration > 0 s",
                                      field="duration")
    h0 = float(params.M11(q0) * body_rate)
    solver_obj = _pick_solver(solver)
    base = dict(objective=objective, solver=solver_obj.solver_id().name(), params=params,
                limits=limits, dtheta=float(dtheta), theta0=float(theta0), q0=float(q0),
                body_rate=float(body_rate), h0=h0, motor=motor, hinge=hinge)

    reason = _hinge_range_reason(params, q0, dtheta, h0, limits)
    if reason is not None:
        return OptimalManeuver(feasible=False, reason=reason, status="not solved (physics check)",
                               **base)
    if dtheta == 0.0 and body_rate == 0.0:
        return OptimalManeuver(feasible=False, reason="nothing to do: dtheta = 0 from rest",
                               status="not solved", **base)

    # Duration guess and bounds.
    if objective == "min-time":
        T_guess = quintic_min_duration(params, dtheta=dtheta, q0=q0, limits=limits,
                                       body_rate=body_rate)
        if not math.isfinite(T_guess):
            T_guess = bang_bang_min_duration(params, dtheta=dtheta if dtheta else 1e-3,
                                             limits=dataclasses.replace(limits, q_min=None,
                                                                        q_max=None))
        T_guess = max(T_guess, 1e-3)
        bounds = (1e-3 * T_guess, 20.0 * T_guess)
    else:
        T_guess = float(duration)
        bounds = (T_guess, T_guess)
    system = template_system(params)
    context = system.CreateDefaultContext()
    options = _solver_options(solver_obj)
    x0 = np.array([theta0, q0, body_rate, 0.0])
    theta_f = theta0 + dtheta
    guess = _guess(params, dtheta=dtheta, theta0=theta0, q0=q0, body_rate=body_rate,
                   duration=T_guess)
    stages, best = [], None
    runs = [int(num_knots)] + ([int(refine_knots)] if refine_knots is not None else [])
    total = 0.0
    for knots in runs:
        step_range = (bounds[0] / (knots - 1), bounds[1] / (knots - 1))
        dc, result, elapsed = _solve_stage(
            system, context, params, objective=objective, num_knots=knots, duration_bounds=bounds,
            step_range=step_range, x0=x0, theta_f=theta_f, limits=limits,
            guess=guess, solver=solver_obj, options=options)
        total += elapsed
        stage = {"knots": knots, "status": result.get_solution_result().name,
                 "success": bool(result.is_success()),
                 "duration": float(dc.GetSampleTimes(result)[-1]),
                 "cost": float(result.get_optimal_cost()), "solve_time": elapsed, "used": False}
        stages.append(stage)
        if result.is_success():  # the finer grid wins when it converges
            best = (stage, dc, result)
            guess = (dc.ReconstructInputTrajectory(result), dc.ReconstructStateTrajectory(result))
        elif best is None:
            break
    if best is None:
        hint = ("try a longer duration or looser limits" if objective == "min-energy"
                else "try looser limits")
        return OptimalManeuver(
            feasible=False, status=stages[-1]["status"], stages=stages, solve_time=total,
            reason=(f"infeasible: the optimizer ({base['solver']}) found no plan that meets the "
                    f"limits (status {stages[-1]['status']}); {hint}"), **base)
    stage, dc, result = best
    stage["used"] = True
    return _collect(dc, result, base=base, stages=stages, status=stage["status"],
                    solve_time=total, active_tolerance=active_tolerance)


def _collect(dc, result, *, base, stages, status, solve_time, active_tolerance):
    params, limits = base["params"], base["limits"]
    t = np.asarray(dc.GetSampleTimes(result), float)
    X = np.asarray(dc.GetStateSamples(result), float)
    U = np.asarray(dc.GetInputSamples(result), float)[0]
    state_traj = dc.ReconstructStateTrajectory(result)
    torque_traj = dc.ReconstructInputTrajectory(result)
    # Dense resampling of the plan: 20 points per interval.
    dense = np.unique(np.concatenate([np.linspace(a, b, 21) for a, b in zip(t[:-1], t[1:])]))
    Xd = np.hstack([state_traj.value(s) for s in dense])
    Ud = np.array([torque_traj.value(s)[0, 0] for s in dense])
    h = np.diff(t)
    energy = float(np.sum(h / 3.0 * (U[:-1] ** 2 + U[:-1] * U[1:] + U[1:] ** 2)))
    positive_work = float(np.trapezoid(np.maximum(Ud * Xd[3], 0.0), dense))
    # Active limits at the knots.
    active = {}
    tol = active_tolerance
    if limits.torque_limit is not None:
        active["torque"] = int(np.sum(np.abs(U) >= limits.torque_limit * (1 - tol)))
    if limits.speed_limit is not None:
        active["speed"] = int(np.sum(np.abs(X[3]) >= limits.speed_limit * (1 - tol)))
    if limits.has_motor_line:
        line = np.abs(U) + limits.hinge_stall_torque / limits.hinge_free_speed * np.abs(X[3])
        active["motor_line"] = int(np.sum(line >= limits.hinge_stall_torque * (1 - tol)))
    if limits.q_min is not None:
        active["q_min"] = int(np.sum(X[1] <= limits.q_min + tol))
    if limits.q_max is not None:
        active["q_max"] = int(np.sum(X[1] >= limits.q_max - tol))
    plan_check = limits.check(Ud, Xd[3], Xd[1], rtol=1e-3)
    # Resolution: momentum (eq. 3) is an invariant of the continuous dynamics only.
    h = dynamics.angular_momentum(params, X[1], X[2], X[3])
    momentum_error = float(np.max(np.abs(h - base["h0"])))
    max_hinge_step = float(np.max(np.abs(np.diff(X[1]))))
    warnings = []
    scale = max(abs(base["h0"]), params.M22 * float(np.max(np.abs(X[3]))), 1e-12)
    if momentum_error > 1e-4 * scale:
        warnings.append(f"under-resolved: the momentum along the plan drifts by "
                        f"{momentum_error:.3g} kg m^2/s (eq. 3 is conserved exactly by the true "
                        "dynamics); use more knots")
    if max_hinge_step > math.pi / 4:
        warnings.append(f"under-resolved: the hinge turns up to {max_hinge_step:.3g} rad between "
                        "knots; use more knots")
    return OptimalManeuver(
        feasible=True, reason="", status=status, **base,
        duration=float(t[-1]), time=t, theta=X[0], q=X[1], thetadot=X[2], qdot=X[3], tau=U,
        theta_trajectory=theta_trajectory(t, X, U, params), torque_trajectory=torque_traj,
        state_trajectory=state_traj, peak_torque=float(np.max(np.abs(U))),
        peak_hinge_rate=float(np.max(np.abs(Xd[3]))), energy=energy,
        positive_work=positive_work, active_limits=[n for n in LIMIT_NAMES if active.get(n, 0)],
        active_knots=active, plan_check=plan_check, num_knots=len(t), solve_time=solve_time,
        stages=stages, momentum_error=momentum_error, max_hinge_step=max_hinge_step,
        warnings=warnings)


def theta_trajectory(t, X, U, params, *, hold: "float | None" = None):
    """The body-angle plan for feedforward: on each knot interval the quintic that matches theta,
    thetadot and thetaddot = f(x_k, u_k) at both knots (a C2 quintic Hermite spline through the
    collocation's knots; the collocation's own cubic Hermite state is only C1 in theta, its
    thetaddot jumps at the knots), then a constant hold at the final angle (``hold`` seconds,
    default the maneuver's duration; beyond it the value and zero derivatives persist).

    The acceleration jumps once, at the end (the optimal torque does not vanish there)."""
    t = np.asarray(t, float)
    X = np.asarray(X, float)
    acc = _state_derivative(params, X.T, np.asarray(U, float))[:, 2]
    polys = []
    for k in range(len(t) - 1):
        c = quintic_coefficients(X[0, k], X[0, k + 1], t[k + 1] - t[k], start_rate=X[2, k],
                                 start_acceleration=acc[k], end_rate=X[2, k + 1],
                                 end_acceleration=acc[k + 1])
        polys.append(Polynomial(c))
    hold = (t[-1] - t[0]) if hold is None else hold
    polys.append(Polynomial(np.array([X[0, -1]])))
    breaks = list(t) + [t[-1] + max(hold, 1e-6)]
    return PiecewisePolynomial(polys, breaks)


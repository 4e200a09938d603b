"""Beyond the paper: optimal maneuvers under real actuator limits (issue 8).

The paper plans its maneuvers with a quintic (V.A/V.B) or a bang-bang torque (eq. 12) and sizes the
motor afterwards. Here the motor's limits come first and Drake's trajectory optimization
(:class:`pydrake.planning.DirectCollocation`, solved with SNOPT when the wheel ships it, else IPOPT)
finds the best maneuver they allow:

* ``"min-time"``: the shortest rest-to-rest body rotation ``dtheta``;
* ``"min-energy"``: the least ``integral tau^2 dt`` for a given duration.

**Model.** The optimizer works on the reduced model of :mod:`drake_tail.model.dynamics` in the CoM frame,
state ``[theta, q, thetadot, qdot]``, input the hinge torque ``tau`` (``M(q) [thetaddot, qddot] +
bias = [0, tau]``, ERRATA items 1-2), as a :class:`~pydrake.systems.primitives.SymbolicVectorSystem`
(it converts to AutoDiffXd for the collocation gradients). The URDF MultibodyPlant has two more
coordinates (the body CoM's x, z), but the uniform gravity field moves only the system CoM, which
separates from the relative motion (paper III.A): the reduced model *is* the plant's attitude
dynamics, and :func:`track_optimal` checks the plan on the plant.

**Limits** (:class:`ActuatorLimits`): ``|tau| <= torque_limit``, ``|qdot| <= speed_limit``, the DC
motor line ``|tau| <= stall_torque (1 - |qdot| / free_speed)`` (the four linear constraints
``+-tau +- (stall_torque / free_speed) qdot <= stall_torque`` at every knot) and the hinge range
``q_min <= q <= q_max``. The input is a first-order hold, so the torque bound holds between knots
too; speed, motor line and range are imposed at the knots and at the Hermite-Simpson collocation
points between them (without those the optimizer kept qdot on its bound at the knots and 2 %
over it in between, with a chattering torque), and all limits are checked again on a dense
resampling of the plan (:attr:`OptimalManeuver.plan_check`).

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

Also here: the paper's plans under the same limits (:func:`quintic_min_duration`,
:func:`bang_bang_min_duration`), the comparison study (:func:`compare_maneuver_times`,
:func:`plot_comparison`) and the closed-loop check on the URDF plant (:func:`track_optimal`).
Angles in rad, SI units; sign convention of :mod:`drake_tail.model.dynamics` (a nose-up rotation at
``r = 0`` needs a negative torque, ``I0 thetaddot = -tau``).
"""

import dataclasses
import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from drake_tail.model import dynamics
from drake_tail.model.params import TemplateParams, paper_preset
from drake_tail.model.trajectories import quintic_coefficients

__all__ = [
    "OBJECTIVES", "LIMIT_NAMES", "OptimalControlError", "ActuatorLimits", "template_system",
    "hinge_range_reach", "IdealTracking", "quintic_ideal_tracking", "quintic_min_duration",
    "bang_bang_min_duration", "OptimalManeuver", "optimize_maneuver", "theta_trajectory",
    "TrackingCheck", "track_optimal", "default_study_designs", "compare_maneuver_times",
    "plot_comparison", "plot_optimal",
]

OBJECTIVES = ("min-time", "min-energy")
LIMIT_NAMES = ("torque", "speed", "motor_line", "q_min", "q_max")


class OptimalControlError(ValueError):
    """A request that cannot be posed (bad limits, no limit for min-time, ...). A request that is
    well posed but physically impossible is *not* an error: it gives an infeasible result."""


# =============================================================================== limits
@dataclass
class ActuatorLimits:
    """The hinge motor's limits; ``None`` means unlimited.

    Attributes:
        torque_limit: ``|tau| <= torque_limit`` [N m].
        speed_limit: ``|qdot| <= speed_limit`` [rad/s].
        stall_torque, free_speed: the motor line ``|tau| <= stall_torque (1 - |qdot| / free_speed)``
            [N m], [rad/s]; give both or neither.
        q_min, q_max: hinge range [rad] (a tail's mechanical stops).
    """

    torque_limit: "float | None" = None
    speed_limit: "float | None" = None
    stall_torque: "float | None" = None
    free_speed: "float | None" = None
    q_min: "float | None" = None
    q_max: "float | None" = None

    def __post_init__(self):
        self.validate()

    def validate(self) -> "ActuatorLimits":
        for name in ("torque_limit", "speed_limit", "stall_torque", "free_speed"):
            value = getattr(self, name)
            if value is None:
                continue
            value = float(value)
            if not (math.isfinite(value) and value > 0):
                raise OptimalControlError(f"{name} = {value:g}: accepted range > 0 (or None)")
            setattr(self, name, value)
        if (self.stall_torque is None) != (self.free_speed is None):
            raise OptimalControlError(
                "stall_torque and free_speed: the motor line needs both (or neither)")
        for name in ("q_min", "q_max"):
            value = getattr(self, name)
            if value is not None:
                value = float(value)
                if not math.isfinite(value):
                    raise OptimalControlError(f"{name} = {value}: must be finite (or None)")
                setattr(self, name, value)
        if self.q_min is not None and self.q_max is not None and not self.q_min < self.q_max:
            raise OptimalControlError(
                f"hinge range q_min = {self.q_min:g} rad, q_max = {self.q_max:g} rad: need "
                "q_min < q_max")
        return self

    @property
    def has_motor_line(self) -> bool:
        return self.stall_torque is not None

    @property
    def torque_bound(self) -> "float | None":
        """The largest torque any limit allows (min of torque_limit and stall_torque), or None.
        This is the effort limit written into the URDF for the closed-loop check."""
        bounds = [b for b in (self.torque_limit, self.stall_torque) if b is not None]
        return min(bounds) if bounds else None

    def present(self) -> tuple:
        """Names (of :data:`LIMIT_NAMES`) of the limits that are set."""
        names = []
        if self.torque_limit is not None:
            names.append("torque")
        if self.speed_limit is not None:
            names.append("speed")
        if self.has_motor_line:
            names.append("motor_line")
        if self.q_min is not None:
            names.append("q_min")
        if self.q_max is not None:
            names.append("q_max")
        return tuple(names)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)

    def margins(self, tau, qdot, q) -> dict:
        """Per limit, the largest excess over the limit along the samples (<= 0: it holds) and the
        limit's scale: ``{name: (excess, scale)}``. Units: N m (torque, motor line), rad/s
        (speed), rad (range)."""
        tau, qdot, q = (np.abs(np.asarray(tau, float)), np.abs(np.asarray(qdot, float)),
                        np.asarray(q, float))
        out = {}
        if self.torque_limit is not None:
            out["torque"] = (float(np.max(tau) - self.torque_limit), self.torque_limit)
        if self.speed_limit is not None:
            out["speed"] = (float(np.max(qdot) - self.speed_limit), self.speed_limit)
        if self.has_motor_line:
            line = tau + self.stall_torque / self.free_speed * qdot - self.stall_torque
            out["motor_line"] = (float(np.max(line)), self.stall_torque)
        if self.q_min is not None:
            out["q_min"] = (float(self.q_min - np.min(q)), 1.0)
        if self.q_max is not None:
            out["q_max"] = (float(np.max(q) - self.q_max), 1.0)
        return out

    def check(self, tau, qdot, q, *, rtol: float = 1e-3) -> dict:
        """``{name: {"excess": .., "held": bool}}``: a limit holds when its excess is at most
        ``rtol`` times its scale (the limit itself; 1 rad for the hinge range)."""
        return {name: {"excess": excess, "held": bool(excess <= rtol * scale)}
                for name, (excess, scale) in self.margins(tau, qdot, q).items()}


# =============================================================================== model
def template_system(params: TemplateParams):
    """The reduced model as a Drake system (a ``SymbolicVectorSystem``, scalar-convertible to
    AutoDiffXd): state ``[theta, q, thetadot, qdot]``, input ``[tau]``; the dynamics are
    :func:`drake_tail.model.dynamics.accelerations` evaluated on pydrake.symbolic expressions."""
    from pydrake.symbolic import Expression, Variable
    from pydrake.systems.primitives import SymbolicVectorSystem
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
    from drake_tail.symbolic.holonomy import (
        body_angle_zero_momentum,  # eq. (8), exact over any sweep
    )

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


# =============================================================================== the paper's plans
@dataclass
class IdealTracking:
    """The quintic body-angle plan followed exactly (ideal tracking) on the reduced model."""

    duration: float
    time: np.ndarray
    theta: np.ndarray
    q: np.ndarray
    thetadot: np.ndarray
    qdot: np.ndarray
    thetaddot: np.ndarray
    tau: np.ndarray

    @property
    def peak_torque(self) -> float:
        return float(np.max(np.abs(self.tau)))

    @property
    def peak_motor_speed(self) -> float:
        return float(np.max(np.abs(self.qdot)))

    @property
    def energy(self) -> float:
        """integral tau^2 dt [N^2 m^2 s] (trapezoid on the samples)."""
        return float(np.trapezoid(self.tau ** 2, self.time))

    @property
    def positive_work(self) -> float:
        """integral max(tau qdot, 0) dt [J]."""
        return float(np.trapezoid(np.maximum(self.tau * self.qdot, 0.0), self.time))


def quintic_ideal_tracking(params: TemplateParams, *, dtheta: float, duration: float, q0: float,
                           theta0: float = 0.0, body_rate: float = 0.0,
                           samples: int = 801) -> IdealTracking:
    """The body follows the paper's quintic (:func:`drake_tail.model.trajectories.quintic`, from
    ``body_rate`` to rest) exactly; the hinge follows from the momentum constraint (eq. 3,
    ``qdot = (h0 - M11 thetadot) / M12``, integrated with scipy's DOP853) and the torque from
    eq. (18) (:func:`drake_tail.model.dynamics.body_angle_inverse_dynamics`).

    Raises:
        OptimalControlError: the path reaches the body-angle singularity M12(q) = 0.
    """
    from scipy.integrate import solve_ivp
    c = quintic_coefficients(theta0, theta0 + dtheta, duration, start_rate=body_rate)
    P = np.polynomial.polynomial
    dc, ddc = P.polyder(c), P.polyder(c, 2)
    h0 = float(params.M11(q0) * body_rate)
    m12_floor = 1e-6 * params.M22

    def rhs(t, y):
        return [(h0 - params.M11(y[0]) * P.polyval(t, dc)) / params.M12(y[0])]

    def singular(t, y):
        return abs(params.M12(y[0])) - m12_floor
    singular.terminal = True

    t = np.linspace(0.0, duration, samples)
    sol = solve_ivp(rhs, (0.0, duration), [q0], t_eval=t, method="DOP853", rtol=1e-9,
                    atol=1e-12, events=singular)
    if sol.status != 0 or sol.y.shape[1] != samples:
        raise OptimalControlError(
            "the quintic body-angle plan reaches the body-angle singularity M12(q) = 0 "
            "(ERRATA item 4)")
    q = sol.y[0]
    theta, thetadot, thetaddot = P.polyval(t, c), P.polyval(t, dc), P.polyval(t, ddc)
    qdot = (h0 - params.M11(q) * thetadot) / params.M12(q)
    tau = dynamics.body_angle_inverse_dynamics(params, q, thetadot, qdot, thetaddot)
    return IdealTracking(duration=float(duration), time=t, theta=theta, q=q, thetadot=thetadot,
                         qdot=qdot, thetaddot=thetaddot, tau=tau)


def _within(limits: ActuatorLimits, tau, qdot, q, rtol=1e-9) -> bool:
    return all(item["held"] for item in limits.check(tau, qdot, q, rtol=rtol).values())


def quintic_min_duration(params: TemplateParams, *, dtheta: float, q0: float,
                         limits: ActuatorLimits, body_rate: float = 0.0,
                         samples: int = 2001) -> float:
    """The shortest duration [s] for which the paper's quintic body-angle plan, tracked ideally
    (:func:`quintic_ideal_tracking`), stays within ``limits`` (``inf`` if none does).

    At ``body_rate = 0`` (h0 = 0) the hinge path q(theta) is fixed (eq. 8), so a duration T scales
    rates by 1/T and the torque (D* thetaddot + C*, both quadratic in the rates) by 1/T^2: the
    torque, speed and motor-line limits give T in closed form from one reference run; the hinge
    range does not depend on T. With ``body_rate != 0`` feasibility is not monotone in T (a longer
    quintic fights the drift longer and spins the appendage up): the first feasible duration on a
    log grid (49 points over 0.03 .. 30 x the h0 = 0 value) is refined by bisection (relative
    1e-6); a feasible window narrower than the grid spacing can be missed.
    """
    limits.validate()
    if not any(name in limits.present() for name in ("torque", "speed", "motor_line")):
        raise OptimalControlError("quintic_min_duration: give a torque, speed or motor-line limit")
    if dtheta == 0.0 and body_rate == 0.0:
        return 0.0
    if body_rate == 0.0:
        try:
            ref = quintic_ideal_tracking(params, dtheta=dtheta, duration=1.0, q0=q0,
                                         samples=samples)
        except OptimalControlError:
            return math.inf
        range_only = dataclasses.replace(limits, torque_limit=None, speed_limit=None,
                                         stall_torque=None, free_speed=None)
        if not _within(range_only, ref.tau, ref.qdot, ref.q):
            return math.inf
        A, B = np.abs(ref.tau), np.abs(ref.qdot)  # torque ~ A / T^2, speed ~ B / T
        T = 0.0
        if limits.torque_limit is not None:
            T = max(T, math.sqrt(A.max() / limits.torque_limit))
        if limits.speed_limit is not None:
            T = max(T, B.max() / limits.speed_limit)
        if limits.has_motor_line:
            # A s^2 + k B s <= stall with s = 1/T: s <= the positive root, per sample.
            k, S = limits.stall_torque / limits.free_speed, limits.stall_torque
            with np.errstate(divide="ignore", invalid="ignore"):
                s_max = np.where(A > 0, (-k * B + np.sqrt((k * B) ** 2 + 4 * A * S)) / (2 * A),
                                 np.where(B > 0, S / (k * B), np.inf))
            T = max(T, float(np.max(1.0 / s_max)))
        return float(T)

    def feasible(T):
        try:
            run = quintic_ideal_tracking(params, dtheta=dtheta, duration=T, q0=q0,
                                         body_rate=body_rate, samples=samples)
        except OptimalControlError:
            return False
        return _within(limits, run.tau, run.qdot, run.q)

    # h0 != 0: feasibility is not monotone in T (a long plan fights the drift longer and makes
    # the appendage spin), so scan a log grid around the h0 = 0 estimate, then bisect.
    T0 = quintic_min_duration(params, dtheta=dtheta, q0=q0, limits=limits, samples=samples)
    T0 = T0 if math.isfinite(T0) and T0 > 0 else 0.2
    grid = T0 * np.logspace(-1.5, 1.5, 49)
    previous = None
    for T in grid:
        if feasible(T):
            break
        previous = T
    else:
        return math.inf
    if previous is None:
        return float(T)
    lo, hi = previous, T
    while hi - lo > 1e-6 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    return float(hi)


def bang_bang_min_duration(params: TemplateParams, *, dtheta: float, limits: ActuatorLimits,
                           q0: "float | None" = None) -> float:
    """The shortest duration [s] of the paper's bang-bang maneuver (eq. 12) under ``limits``, from
    the decoupled model at r = 0 (ERRATA item 7; exact for r = 0, the paper's design estimate
    otherwise): ``tau = 4 I0 |dtheta| / T^2`` and the peak hinge speed at T/2,
    ``qdot = tau T / 2 (1 / M22 + 1 / I0)`` (eqs. 13, 15), so

    * torque limit: ``T >= 2 sqrt(I0 |dtheta| / torque_limit)``;
    * speed limit: ``T >= 2 I0 |dtheta| (1 / M22 + 1 / I0) / speed_limit``;
    * motor line at the switch: ``4 I0 |dtheta| / T^2 + k 2 I0 |dtheta| c / T <= stall``.

    With ``q0`` and a hinge range, the sweep ``dq = -(I0 + M22) / M22 dtheta`` (eq. 11 form at
    r = 0) must stay inside it (else ``inf``). Starts at rest (h0 = 0).
    """
    limits.validate()
    if not any(name in limits.present() for name in ("torque", "speed", "motor_line")):
        raise OptimalControlError(
            "bang_bang_min_duration: give a torque, speed or motor-line limit")
    I0, M22, d = params.I0, params.M22, abs(dtheta)
    c = 1.0 / M22 + 1.0 / I0
    if q0 is not None:
        q_end = q0 - (I0 + M22) / M22 * dtheta
        if (limits.q_min is not None and min(q0, q_end) < limits.q_min
                or limits.q_max is not None and max(q0, q_end) > limits.q_max):
            return math.inf
    T = 0.0
    if limits.torque_limit is not None:
        T = max(T, 2.0 * math.sqrt(I0 * d / limits.torque_limit))
    if limits.speed_limit is not None:
        T = max(T, 2.0 * I0 * d * c / limits.speed_limit)
    if limits.has_motor_line:
        # s = 1/T: 4 I0 d s^2 + k 2 I0 d c s - stall <= 0.
        a, b, S = 4 * I0 * d, limits.stall_torque / limits.free_speed * 2 * I0 * d * c, \
            limits.stall_torque
        if a > 0:
            s = (-b + math.sqrt(b * b + 4 * a * S)) / (2 * a)
            T = max(T, 1.0 / s)
    return float(T)


# =============================================================================== optimization
@dataclass
class OptimalManeuver:
    """The result of :func:`optimize_maneuver` (SI units; arrays at the knots).

    ``energy`` is ``integral tau^2 dt`` [N^2 m^2 s] (exact for the first-order-hold torque);
    ``positive_work`` is ``integral max(tau qdot, 0) dt`` [J] (the work the motor puts in, on a
    dense resampling). ``active_limits`` names the limits that are active (within
    ``active_tolerance`` of their bound) at some knot, ``active_knots`` counts the knots.
    ``plan_check`` is :meth:`ActuatorLimits.check` on a dense resampling (20 points per interval)
    of the collocation's cubic-Hermite state and first-order-hold torque. ``momentum_error`` is
    the largest ``|h(t_k) - h0|`` at the knots (eq. 3; the true dynamics conserve h, the
    collocation only approximately) and ``max_hinge_step`` the largest hinge travel between knots;
    ``warnings`` says when either shows the plan under-resolved (e.g. a large h0 that makes the
    appendage spin many turns).
    """

    feasible: bool
    reason: str
    objective: str
    status: str
    solver: str
    params: TemplateParams
    limits: ActuatorLimits
    dtheta: float
    theta0: float
    q0: float
    body_rate: float
    h0: float
    duration: float = math.nan
    time: np.ndarray = field(default_factory=lambda: np.zeros(0))
    theta: np.ndarray = field(default_factory=lambda: np.zeros(0))
    q: np.ndarray = field(default_factory=lambda: np.zeros(0))
    thetadot: np.ndarray = field(default_factory=lambda: np.zeros(0))
    qdot: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tau: np.ndarray = field(default_factory=lambda: np.zeros(0))
    theta_trajectory: object = None
    torque_trajectory: object = None
    state_trajectory: object = None
    peak_torque: float = math.nan
    peak_motor_speed: float = math.nan
    energy: float = math.nan
    positive_work: float = math.nan
    active_limits: list = field(default_factory=list)
    active_knots: dict = field(default_factory=dict)
    plan_check: dict = field(default_factory=dict)
    num_knots: int = 0
    solve_time: float = 0.0
    stages: list = field(default_factory=list)
    momentum_error: float = math.nan
    max_hinge_step: float = math.nan
    warnings: list = field(default_factory=list)

    @property
    def theta_target(self) -> float:
        return self.theta0 + self.dtheta

    @property
    def final_hinge_rate(self) -> float:
        """qdot at the end [rad/s]: 0 for h0 = 0, else h0 / M12(q_f) (eq. 20)."""
        return float(self.qdot[-1]) if self.qdot.size else math.nan

    def summary(self) -> dict:
        """JSON-ready fields (rad, s, N m, rad/s, J)."""
        return {
            "feasible": self.feasible,
            "reason": self.reason,
            "objective": self.objective,
            "status": self.status,
            "solver": self.solver,
            "dtheta": self.dtheta,
            "theta0": self.theta0,
            "q0": self.q0,
            "body_rate": self.body_rate,
            "initial_momentum": self.h0,
            "duration": None if not self.feasible else self.duration,
            "peak_torque": None if not self.feasible else self.peak_torque,
            "peak_motor_speed": None if not self.feasible else self.peak_motor_speed,
            "energy": None if not self.feasible else self.energy,
            "positive_work": None if not self.feasible else self.positive_work,
            "final_hinge_angle": float(self.q[-1]) if self.feasible else None,
            "final_hinge_rate": self.final_hinge_rate if self.feasible else None,
            "hinge_angle_min": float(np.min(self.q)) if self.feasible else None,
            "hinge_angle_max": float(np.max(self.q)) if self.feasible else None,
            "active_limits": list(self.active_limits),
            "active_knots": dict(self.active_knots),
            "plan_limits_held": all(v["held"] for v in self.plan_check.values()),
            "plan_check": self.plan_check,
            "limits": self.limits.as_dict(),
            "num_knots": self.num_knots,
            "momentum_error": None if not self.feasible else self.momentum_error,
            "max_hinge_step": None if not self.feasible else self.max_hinge_step,
            "warnings": list(self.warnings),
            "solve_time": self.solve_time,
            "stages": self.stages,
        }


def _pick_solver(name):
    from pydrake.solvers import IpoptSolver, SnoptSolver
    candidates = {"snopt": SnoptSolver, "ipopt": IpoptSolver}
    if name is not None:
        if name.lower() not in candidates:
            raise OptimalControlError(f"solver = {name!r}: accepted 'snopt', 'ipopt' or None")
        solver = candidates[name.lower()]()
        if not (solver.available() and solver.enabled()):
            raise OptimalControlError(f"solver {name!r} is not available in this Drake build")
        return solver
    for cls in (SnoptSolver, IpoptSolver):
        solver = cls()
        if solver.available() and solver.enabled():
            return solver
    raise OptimalControlError("neither SNOPT nor IPOPT is available in this Drake build")


def _solver_options(solver):
    from pydrake.solvers import SolverOptions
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
    from pydrake.trajectories import PiecewisePolynomial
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
    from pydrake.symbolic import Expression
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
            slope, S = limits.stall_torque / limits.free_speed, limits.stall_torque
            for su in (1.0, -1.0):
                for sq in (1.0, -1.0):
                    prog.AddConstraint(su * u_c + sq * slope * qdot_c <= S)
        if limits.q_min is not None:
            prog.AddConstraint(q_c >= limits.q_min)
        if limits.q_max is not None:
            prog.AddConstraint(q_c <= limits.q_max)


def _solve_stage(system, context, params, *, objective, num_knots, duration_bounds, step_range,
                 x0, theta_f, limits, guess, solver, options):
    from pydrake.planning import DirectCollocation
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
        k, S = limits.stall_torque / limits.free_speed, limits.stall_torque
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


def optimize_maneuver(params: TemplateParams, *, objective: str = "min-time",
                      dtheta: float = math.radians(10.0), duration: "float | None" = None,
                      q0: float = math.pi / 2, theta0: float = 0.0, body_rate: float = 0.0,
                      limits: "ActuatorLimits | None" = None, num_knots: int = 41,
                      refine_knots: "int | None" = 61, solver: "str | None" = None,
                      active_tolerance: float = 1e-3) -> OptimalManeuver:
    """Optimize a body rotation under actuator limits with Drake's DirectCollocation.

    Args:
        params: the design.
        objective: ``"min-time"`` (needs a torque limit or a motor line) or ``"min-energy"``
            (minimize integral tau^2 dt over a fixed ``duration``).
        dtheta: body rotation [rad]; theta0: initial pitch [rad].
        duration: maneuver time [s] for min-energy (ignored by min-time).
        q0: initial hinge angle [rad] (hinge at rest); body_rate: initial pitch rate [rad/s]
            (sets h0 = M11(q0) body_rate).
        limits: :class:`ActuatorLimits` (default: none).
        num_knots: knots of the first solve (equal time steps), >= 5.
            The speed, motor-line and hinge-range limits are imposed at the knots and at the
            Hermite-Simpson collocation points between them.
        refine_knots: knots of a second solve started from the first one's solution (``None``:
            no refinement); its result is used when it converges. (Free time steps, which
            would let knots gather at the torque switches, converged unreliably - iteration
            limits after 5-50 s on motor-line problems - for a 1e-4 gain.)
        solver: ``"snopt"``, ``"ipopt"`` or None (SNOPT if the wheel ships it, else IPOPT).
        active_tolerance: relative tolerance for :attr:`OptimalManeuver.active_limits` (the hinge
            range: this many rad).

    Returns:
        :class:`OptimalManeuver` (``feasible = False`` with ``reason`` when impossible).

    Raises:
        OptimalControlError: the request cannot be posed (unknown objective, min-time without a
            torque limit or motor line, min-energy without a duration, bad knots or limits).
    """
    params.validate()
    limits = (limits or ActuatorLimits()).validate()
    if objective not in OBJECTIVES:
        raise OptimalControlError(f"objective = {objective!r}: accepted {', '.join(OBJECTIVES)}")
    for name, value in (("dtheta", dtheta), ("q0", q0), ("theta0", theta0),
                        ("body_rate", body_rate)):
        if not math.isfinite(value):
            raise OptimalControlError(f"{name} = {value}: must be finite")
    if int(num_knots) != num_knots or num_knots < 5:
        raise OptimalControlError(f"num_knots = {num_knots}: accepted integers >= 5")
    if refine_knots is not None and (int(refine_knots) != refine_knots or refine_knots < 5):
        raise OptimalControlError(f"refine_knots = {refine_knots}: accepted integers >= 5 or None")
    if objective == "min-time":
        if limits.torque_bound is None:
            raise OptimalControlError(
                "min-time needs a torque limit or a motor line (stall torque and free speed): "
                "without one the optimal maneuver is instantaneous")
    else:
        if duration is None or not (math.isfinite(duration) and duration > 0):
            raise OptimalControlError(f"duration = {duration}: min-energy needs a duration > 0 s")
    h0 = float(params.M11(q0) * body_rate)
    solver_obj = _pick_solver(solver)
    base = dict(objective=objective, solver=solver_obj.solver_id().name(), params=params,
                limits=limits, dtheta=float(dtheta), theta0=float(theta0), q0=float(q0),
                body_rate=float(body_rate), h0=h0)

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
        line = np.abs(U) + limits.stall_torque / limits.free_speed * np.abs(X[3])
        active["motor_line"] = int(np.sum(line >= limits.stall_torque * (1 - tol)))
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
        peak_motor_speed=float(np.max(np.abs(Xd[3]))), energy=energy,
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
    from pydrake.polynomial import Polynomial
    from pydrake.trajectories import PiecewisePolynomial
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


# =============================================================================== execution
@dataclass
class TrackingCheck:
    """The closed-loop run of an optimal plan on the URDF plant (:func:`track_optimal`).

    ``checks`` per limit present: ``{"peak": .., "limit": .., "excess": .., "held": bool}``
    over the whole run (maneuver and settling). ``"torque"`` is checked on the *commanded*
    torque, ``"applied_torque"`` on the torque the plant applied (Drake clamps it at the URDF
    effort limit, so it holds by construction), the motor line on the applied torque and the
    measured hinge rate. ``torque_error`` is the largest difference between the applied torque
    and the plan's during the maneuver [N m].
    """

    limits_held: bool
    checks: dict
    commanded_torque_peak: float
    applied_torque_peak: float
    peak_motor_speed: float
    final_body_angle_error: float
    final_body_rate: float
    tracking_error: float
    torque_error: float
    maneuver: object

    def summary(self) -> dict:
        return {
            "limits_held": self.limits_held,
            "checks": self.checks,
            "commanded_torque_peak": self.commanded_torque_peak,
            "applied_torque_peak": self.applied_torque_peak,
            "peak_motor_speed": self.peak_motor_speed,
            "final_body_angle_error": self.final_body_angle_error,
            "final_body_rate": self.final_body_rate,
            "tracking_error": self.tracking_error,
            "torque_error_vs_plan": self.torque_error,
            "simulated_time": float(self.maneuver.time[-1]),
            "wall_time": self.maneuver.wall_time,
        }


def track_optimal(opt: OptimalManeuver, *, gains=None, settle_time: "float | None" = None,
                  rtol: float = 1e-2, simulator_config=None, gravity: bool = True,
                  meshcat=None, log_period: "float | None" = None) -> TrackingCheck:
    """Run ``opt`` in closed loop on the URDF MultibodyPlant with the torque limit active.

    The Diagram is :func:`drake_tail.drake.simulation.add_controlled_template` with a body-angle
    controller (eq. 19, feedback linearization) whose :class:`~drake_tail.drake.simulation.ManeuverPlan`
    trajectory is :attr:`OptimalManeuver.theta_trajectory` (C2 quintic Hermite through the knots):
    with an exact model the feedforward ``D* thetaddot_d + C*`` reproduces the optimal torque, and
    the PD part (default :func:`~drake_tail.drake.controllers.gains_for_duration`) only removes
    interpolation and integration errors. The plant's effort limit is
    :attr:`ActuatorLimits.torque_bound` (Drake clamps there).

    Args:
        opt: a feasible :class:`OptimalManeuver`.
        gains: PD gains; settle_time: simulated time after the maneuver [s] (default T / 4).
        rtol: relative tolerance of the limit checks (torque, speed, motor line; hinge range in
            rad).
        simulator_config: default :func:`drake_tail.drake.simulation.default_simulator_config`.
        gravity: keep gravity (it moves only the CoM).
        meshcat: a ``pydrake.geometry.Meshcat`` (e.g. :func:`drake_tail.viz.replay.start_meshcat`):
            a MeshcatVisualizer records the run and publishes the recording (then
            :func:`drake_tail.viz.replay.write_static_html` writes the replay).

    Raises:
        OptimalControlError: ``opt`` is not feasible.
    """
    from drake_tail.drake.controllers import gains_for_duration
    from drake_tail.drake.simulation import ManeuverPlan, run_plan
    if not opt.feasible:
        raise OptimalControlError(f"track_optimal: the plan is not feasible ({opt.reason})")
    T = opt.duration
    settle_time = T / 4 if settle_time is None else float(settle_time)
    t_final = T + settle_time
    log_period = log_period or t_final / 2000
    limits = opt.limits
    plan = ManeuverPlan(controller="body-angle", duration=T, theta0=opt.theta0, q0=opt.q0,
                        body_rate=opt.body_rate, h0=opt.h0, theta_target=opt.theta_target,
                        q_target=None, trajectory=opt.theta_trajectory,
                        gains=gains or gains_for_duration(T))
    run = run_plan(opt.params, plan, t_final=t_final, torque_limit=limits.torque_bound,
                   gravity=gravity, log_period=log_period, simulator_config=simulator_config,
                   meshcat=meshcat, name="drake_tail_optimal_maneuver")
    commanded, applied = run.commanded_torque, run.applied_torque
    checks = {}
    margins_cmd = limits.margins(commanded, run.qdot, run.q)
    margins_app = limits.margins(applied, run.qdot, run.q)
    peaks = {"torque": float(np.max(np.abs(commanded))), "speed": float(np.max(np.abs(run.qdot))),
             "q_min": float(np.min(run.q)), "q_max": float(np.max(run.q))}
    for name in limits.present():
        excess, scale = (margins_cmd if name == "torque" else margins_app)[name]
        if name == "motor_line":
            line = np.abs(applied) + limits.stall_torque / limits.free_speed * np.abs(run.qdot)
            peak, bound = float(np.max(line)), limits.stall_torque
        else:
            peak = peaks[name]
            bound = {"torque": limits.torque_limit, "speed": limits.speed_limit,
                     "q_min": limits.q_min, "q_max": limits.q_max}[name]
        checks[name] = {"peak": peak, "limit": bound, "excess": excess,
                        "held": bool(excess <= rtol * scale)}
    if limits.torque_bound is not None:
        checks["applied_torque"] = {
            "peak": float(np.max(np.abs(applied))), "limit": limits.torque_bound,
            "excess": float(np.max(np.abs(applied)) - limits.torque_bound),
            "held": bool(np.max(np.abs(applied)) <= limits.torque_bound * (1 + 1e-9))}
    inside = run.time < T
    plan_tau = np.array([opt.torque_trajectory.value(s)[0, 0] for s in run.time[inside]])
    return TrackingCheck(
        limits_held=all(c["held"] for c in checks.values()), checks=checks,
        commanded_torque_peak=float(np.max(np.abs(commanded))),
        applied_torque_peak=float(np.max(np.abs(applied))),
        peak_motor_speed=float(np.max(np.abs(run.qdot))),
        final_body_angle_error=float(run.theta[-1] - opt.theta_target),
        final_body_rate=float(run.thetadot[-1]),
        tracking_error=float(np.max(np.abs(run.theta - run.desired[:, 0]))),
        torque_error=float(np.max(np.abs(applied[inside] - plan_tau))),
        maneuver=run)


# =============================================================================== comparison study
def default_study_designs() -> list:
    """The paper's tail and wheel at r = 0 and r = 0.4 m: ``[(label, params), ...]``."""
    return [(f"{kind} r={r:g}", paper_preset(kind, r)) for kind in ("tail", "wheel")
            for r in (0.0, 0.4)]


def compare_maneuver_times(torque_limits, *, designs=None, dtheta: float = math.radians(10.0),
                           q0: float = math.pi / 2, speed_limit: "float | None" = None,
                           num_knots: int = 31, refine_knots: "int | None" = 41,
                           solver: "str | None" = None) -> list:
    """Maneuver time against torque limit: the optimum (min-time) next to the paper's quintic
    (ideal tracking, :func:`quintic_min_duration`) and bang-bang (eq. 12,
    :func:`bang_bang_min_duration`) plans under the same limits, from rest.

    Args:
        torque_limits: iterable of torque limits [N m].
        designs: ``[(label, TemplateParams), ...]`` (default :func:`default_study_designs`).
        dtheta, q0: the maneuver [rad]; speed_limit: optional hinge-speed limit [rad/s].
        num_knots, refine_knots, solver: as :func:`optimize_maneuver`.

    Returns:
        A list of dicts (one per design and limit): ``design, appendage, r, torque_limit,
        speed_limit, optimal_time, quintic_time, bang_bang_time, optimal_vs_quintic,
        optimal_vs_bang_bang, bang_bang_exact (r == 0), peak_motor_speed, active_limits,
        status, solve_time``.
    """
    designs = designs if designs is not None else default_study_designs()
    rows = []
    for label, params in designs:
        for limit in torque_limits:
            limits = ActuatorLimits(torque_limit=float(limit), speed_limit=speed_limit)
            opt = optimize_maneuver(params, objective="min-time", dtheta=dtheta, q0=q0,
                                    limits=limits, num_knots=num_knots,
                                    refine_knots=refine_knots, solver=solver)
            t_quintic = quintic_min_duration(params, dtheta=dtheta, q0=q0, limits=limits)
            t_bang = bang_bang_min_duration(params, dtheta=dtheta, limits=limits, q0=q0)
            t_opt = opt.duration if opt.feasible else math.nan
            rows.append({
                "design": label, "appendage": params.appendage, "r": params.r,
                "torque_limit": float(limit), "speed_limit": speed_limit,
                "optimal_time": t_opt, "quintic_time": t_quintic, "bang_bang_time": t_bang,
                "optimal_vs_quintic": t_opt / t_quintic if t_quintic else math.nan,
                "optimal_vs_bang_bang": t_opt / t_bang if t_bang else math.nan,
                "bang_bang_exact": params.r == 0.0,
                "peak_motor_speed": opt.peak_motor_speed if opt.feasible else math.nan,
                "active_limits": list(opt.active_limits), "status": opt.status,
                "solve_time": opt.solve_time})
    return rows


def plot_comparison(rows, path=None):
    """Maneuver time against torque limit, one panel per appendage, one colour per design: the
    optimum (solid, dots), the quintic (dashed) and the bang-bang estimate of eq. (12) (dotted).

    Like :mod:`drake_tail.viz.maneuver`: a bare :class:`matplotlib.figure.Figure` (never pyplot, so
    nothing to close; any backend incl. Agg), saved atomically to ``path`` if given (format from
    the suffix). Returns the Figure."""
    from matplotlib.figure import Figure
    if not rows:
        raise ValueError("rows: need at least one row of compare_maneuver_times")
    kinds = list(dict.fromkeys(row["appendage"] for row in rows))
    fig = Figure(figsize=(5.0 * len(kinds), 4.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(kinds), sharey=True))
    for ax, kind in zip(axes, kinds):
        labels = list(dict.fromkeys(r["design"] for r in rows if r["appendage"] == kind))
        for i, label in enumerate(labels):
            sel = sorted((r for r in rows if r["design"] == label),
                         key=lambda r: r["torque_limit"])
            x = [r["torque_limit"] for r in sel]
            color = f"C{i}"
            ax.plot(x, [r["optimal_time"] for r in sel], "-o", color=color, ms=3,
                    label=f"{label}: optimal")
            ax.plot(x, [r["quintic_time"] for r in sel], "--", color=color,
                    label=f"{label}: quintic")
            ax.plot(x, [r["bang_bang_time"] for r in sel], ":", color=color, lw=2,
                    label=f"{label}: bang-bang (eq. 12)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("torque limit [N m]")
        ax.set_title(kind)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("maneuver time [s]")
    fig.suptitle("Shortest maneuver under a torque limit: optimal vs the paper's plans")
    _save(fig, path)
    return fig


def _save(fig, path):
    if path is not None:
        from drake_tail.io.files import save_figure
        save_figure(fig, path)


def plot_optimal(opt: OptimalManeuver, *, tracking: "TrackingCheck | None" = None, path=None):
    """theta, q, qdot and tau of the optimal plan (dense curves, knots as dots), the limits
    (dotted), and the closed-loop run on the URDF plant when ``tracking`` is given (dashed). A
    bare Figure as in :func:`plot_comparison`, saved atomically to ``path`` if given."""
    from matplotlib.figure import Figure
    if not opt.feasible:
        raise OptimalControlError(f"plot_optimal: the plan is not feasible ({opt.reason})")
    fig = Figure(figsize=(9, 6.5), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True).ravel()
    dense = np.linspace(0.0, opt.duration, 400)
    X = np.hstack([opt.state_trajectory.value(s) for s in dense])
    U = np.array([opt.torque_trajectory.value(s)[0, 0] for s in dense])
    series = [("body angle theta [deg]", np.degrees(X[0]), np.degrees(opt.theta), "theta"),
              ("hinge angle q [deg]", np.degrees(X[1]), np.degrees(opt.q), "q"),
              ("hinge rate qdot [rad/s]", X[3], opt.qdot, "qdot"),
              ("hinge torque tau [N m]", U, opt.tau, "tau")]
    run = tracking.maneuver if tracking is not None else None
    sim = None if run is None else {"theta": np.degrees(run.theta), "q": np.degrees(run.q),
                                    "qdot": run.qdot, "tau": run.applied_torque}
    lim = opt.limits
    bounds = {"q": [np.degrees(v) for v in (lim.q_min, lim.q_max) if v is not None],
              "qdot": [] if lim.speed_limit is None else [lim.speed_limit, -lim.speed_limit],
              "tau": [] if lim.torque_bound is None else [lim.torque_bound, -lim.torque_bound]}
    for ax, (title, curve, knots, key) in zip(axes, series):
        ax.plot(dense, curve, "-", color="C0", label="optimal plan")
        ax.plot(opt.time, knots, ".", color="C0", ms=3)
        if sim is not None:
            ax.plot(run.time, sim[key], "--", color="C1", label="closed loop (URDF plant)")
        for b in bounds.get(key, []):
            ax.axhline(b, color="0.4", lw=0.8, ls=":")
        ax.set_title(title, fontsize=9)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    for ax in axes[2:]:
        ax.set_xlabel("time [s]")
    fig.suptitle(f"{opt.objective}: T = {opt.duration:.4g} s, peak torque "
                 f"{opt.peak_torque:.3g} N m, active: {', '.join(opt.active_limits) or 'none'}",
                 fontsize=10)
    _save(fig, path)
    return fig

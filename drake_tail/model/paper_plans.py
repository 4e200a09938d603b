"""The paper's maneuver plans under actuator limits (beyond the paper's sizing, V.A/V.B and
eq. 12): the quintic body-angle plan followed exactly on the reduced model
(:func:`quintic_ideal_tracking`) and the shortest quintic and bang-bang maneuvers that a set of
:class:`~drake_tail.model.limits.ActuatorLimits` allows (:func:`quintic_min_duration`,
:func:`bang_bang_min_duration`). They are the references (and the initial guess) of the trajectory
optimization in :mod:`drake_tail.drake.trajopt`. SI units; sign convention of
:mod:`drake_tail.model.dynamics`.
"""

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from drake_tail.model import dynamics
from drake_tail.model.limits import ActuatorLimits, OptimalControlError
from drake_tail.model.params import TemplateParams
from drake_tail.model.trajectories import quintic_coefficients

__all__ = ["IdealTracking", "quintic_ideal_tracking", "quintic_min_duration",
           "bang_bang_min_duration"]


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
    def peak_hinge_rate(self) -> float:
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
            "(docs/errata.md item 4)", field="q0")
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
        raise OptimalControlError("quintic_min_duration: give a torque, speed or motor-line limit",
                                  field="limits")
    if dtheta == 0.0 and body_rate == 0.0:
        return 0.0
    if body_rate == 0.0:
        try:
            ref = quintic_ideal_tracking(params, dtheta=dtheta, duration=1.0, q0=q0,
                                         samples=samples)
        except OptimalControlError:
            return math.inf
        range_only = dataclasses.replace(limits, torque_limit=None, speed_limit=None,
                                         hinge_stall_torque=None, hinge_free_speed=None)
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
            k, S = limits.hinge_stall_torque / limits.hinge_free_speed, limits.hinge_stall_torque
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
    the decoupled model at r = 0 (docs/errata.md item 7; exact for r = 0, the paper's design
    estimate otherwise): ``tau = 4 I0 |dtheta| / T^2`` and the peak hinge speed at T/2,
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
            "bang_bang_min_duration: give a torque, speed or motor-line limit", field="limits")
    I0, M22, d = params.I0, params.appendage_inertia, abs(dtheta)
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
        S = limits.hinge_stall_torque
        a, b = 4 * I0 * d, S / limits.hinge_free_speed * 2 * I0 * d * c
        if a > 0:
            s = (-b + math.sqrt(b * b + 4 * a * S)) / (2 * a)
            T = max(T, 1.0 / s)
    return float(T)


"""The result of :func:`drake_tail.drake.trajopt.optimize_maneuver`: :class:`OptimalManeuver`
(the plan at the knots, its trajectories, the limits it meets and the checks of the plan) and
its JSON-ready summary.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from drake_tail.model.actuator import Motor
from drake_tail.model.limits import ActuatorLimits
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot_hardware import HingeRange

__all__ = ["OptimalManeuver"]

@dataclass
class OptimalManeuver:
    """The result of :func:`~drake_tail.drake.trajopt.optimize_maneuver` (SI units; arrays at
    the knots).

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
    peak_hinge_rate: float = math.nan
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
    motor: "Motor | None" = None
    hinge: "HingeRange | None" = None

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
            "gear_ratio": 1.0 if self.motor is None else self.motor.gear_ratio,
            "reflected_inertia": float(self.params.Jr),
            "peak_hinge_rate": None if not self.feasible else self.peak_hinge_rate,
            "peak_rotor_speed": (None if not self.feasible else self.peak_hinge_rate
                                 * (1.0 if self.motor is None else self.motor.gear_ratio)),
            "num_knots": self.num_knots,
            "momentum_error": None if not self.feasible else self.momentum_error,
            "max_hinge_step": None if not self.feasible else self.max_hinge_step,
            "warnings": list(self.warnings),
            "solve_time": self.solve_time,
            "stages": self.stages,
        }

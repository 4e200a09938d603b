"""Reorienting the body at zero momentum with cone loops of a 2-DOF tail (the geometric phase).

A loop of the tail's direction u(phi) around a cone
(:class:`~drake_tail.drake.spatial_sim.ConeLoop`) starts and ends at the same shape, yet leaves
the body rotated by the holonomy

    R_B(end) = R_B(0) Hol,   dHol/dphi = Hol [A_conn(s(phi)) ds/dphi]x,   Hol(0) = 1,

with A_conn the mechanical connection (:func:`drake_tail.model.spatial_kinematics.connection`).
It depends on the path only (time reparametrizations cancel). Running the same loop n times gives
Hol^n: the rotation vector scales with n.

:func:`loop_holonomy` integrates it (scipy ``solve_ivp``, DOP853, rtol 1e-12);
:func:`plan_cone_reorientation` solves for the cone half-angle and the tilt of its axis so that
``cycles`` loops give a target attitude exactly (scipy ``least_squares`` on the rotation vector of
R_target^T R_0 Hol^n); :func:`reorient_with_tail` tracks the plan on the Drake plant.
"""

import dataclasses
import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares

from drake_tail.drake.spatial_result import rotation_vector
from drake_tail.drake.spatial_sim import ConeLoop, simulate_reorientation
from drake_tail.model import spatial_kinematics as sk
from drake_tail.model.params import ParameterError
from drake_tail.model.spatial_params import SpatialParams, paper_spatial_tail
from drake_tail.symbolic.connection import curvature_at, derive_connection

__all__ = [
    "MAX_CONE_ANGLE",
    "MAX_TILT",
    "ConePlan",
    "PlanningError",
    "loop_area",
    "loop_holonomy",
    "plan_cone_reorientation",
    "reorient_with_tail",
]

# a + |tilt| <= 85 deg keeps every loop >= 5 deg away from the gimbal singularity (tail along
# +-y, psi = +-90 deg): the angle between u and +-y is at least 90 deg - |tilt_yaw| - a.
MAX_CONE_ANGLE = math.radians(60.0)
MAX_TILT = math.radians(25.0)


class PlanningError(ValueError):
    """No cone plan reaches the target within the accepted cone angles and tilts."""


def _shape_rate_per_phi(loop: ConeLoop, phi: float):
    u, du, ddu = sk.cone_direction(loop.cone_angle, phi, tilt_pitch=loop.tilt_pitch,
                                   tilt_yaw=loop.tilt_yaw, order=2)
    s = sk.shape_trajectory_from_direction(u, du, ddu)  # with phidot = 1, phiddot = 0
    return s[:2], s[2:4]


def loop_holonomy(params: SpatialParams, loop: ConeLoop, *, rtol: float = 1e-12) -> np.ndarray:
    """Hol (3 x 3): the body's rotation R_B(0)^T R_B(end) after ``loop.cycles`` loops at zero
    momentum, by integrating the connection along phi (independent of the timing)."""

    def rhs(phi, y):
        R = y.reshape(3, 3)
        (psi, q), ds = _shape_rate_per_phi(loop, phi)
        omega = sk.connection(params, psi, q) @ ds
        return (R @ sk.skew(omega)).ravel()

    sol = solve_ivp(rhs, (0.0, 2 * math.pi * loop.cycles), np.eye(3).ravel(), method="DOP853",
                    rtol=rtol, atol=rtol * 1e-2)
    R = sol.y[:, -1].reshape(3, 3)
    u, _, vt = np.linalg.svd(R)  # re-project on SO(3) (removes integration drift off the group)
    return u @ vt


def loop_area(loop: ConeLoop, *, samples: int = 4001) -> float:
    """Signed area [rad^2] enclosed by one loop in the (psi, q) shape plane (positive
    counter-clockwise with psi to the right, q up): the integral of (psi q' - q psi') / 2 over
    phi (trapezoidal rule; a loop about -x runs clockwise, so its area is negative)."""
    phis = np.linspace(0.0, 2 * math.pi, samples)
    rows = np.array([np.concatenate(_shape_rate_per_phi(loop, phi)) for phi in phis])
    return float(np.trapezoid(0.5 * (rows[:, 0] * rows[:, 3] - rows[:, 1] * rows[:, 2]), phis))


@dataclasses.dataclass
class ConePlan:
    """A solved plan: the loop, the attitude it predicts and the residual."""

    loop: ConeLoop
    target: np.ndarray
    predicted: np.ndarray
    residual: float
    feasible: bool
    message: str = ""

    def as_dict(self) -> dict:
        return {"cone_angle": self.loop.cone_angle, "cycles": self.loop.cycles,
                "tilt_pitch": self.loop.tilt_pitch, "tilt_yaw": self.loop.tilt_yaw,
                "start_shape": list(self.loop.start_shape()), "residual": self.residual,
                "feasible": self.feasible, "message": self.message}


def plan_cone_reorientation(params: SpatialParams, target, *, cycles: "int | None" = None,
                            R0=None, tolerance: float = 1e-10, max_cycles: int = 3) -> ConePlan:
    """Cone loops of the tail that turn the body from ``R0`` (default level) to ``target`` at
    zero momentum, the tail ending where it started.

    Unknowns: the cone half-angle a in (1 deg, 60 deg) and the tilt of its axis (pitch, yaw, each
    within +-25 deg); three equations: the rotation vector of target^T R0 Hol^n is zero.
    With ``cycles`` None, n = 1, 2, ... ``max_cycles`` are tried (the first one that converges),
    the loops' sense set by the sign of the requested roll.

    Args:
        params: a ``tail2`` design.
        target: R_WB at the end (3 x 3).
        cycles: the number of loops n (negative: phi runs backwards).
        tolerance: accepted residual |rotation vector| [rad].

    Returns:
        :class:`ConePlan` (``feasible`` False with a message when no n converges; the best
        attempt is returned).
    """
    if params.appendage != "tail2":
        raise ParameterError("appendage: cone planning needs appendage 'tail2'")
    R0 = np.eye(3) if R0 is None else np.asarray(R0, dtype=float)
    target = np.asarray(target, dtype=float)
    wanted = rotation_vector(R0.T @ target)  # body-frame rotation to make
    if np.linalg.norm(wanted) < 1e-12:
        loop = ConeLoop(cone_angle=math.radians(30.0), cycles=0.0)
        return ConePlan(loop, target, R0, 0.0, True, "target equals the start: no loop")
    sense = 1.0 if wanted[0] >= 0 else -1.0
    f0 = max(float(np.linalg.norm(curvature_at(derive_connection(params), 0.0, 0.0))), 1e-6)
    candidates = [cycles] if cycles is not None else [sense * n for n in range(1, max_cycles + 1)]
    best = None
    for n in candidates:
        def residual(x, n=n, accuracy=None):
            loop = ConeLoop(cone_angle=x[0], cycles=n, tilt_pitch=x[1], tilt_yaw=x[2])
            return rotation_vector(target.T @ R0 @ loop_holonomy(params, loop, rtol=accuracy))

        # Initial half-angle from the small-cone estimate |rotation| ~ |F(0, 0)| pi a^2 per loop.
        a0 = math.sqrt(min(1.0, np.linalg.norm(wanted) / abs(n) / (math.pi * f0)))
        guess = np.array([min(max(a0, math.radians(5)), math.radians(60)), 0.0, 0.0])
        bounds = ([math.radians(1.0), -MAX_TILT, -MAX_TILT], [MAX_CONE_ANGLE, MAX_TILT, MAX_TILT])
        # A coarse solve (rtol 1e-8), then a polish at rtol 1e-12 from its solution.
        fit = least_squares(residual, guess, method="trf", bounds=bounds, max_nfev=40,
                            kwargs={"accuracy": 1e-8})
        if np.linalg.norm(fit.fun) < 1e-4:
            fit = least_squares(residual, fit.x, method="trf", xtol=1e-15, ftol=1e-15,
                                gtol=1e-15, bounds=bounds, max_nfev=20,
                                kwargs={"accuracy": 1e-12})
        loop = ConeLoop(cone_angle=float(fit.x[0]), cycles=n, tilt_pitch=float(fit.x[1]),
                        tilt_yaw=float(fit.x[2]))
        predicted = R0 @ loop_holonomy(params, loop)
        error = float(np.linalg.norm(rotation_vector(target.T @ predicted)))
        plan = ConePlan(loop, target, predicted, error, error <= tolerance)
        if best is None or error < best.residual:
            best = plan
        if plan.feasible:
            plan.message = f"{abs(n):g} loop(s) of a {math.degrees(loop.cone_angle):.3f} deg cone"
            return plan
    best.message = (f"no cone plan within a <= {math.degrees(MAX_CONE_ANGLE):g} deg, tilts <= "
                    f"{math.degrees(MAX_TILT):g} deg and |n| <= {max_cycles} reaches the target "
                    f"(best residual {best.residual:.3g} rad)")
    return best


def reorient_with_tail(*, params: "SpatialParams | None" = None, target=(0.0, 0.0, 0.0),
                       duration: float = 1.0, cycles: "int | None" = None, **kwargs):
    """Plan cone loops for ``target`` (roll-pitch-yaw [rad] or a 3 x 3 R_WB) and track them on
    the Drake plant in closed loop (:func:`drake_tail.drake.spatial_sim.simulate_reorientation`).

    Returns:
        ``(plan, result)``; ``result.summary()`` carries the plan's fields under ``"plan"``.
    """
    params = params or paper_spatial_tail()
    from_rpy = np.asarray(target, dtype=float)
    if from_rpy.shape == (3,):
        target_R = sk.rot_z(from_rpy[2]) @ sk.rot_y(from_rpy[1]) @ sk.rot_x(from_rpy[0])
    else:
        target_R = from_rpy
    plan = plan_cone_reorientation(params, target_R, cycles=cycles)
    if plan.loop.cycles == 0:
        raise PlanningError("target: equals the start attitude; nothing to plan")
    result = simulate_reorientation(params=params, target=target_R, duration=duration,
                                    cone_plan=plan.loop, **kwargs)
    result.info["plan"] = plan.as_dict()
    result.info["feasible"] = bool(result.info["feasible"] and plan.feasible)
    return plan, result

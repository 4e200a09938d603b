"""Maneuver time against torque limit (beyond the paper): the optimum of
:func:`drake_tail.drake.trajopt.optimize_maneuver` (min-time) next to the paper's quintic and
bang-bang plans under the same limits (:mod:`drake_tail.model.paper_plans`), for the paper's
tail and wheel (:func:`drake_tail.model.params.paper_preset`). Plot the rows with
:func:`drake_tail.viz.optimal.plot_comparison`."""

import math

from drake_tail.drake.trajopt import optimize_maneuver
from drake_tail.model.limits import ActuatorLimits
from drake_tail.model.paper_plans import bang_bang_min_duration, quintic_min_duration
from drake_tail.model.params import paper_preset

__all__ = ["default_study_designs", "compare_maneuver_times"]


def default_study_designs() -> list:
    """The paper's tail and wheel at r = 0 and r = 0.4 m: ``[(label, params), ...]``."""
    return [(f"{kind} r={r:g}", paper_preset(kind, r)) for kind in ("tail", "wheel")
            for r in (0.0, 0.4)]


def compare_maneuver_times(torque_limits, *, designs=None, dtheta: float = math.radians(10.0),
                           q0: float = math.pi / 2, speed_limit: "float | None" = None,
                           num_knots: int = 31, refine_knots: "int | None" = 41,
                           solver: "str | None" = None) -> list:
    """Maneuver time against torque limit: the optimum (min-time) next to the paper's quintic
    (ideal tracking, :func:`~drake_tail.model.paper_plans.quintic_min_duration`) and bang-bang
    (eq. 12, :func:`~drake_tail.model.paper_plans.bang_bang_min_duration`) plans under the same
    limits, from rest.

    Args:
        torque_limits: iterable of torque limits [N m].
        designs: ``[(label, TemplateParams), ...]`` (default :func:`default_study_designs`).
        dtheta, q0: the maneuver [rad]; speed_limit: optional hinge-speed limit [rad/s].
        num_knots, refine_knots, solver: as :func:`~drake_tail.drake.trajopt.optimize_maneuver`.

    Returns:
        A list of dicts (one per design and limit): ``design, appendage, r, torque_limit,
        speed_limit, optimal_time, quintic_time, bang_bang_time, optimal_vs_quintic,
        optimal_vs_bang_bang, bang_bang_exact (r == 0), peak_hinge_rate, active_limits,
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
                "peak_hinge_rate": opt.peak_hinge_rate if opt.feasible else math.nan,
                "active_limits": list(opt.active_limits), "status": opt.status,
                "solve_time": opt.solve_time})
    return rows


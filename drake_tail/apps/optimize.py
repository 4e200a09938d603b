"""``drake-tail optimize``: the best maneuver under actuator limits, its closed-loop check on the
URDF plant, the paper's plans under the same limits, and its files.

:func:`run_optimize` solves the trajectory optimization
(:func:`drake_tail.drake.trajopt.optimize_maneuver`), tracks a feasible plan in closed loop with
the torque limit active (:func:`drake_tail.drake.tracking.track_optimal`), compares it with the
paper's quintic and bang-bang plans under the same limits (:mod:`drake_tail.model.paper_plans`)
and writes the figure and the Meshcat replay of the closed-loop run when asked.
"""

from pathlib import Path

from drake_tail.drake.tracking import track_optimal
from drake_tail.drake.trajopt import optimize_maneuver
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.limits import ActuatorLimits, OptimalControlError
from drake_tail.model.paper_plans import (
    bang_bang_min_duration,
    quintic_ideal_tracking,
    quintic_min_duration,
)
from drake_tail.model.params import TemplateParams
from drake_tail.viz.optimal import plot_optimal
from drake_tail.viz.replay import MeshcatUnavailable, start_meshcat, write_static_html

__all__ = ["run_optimize"]


def run_optimize(*, params: TemplateParams, objective: str, dtheta: float,
                 duration: "float | None", q0: float, body_rate: float, limits: ActuatorLimits,
                 num_knots: int = 41, refine_knots: "int | None" = 61,
                 solver: "str | None" = None, check: bool = True, plot=None,
                 html=None) -> dict:
    """Optimize, check in closed loop and write the requested files.

    Args:
        params, objective, dtheta [rad], duration [s], q0 [rad], body_rate [rad/s], limits,
            num_knots, refine_knots, solver: as :func:`~drake_tail.drake.trajopt.optimize_maneuver`.
        check: run the feasible plan in closed loop on the URDF plant (needed for ``html``).
        plot: figure path of the plan (and of the closed-loop run), or None.
        html: Meshcat replay path of the closed-loop run, or None.

    Returns:
        :meth:`~drake_tail.drake.trajopt.OptimalManeuver.summary`; for a feasible plan also the
        paper's plans under the same limits (min-time: ``quintic_time``, ``bang_bang_time`` [s]
        (None with an initial body rate) and ``bang_bang_exact`` (r = 0); min-energy:
        ``quintic_energy`` [N^2 m^2 s], ``quintic_peak_torque``, ``quintic_within_limits``, or
        ``quintic_note``); ``simulation`` (the closed-loop check's summary, or None),
        ``parameters`` and ``outputs`` (the written files, or None). ``feasible`` False (with
        ``reason``) is a result, not an error.

    Raises:
        DrakeTailError: the request cannot be posed (``field`` names the input), Meshcat cannot
            start or a file cannot be written (``field="html"`` / ``"plot"``).
    """
    opt = optimize_maneuver(params, objective=objective, dtheta=dtheta, duration=duration,
                            q0=q0, body_rate=body_rate, limits=limits, num_knots=num_knots,
                            refine_knots=refine_knots, solver=solver)
    tracking, meshcat = None, None
    if opt.feasible and check:
        if html is not None:
            try:
                meshcat = start_meshcat()
            except MeshcatUnavailable as err:
                raise DrakeTailError(str(err), field="html") from None
        tracking = track_optimal(opt, meshcat=meshcat)
    outputs = {"plot": None, "html": None}
    if opt.feasible and plot is not None:
        try:
            plot_optimal(opt, tracking=tracking, path=plot)
        except (OSError, ValueError) as err:
            raise DrakeTailError(str(err), field="plot") from None
        outputs["plot"] = str(Path(plot))
    if meshcat is not None:
        try:
            write_static_html(meshcat, html)
        except OSError as err:
            raise DrakeTailError(str(err), field="html") from None
        outputs["html"] = str(Path(html))
    summary = opt.summary()
    if opt.feasible:
        summary.update(_paper_plans(params, objective=objective, dtheta=dtheta,
                                    duration=duration, q0=q0, body_rate=body_rate,
                                    limits=limits))
    summary["simulation"] = None if tracking is None else tracking.summary()
    summary["parameters"] = params.as_dict()
    summary["outputs"] = outputs
    return summary


def _paper_plans(params, *, objective, dtheta, duration, q0, body_rate, limits) -> dict:
    """The paper's quintic / bang-bang plans under the same limits, for comparison."""
    if objective == "min-time":
        return {"quintic_time": quintic_min_duration(params, dtheta=dtheta, q0=q0, limits=limits,
                                                     body_rate=body_rate),
                "bang_bang_time": (bang_bang_min_duration(params, dtheta=dtheta, limits=limits,
                                                          q0=q0)
                                   if body_rate == 0.0 else None),
                "bang_bang_exact": params.r == 0.0}
    try:
        run = quintic_ideal_tracking(params, dtheta=dtheta, duration=duration, q0=q0,
                                     body_rate=body_rate, samples=4001)
    except OptimalControlError as err:
        return {"quintic_energy": None, "quintic_note": str(err)}
    return {"quintic_energy": run.energy, "quintic_peak_torque": run.peak_torque,
            "quintic_within_limits": all(
                v["held"] for v in limits.check(run.tau, run.qdot, run.q).values())}

"""``drake-tail optimize``: the best maneuver under actuator limits, its closed-loop check on the
URDF plant, the paper's plans under the same limits, and its files.

:func:`run_optimize` solves the trajectory optimization
(:func:`drake_tail.drake.trajopt.optimize_maneuver`), tracks a feasible plan in closed loop with
the torque limit active (:func:`drake_tail.drake.tracking.track_optimal`), compares it with the
paper's quintic and bang-bang plans under the same limits (:mod:`drake_tail.model.paper_plans`)
and writes the figure and the Meshcat replay of the closed-loop run when asked.
"""


from drake_tail.apps.outputs import start_replay, write_output
from drake_tail.drake.tracking import track_optimal
from drake_tail.drake.trajopt import optimize_maneuver
from drake_tail.io.timeseries import write_timeseries
from drake_tail.model.actuator import Motor
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.limits import ActuatorLimits, OptimalControlError
from drake_tail.model.paper_plans import (
    bang_bang_min_duration,
    quintic_ideal_tracking,
    quintic_min_duration,
)
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot_hardware import HingeRange
from drake_tail.viz.optimal import plot_optimal
from drake_tail.viz.replay import write_static_html

__all__ = ["OPTIMIZE_UNITS", "run_optimize"]

#: Units of the numeric fields of :func:`run_optimize`'s result (its ``units`` block).
OPTIMIZE_UNITS = {
    "dtheta": "rad", "theta0": "rad", "q0": "rad", "body_rate": "rad/s",
    "initial_momentum": "kg m^2/s", "duration": "s", "peak_torque": "N m",
    "peak_hinge_rate": "rad/s", "peak_rotor_speed": "rad/s",
    "energy": "N^2 m^2 s", "positive_work": "J", "final_hinge_angle": "rad",
    "final_hinge_rate": "rad/s", "hinge_angle_min": "rad", "hinge_angle_max": "rad",
    "momentum_error": "kg m^2/s", "max_hinge_step": "rad", "solve_time": "s",
    "gear_ratio": "1", "reflected_inertia": "kg m^2", "quintic_time": "s",
    "bang_bang_time": "s", "quintic_energy": "N^2 m^2 s", "quintic_peak_torque": "N m",
}


def run_optimize(*, params: TemplateParams, objective: str, dtheta: float,
                 duration: "float | None", q0: float, body_rate: float, limits: ActuatorLimits,
                 num_knots: int = 41, refine_knots: "int | None" = 61,
                 solver: "str | None" = None, check: bool = True, plot=None,
                 html=None, csv=None, csv_dt=None, motor: "Motor | None" = None,
                 hinge: "HingeRange | None" = None) -> dict:
    """Optimize, check in closed loop and write the requested files.

    Args:
        params, objective, dtheta, duration, q0, body_rate, limits, num_knots, refine_knots, solver:
            as :func:`~drake_tail.drake.trajopt.optimize_maneuver` (dtheta [rad], duration [s],
            q0 [rad], body_rate [rad/s]).
        check: run the feasible plan in closed loop on the URDF plant (needed for ``html``).
        plot: figure path of the plan (and of the closed-loop run), or None.
        html: Meshcat replay path of the closed-loop run, or None.
        csv: time-history CSV path: the closed-loop run (or, without ``check``, the plan at its
            knots), or None.
        csv_dt: its uniform time step [s] (None: the logs' median spacing; 0: the logged
            samples; :func:`drake_tail.io.timeseries.uniform_grid`).
        motor: the hinge motor: the plan's model has its reflected inertia (``Jr``) and the
            closed-loop run its gearbox, rotor and envelope; ``limits`` are then the caller's
            (e.g. :meth:`~drake_tail.model.limits.ActuatorLimits.from_motor`).
        hinge: the hinge range of the closed-loop run (a joint limit with ``enforce``).

    Returns:
        :meth:`~drake_tail.drake.trajopt_result.OptimalManeuver.summary`; for a feasible plan
        also the paper's plans under the same limits (min-time: ``quintic_time``,
        ``bang_bang_time`` [s] (None with an initial body rate) and ``bang_bang_exact``
        (r = 0); min-energy:
        ``quintic_energy`` [N^2 m^2 s], ``quintic_peak_torque``, ``quintic_within_limits``, or
        ``quintic_note``); ``simulation`` (the closed-loop check's summary, or None),
        ``parameters`` and ``outputs`` (the written files, or None). ``feasible`` False (with
        ``reason``) is a result, not an error.

    Raises:
        DrakeTailError: the request cannot be posed (``field`` names the input), Meshcat cannot
            start or a file cannot be written (``field="html"`` / ``"plot"`` / ``"csv"``).
    """
    opt = optimize_maneuver(params, objective=objective, dtheta=dtheta, duration=duration,
                            q0=q0, body_rate=body_rate, limits=limits, num_knots=num_knots,
                            refine_knots=refine_knots, solver=solver, motor=motor, hinge=hinge)
    params = opt.params
    tracking, meshcat, check_failure = None, None, None
    if opt.feasible and check:
        meshcat = start_replay(html)
        try:
            tracking = track_optimal(opt, meshcat=meshcat)
        except DrakeTailError as err:  # the closed loop could not be integrated
            check_failure = f"the closed-loop check on the URDF plant failed: {err}"
    outputs = {"plot": None, "html": None, "csv": None}
    if opt.feasible and plot is not None:
        write_output(outputs, "plot", plot,
                     lambda: plot_optimal(opt, tracking=tracking, path=plot),
                     errors=(OSError, ValueError))
    if meshcat is not None:
        write_output(outputs, "html", html, lambda: write_static_html(meshcat, html))
    summary = opt.summary()
    if opt.feasible:
        summary.update(_paper_plans(params, objective=objective, dtheta=dtheta,
                                    duration=duration, q0=q0, body_rate=body_rate,
                                    limits=limits))
    summary["simulation"] = None if tracking is None else tracking.summary()
    if tracking is not None and check_failure is None:
        check_failure = _check_failure(tracking.summary(), dtheta)
    if check_failure is not None:  # a plan its own closed-loop check refutes is not feasible
        summary["feasible"] = False
        summary["reason"] = check_failure
    summary["check_failed"] = check_failure is not None
    if csv is not None and opt.feasible:
        gear = 1.0 if motor is None else motor.gear_ratio
        columns = (tracking.maneuver.timeseries() if tracking is not None else
                   {"time": opt.time, "theta": opt.theta, "q": opt.q, "thetadot": opt.thetadot,
                    "qdot": opt.qdot, "torque_request": opt.tau, "torque_applied": opt.tau,
                    "rotor_speed": gear * opt.qdot})
        write_output(outputs, "csv", csv, lambda: write_timeseries(columns, csv, dt=csv_dt))
    summary["parameters"] = params.as_dict()
    summary["outputs"] = outputs
    summary["units"] = dict(OPTIMIZE_UNITS)
    return summary


def _check_failure(sim: dict, dtheta: float) -> "str | None":
    """Why the closed-loop run refutes the plan, or None: a limit it broke, or a final body angle
    off the target by more than 1 % of the rotation + 1 mrad."""
    tolerance = 0.01 * abs(dtheta) + 1e-3
    reasons = []
    if not sim["limits_held"]:
        broken = [name for name, check in (sim.get("checks") or {}).items()
                  if isinstance(check, dict) and not check.get("held", True)]
        reasons.append("the closed loop broke the limits" + (f" ({', '.join(broken)})"
                                                            if broken else "")
                       + f", peak commanded torque {sim['commanded_torque_peak']:.6g} N m")
    error = sim["final_body_angle_error"]
    if error is None or not abs(error) <= tolerance:
        off = "an unknown angle" if error is None else f"{error:.3g} rad"
        reasons.append(f"it ends {off} off the target (tolerance {tolerance:.3g} rad)")
    if not reasons:
        return None
    return "the closed-loop check on the URDF plant failed: " + "; ".join(reasons)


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
